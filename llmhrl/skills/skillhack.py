"""The paper's SkillHack skills, played as NetHack commands from the observation.

Appendix "SkillHack Prompts" lists them with their descriptions:

=================  ===============================================
ApplyFrostHorn     Use a frost horn to freeze some lava.
Eat                Eat an apple.
Fight              Hit a monster.
NavigateLava       Reach the staircase past random lava patches.
PickUp             Pick up a random item.
PutOn              Put on an amulet or towel.
TakeOff            Take off clothes.
Unlock             Use a key to unlock a locked door.
Wear               Wear a robe.
Wield              Wield a sword.
ZapWandOfCold      Use a wand of cold to freeze lava.
=================  ===============================================

Each skill reads the map glyphs, the inventory and the game's messages, walks shortest paths
(8-connected, never into lava), answers the game's prompts, detects its own completion from
the game state (an item now in the inventory or in use, a kill, lava turned to floor) and fails
at once when it cannot apply (nothing to pick up, no sword, no lava, no key or no door). On
success it records what happened in the game's words (``outcome``: "picked up a silver saber")
for the prior's ``l_traj``.
"""

from __future__ import annotations

import re
from collections import deque

import numpy as np

from llmhrl.envs.skillhack.tasks import CLASS_ID, FLOOR, S_DNSTAIR, S_LAVA
from llmhrl.skills.base import Skill, SkillLibrary, SkillStatus

DIRS = {(-1, 0): ord("k"), (1, 0): ord("j"), (0, 1): ord("l"), (0, -1): ord("h"),
        (-1, 1): ord("u"), (-1, -1): ord("y"), (1, 1): ord("n"), (1, -1): ord("b")}
ORTHO = ((-1, 0), (1, 0), (0, 1), (0, -1))
MORE, WAIT, FIGHT = 13, ord("s"), ord("F")  # s = search: a harmless one-turn wait
FLOOR_CMAP = np.zeros(257, dtype=bool)  # indexed by a map symbol; -1 (no symbol) is the last
FLOOR_CMAP[list(FLOOR)] = True


def item_words(text: str) -> str:
    """The game's inventory text without charges or state: "a silver saber"."""
    return re.sub(r"\s*\([^)]*\)", "", text).strip()


def items_on_floor(env) -> np.ndarray:
    cls = env.classes()
    return (cls >= CLASS_ID["weapon"]) & (cls <= CLASS_ID["object"])


def walkable(env) -> np.ndarray:
    """Cells a path may cross: floor-like map symbols and items lying on the floor."""
    ok = FLOOR_CMAP[env.cmap()] | items_on_floor(env)
    ok[env.hero] = True
    return ok


def bfs(env, goal: np.ndarray, passable: np.ndarray | None = None) -> list[tuple[int, int]] | None:
    """Shortest 8-connected path from the hero to any cell of ``goal`` over ``passable`` cells
    (the goal cell itself need not be passable). Returns the cells after the hero, or None."""
    start = env.hero
    if goal[start]:
        return []
    ok = walkable(env) if passable is None else passable
    h, w = ok.shape
    parent = {start: None}
    queue = deque([start])
    while queue:
        r, c = queue.popleft()
        for dr, dc in DIRS:
            n = (r + dr, c + dc)
            if not (0 <= n[0] < h and 0 <= n[1] < w) or n in parent:
                continue
            if goal[n]:
                path = [n]
                node = (r, c)
                while node != start:
                    path.append(node)
                    node = parent[node]
                return path[::-1]
            if ok[n]:
                parent[n] = (r, c)
                queue.append(n)
    return None


def step_towards(env, cell: tuple[int, int]) -> int:
    r, c = env.hero
    return env.key(DIRS[(cell[0] - r, cell[1] - c)])


class NetHackSkill(Skill):
    """A skill that plays keys; it answers ``--More--`` itself and queues multi-key commands."""

    def __init__(self, name: str, budget: int = 40):
        super().__init__(name, budget)
        self.outcome: str | None = None

    def begin(self, env) -> None:
        self.outcome = None
        self.keys: list[int] = []
        self.sent = False
        self.start(env)

    def start(self, env) -> None:
        """Per-run state of the skill."""

    def act(self, env):
        if env.more():
            return env.key(MORE)
        if self.keys:
            return env.key(self.keys.pop(0))
        return self.decide(env)

    def decide(self, env):  # pragma: no cover - abstract
        raise NotImplementedError


