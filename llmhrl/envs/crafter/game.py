"""Crafter 1.8.3 without pixels, with the paper's easier variant as knobs.

``crafter.Env`` renders a 64x64 image on every step and computes a semantic view of the whole
world for ``info``; nothing of the high level or the scripted skills consumes either. ``Game``
keeps crafter's world, objects and rules (its ``World``, ``Player``, ``worldgen`` and chunk
balancing) and skips both: the image is drawn only when :meth:`image` is called, and drawing it
does not touch the game's random state (crafter's own night-time rendering does).

The paper (Sec. 4.3) "modified the game slightly to make it easier by slowing down health
degradation and having fewer dangers to fight":

- ``life_rate`` scales how fast food, drink and energy run down and how fast missing ones cost
  health (1.0 is crafter's own rate);
- ``zombie_rate`` scales zombie spawning and the zombies placed by world generation
  (``skeleton_rate`` the same for skeletons in caves).

Worlds come from :mod:`llmhrl.envs.crafter.worldgen` (crafter's generator over numpy noise
fields, several times faster) unless ``fast_worldgen=False``.
"""

from __future__ import annotations

import crafter
import numpy as np
from crafter import constants, objects, worldgen

from llmhrl.envs.crafter import worldgen as numpy_worldgen


class EasyPlayer(objects.Player):
    """crafter's Player with its hunger, thirst, fatigue and health loss scaled."""

    def __init__(self, world, pos, life_rate: float = 1.0):
        super().__init__(world, pos)
        self.life_rate = float(life_rate)

    def _update_life_stats(self):
        r = self.life_rate
        self._hunger += (0.5 if self.sleeping else 1) * r
        if self._hunger > 25:
            self._hunger = 0
            self.inventory["food"] -= 1
        self._thirst += (0.5 if self.sleeping else 1) * r
        if self._thirst > 20:
            self._thirst = 0
            self.inventory["drink"] -= 1
        if self.sleeping:
            self._fatigue = min(self._fatigue - 1, 0)
        else:
            self._fatigue += r
        if self._fatigue < -10:
            self._fatigue = 0
            self.inventory["energy"] += 1
        if self._fatigue > 30:
            self._fatigue = 0
            self.inventory["energy"] -= 1

    def _degen_or_regen_health(self):
        necessities = (self.inventory["food"] > 0, self.inventory["drink"] > 0,
                       self.inventory["energy"] > 0 or self.sleeping)
        if all(necessities):
            self._recover += 2 if self.sleeping else 1
        else:
            self._recover -= (0.5 if self.sleeping else 1) * self.life_rate
        if self._recover > 25:
            self._recover = 0
            self.health += 1
        if self._recover < -15:
            self._recover = 0
            self.health -= 1


class Game(crafter.Env):
    """A crafter world stepped without rendering; same rules, seeded per episode."""

    def __init__(self, area: int = 64, length: int = 1000, life_rate: float = 1.0,
                 zombie_rate: float = 1.0, skeleton_rate: float = 1.0, seed: int = 0,
                 fast_worldgen: bool = True):
        super().__init__(area=(area, area), length=length, seed=seed, reward=True)
        self.life_rate = life_rate
        self.rates = {objects.Zombie: zombie_rate, objects.Skeleton: skeleton_rate}
        self.generate = numpy_worldgen.generate_world if fast_worldgen else worldgen.generate_world

    @property
    def world(self):
        return self._world

    @property
    def player(self) -> EasyPlayer:
        return self._player

    @property
    def steps(self) -> int:
        return self._step

    def reset(self, seed: int | None = None):  # noqa: D401 - crafter's own reset, seeded
        """Generate the world of ``seed`` (the same seed gives the same world and episode)."""
        if seed is not None:
            self._seed, self._episode = int(seed), 0
        center = (self._world.area[0] // 2, self._world.area[1] // 2)
        self._episode += 1
        self._step = 0
        self._world.reset(seed=hash((self._seed, self._episode)) % (2**31 - 1))
        self._update_time()
        self._player = EasyPlayer(self._world, center, self.life_rate)
        self._world.add(self._player)
        self.generate(self._world, self._player)
        for obj in self._world.objects:  # fewer dangers: thin the generated ones
            rate = self.rates.get(type(obj))
            if rate is not None and rate < 1 and self._world.random.uniform() >= rate:
                self._world.remove(obj)

    def step(self, action: int) -> bool:
        """One primitive step of crafter's rules; returns whether the episode is over (death or
        ``length``). No image, no semantic view, and no reward: the tasks define their own."""
        self._step += 1
        self._update_time()
        self._player.action = constants.actions[action]
        self._update_objects(2 * int(max(self._view)))
        if self._step % 10 == 0:
            for chunk, objs in self._world.chunks.items():
                self._balance_chunk(chunk, objs)
        return bool(self._player.health <= 0 or (self._length and self._step >= self._length))

    def _update_objects(self, reach: int) -> None:
        """crafter's update of every object within ``reach`` (Manhattan) of the player, in the
        world's object order, found through the object map instead of a distance per object."""
        world, player = self._world, self._player
        n_before = len(world._objects)  # objects added during this step wait for the next
        player.update()  # the player is the world's first object; it does not move after this
        px, py = int(player.pos[0]), int(player.pos[1])
        w, h = world.area
        box = world._obj_map[max(0, px - reach + 1):min(w, px + reach),
                             max(0, py - reach + 1):min(h, py + reach)]
        for i in np.unique(box[box > 0]).tolist():
            obj = world._objects[i] if i < n_before else None
            if obj is None or obj is player:
                continue
            if abs(int(obj.pos[0]) - px) + abs(int(obj.pos[1]) - py) < reach:
                obj.update()

    def _balance_chunk(self, chunk, objs):
        """crafter's creature balancing of a chunk, with the chunk's creatures in world order:
        crafter passes a set, whose order follows memory addresses, and draws the creature to
        despawn from it, so the same seed could despawn another creature in another process."""
        obj_map = self._world._obj_map
        ordered = sorted(objs, key=lambda o: int(obj_map[o.pos[0], o.pos[1]]))
        crafter.Env._balance_chunk(self, chunk, ordered)

    def _balance_object(self, chunk, objs, cls, material, span_dist, despan_dist,
                        spawn_prob, despawn_prob, ctor, target_fn):
        """crafter's spawning of one kind of creature, scaled by the kind's rate."""
        crafter.Env._balance_object(self, chunk, objs, cls, material, span_dist, despan_dist,
                                    spawn_prob * self.rates.get(cls, 1.0), despawn_prob, ctor,
                                    target_fn)

    def image(self, size: int = 64) -> np.ndarray:
        """crafter's own 64x64 RGB view of the current state (drawn on request only).

        crafter draws its night-time noise texture from the world's random state, so in
        ``crafter.Env`` rendering changes what happens next; here the state is restored, and
        looking at the game never changes it."""
        state = self._world.random.get_state()
        try:
            return crafter.Env.render(self, (size, size))
        finally:
            self._world.random.set_state(state)