class PickUp(NetHackSkill):
    """Walk to the nearest item on the floor and pick it up."""

    def start(self, env):
        self.on_item = "You see here" in env.message() or "There are" in env.message()
        self.letters = {it["letter"] for it in env.inventory()}

    def decide(self, env):
        msg = env.message()
        if self.sent:
            new = [it for it in env.inventory() if it["letter"] not in self.letters]
            if new:
                self.outcome = "picked up " + item_words(new[0]["text"])
                return SkillStatus.SUCCESS
            return SkillStatus.FAILURE  # nothing here (MiniHack's skill envs have no pile menus)
        if self.on_item:
            self.sent = True
            return env.key(ord(","))
        path = bfs(env, items_on_floor(env))
        if not path:
            return SkillStatus.FAILURE
        self.on_item = len(path) == 1
        return step_towards(env, path[0])


class UseItem(NetHackSkill):
    """Apply a one-item command (wield, wear, put on, take off, eat) to an item of the kinds
    (or object class) named; success when the game state shows it done."""

    def __init__(self, name, command: str, kinds: tuple[str, ...] = (), oclass: int | None = None,
                 worn: bool = False, verb: str = "", budget: int = 40):
        super().__init__(name, budget)
        self.command, self.kinds, self.oclass, self.worn, self.verb = command, kinds, oclass, worn, verb

    def _candidates(self, env):
        return [it for it in env.inventory()
                if (it["kind"] in self.kinds or (self.oclass is not None and it["oclass"] == self.oclass))
                and it["in_use"] == self.worn]

    def start(self, env):
        self.before: list[dict] = []
        self.lettered = False

    def _changed(self, env) -> dict | None:
        """The first candidate whose state the command changed (eaten, worn, wielded, off)."""
        now = {it["letter"]: it for it in env.inventory()}
        for it in self.before:
            cur = now.get(it["letter"])
            if self.command == "e":
                if cur is None or cur["text"] != it["text"]:
                    return it
            elif cur is not None and cur["in_use"] != it["in_use"]:
                return it
        return None

    def decide(self, env):
        msg = env.message()
        if self.sent:
            if "What do you want to" in msg and not self.lettered:  # the game asks which item
                self.lettered = True
                return env.key(self.before[0]["letter"])
            if "eat it?" in msg or "eat one?" in msg:  # food on the floor: eat the carried one
                return env.key(ord("n"))
            item = self._changed(env)
            if item is not None:
                self.outcome = f"{self.verb} {item_words(item['text'])}"
                return SkillStatus.SUCCESS
            if "You are" in msg and "eating" in msg:  # a meal of several turns
                return env.key(WAIT)
            return SkillStatus.FAILURE
        self.before = self._candidates(env)
        if not self.before:
            return SkillStatus.FAILURE
        self.sent = True  # a single candidate may need no letter (T with one garment)
        return env.key(ord(self.command))


class DirectedUse(NetHackSkill):
    """Walk next to a target terrain and use an item towards it (zap, apply): the cold skills
    freeze lava, Unlock opens a locked door with a key."""

    def __init__(self, name, kinds: tuple[str, ...], command: str, targets: tuple[int, ...],
                 verb: str, budget: int = 40):
        super().__init__(name, budget)
        self.kinds, self.command, self.targets, self.verb = kinds, command, targets, verb

    def start(self, env):
        self.count0 = self._target_mask(env).sum()

    def _target_mask(self, env) -> np.ndarray:
        return np.isin(env.cmap(), self.targets)

    def _done(self, env, msg: str) -> bool:
        return self._target_mask(env).sum() < self.count0 or "succeed in unlocking" in msg

    def decide(self, env):
        msg = env.message()
        if self.sent:
            if self._done(env, msg):
                words = item_words(self.item["text"])
                said = msg.rstrip(".").lower() if msg else ""
                self.outcome = f"{self.verb} {words}" + (f", {said}" if said else "")
                return SkillStatus.SUCCESS
            if "Improvise?" in msg or "Unlock it?" in msg:
                return env.key(ord("y"))
            if "In what direction?" in msg:
                return env.key(self.direction)
            if "You succeed" not in msg and ("picking" in msg or "unlock" in msg.lower()):
                return env.key(WAIT)  # unlocking takes a few turns
            return SkillStatus.FAILURE
        items = [it for it in env.inventory() if it["kind"] in self.kinds]
        target = self._target_mask(env)
        if not items or not target.any():
            return SkillStatus.FAILURE
        r, c = env.hero
        for dr, dc in ORTHO:
            n = (r + dr, c + dc)
            if 0 <= n[0] < target.shape[0] and 0 <= n[1] < target.shape[1] and target[n]:
                self.item, self.sent, self.direction = items[0], True, DIRS[(dr, dc)]
                self.keys = [self.item["letter"]]  # prompts are answered as they come
                return env.key(ord(self.command))
        # stand orthogonally next to the target: cells whose 4-neighbour is a target cell
        near = np.zeros_like(target)
        near[1:, :] |= target[:-1, :]
        near[:-1, :] |= target[1:, :]
        near[:, 1:] |= target[:, :-1]
        near[:, :-1] |= target[:, 1:]
        path = bfs(env, near & walkable(env))
        if not path:
            return SkillStatus.FAILURE
        return step_towards(env, path[0])


class Fight(NetHackSkill):
    """Walk up to the nearest monster and hit it (``F`` + direction) until it dies."""

    def decide(self, env):
        msg = env.message()
        if "You kill" in msg or "You destroy" in msg:
            self.outcome = msg.rstrip("!.").lower()
            return SkillStatus.SUCCESS
        cls = env.classes()
        monsters = cls == CLASS_ID["monster"]
        if not monsters.any():
            return SkillStatus.FAILURE
        r, c = env.hero
        for (dr, dc), k in DIRS.items():
            n = (r + dr, c + dc)
            if monsters[n]:
                self.keys = [k]
                return env.key(FIGHT)
        path = bfs(env, monsters)
        if not path:
            return SkillStatus.FAILURE
        return step_towards(env, path[0])


class NavigateLava(NetHackSkill):
    """Walk to the staircase down without stepping into lava."""

    def decide(self, env):
        stairs = env.cmap() == S_DNSTAIR
        path = bfs(env, stairs)
        if not path:
            return SkillStatus.FAILURE
        if len(path) == 1:
            self.outcome = "reached the staircase"
        return step_towards(env, path[0])


def skillhack_skills(budget: int = 40) -> SkillLibrary:
    """The paper's eleven SkillHack skills, in its order."""
    from minihack.base import MH_FULL_ACTIONS
    from nle import nethack as nh

    skills = [
        DirectedUse("ApplyFrostHorn", ("horn",), "a", (S_LAVA,), "applied", budget),
        UseItem("Eat", "e", oclass=nh.FOOD_CLASS, verb="ate", budget=budget),
        Fight("Fight", budget),
        NavigateLava("NavigateLava", budget),
        PickUp("PickUp", budget),
        UseItem("PutOn", "P", kinds=("amulet", "towel"), verb="put on", budget=budget),
        UseItem("TakeOff", "T", oclass=nh.ARMOR_CLASS, worn=True, verb="took off", budget=budget),
        DirectedUse("Unlock", ("key",), "a", (15, 16), "unlocked the door with", budget),
        UseItem("Wear", "W", kinds=("robe",), verb="wear", budget=budget),
        UseItem("Wield", "w", kinds=("sword",), verb="wield", budget=budget),
        DirectedUse("ZapWandOfCold", ("wand",), "z", (S_LAVA,), "zapped", budget),
    ]
    # a skill that ends without acting costs one turn of waiting ("s": search)
    return SkillLibrary(skills, noop_action=list(MH_FULL_ACTIONS).index(nh.Command.SEARCH))
