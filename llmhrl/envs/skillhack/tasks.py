"""The paper's SkillHack tasks as gymnasium environments over MiniHack (NetHack 3.6 via nle).

- ``battle``: pick up the randomly placed silver saber, wield it, then fight and kill the
  monster. Success (reward 1, terminated) is the kill; the hero can die.
- ``frozen_lava_cross``: a wand of cold or a frost horn lies on the near side of a river of
  lava; pick it up, freeze a bridge with it (ZapWandOfCold or ApplyFrostHorn), then cross to the
  staircase. Success is standing on the staircase.

An episode ends at success, death or ``max_steps`` keystrokes. The observation is what the
high-level policy needs, as integer arrays: the level's map as symbol classes, the state of
the items that matter (absent / carried / in use) and the goal's tokens. NetHack speaks for
itself: :meth:`message` is the game's last message, and :meth:`caption` lists what the hero
sees in NetHack's own words ("I see a silver saber, a jackal").

A NetHack process cannot be pickled; an env pickles as its seed and the keystrokes of the
current episode and replays them when loaded (NetHack is deterministic under fixed seeds), so
a checkpointed run resumes in the same game state.
"""

from __future__ import annotations

import functools
import logging

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from nle import nethack as nh

from llmhrl.envs.skillhack import levels
from llmhrl.envs.text import FixedGoal

# nle logs "Not saving any NLE data." at INFO for every env it creates (once per episode's
# level here): quiet unless the user set a level for it
if logging.getLogger("nle").level == logging.NOTSET:
    logging.getLogger("nle").setLevel(logging.WARNING)

OBS_KEYS = ("glyphs", "chars", "blstats", "message", "inv_glyphs", "inv_strs", "inv_letters",
            "inv_oclasses", "tty_chars", "screen_descriptions")

# NetHack's map symbols (defsym order of NetHack 3.6's display.h)
S_DOORS = range(12, 17)  # doorway, open doors, closed doors
S_ROOM, S_DARKROOM, S_CORR, S_LITCORR, S_DNSTAIR, S_UPSTAIR = 19, 20, 21, 22, 24, 23
S_ICE, S_LAVA = 33, 34
FLOOR = frozenset({S_ROOM, S_DARKROOM, S_CORR, S_LITCORR, S_UPSTAIR, S_DNSTAIR, S_ICE, 12, 13, 14})

# symbol classes of the policy's map
CLASSES = ("unseen", "floor", "wall", "lava", "stairs", "door", "weapon", "wand", "tool", "food",
           "armor", "amulet", "object", "monster", "hero")
CLASS_ID = {c: i for i, c in enumerate(CLASSES)}
_OCLASS = {nh.WEAPON_CLASS: "weapon", nh.WAND_CLASS: "wand", nh.TOOL_CLASS: "tool",
           nh.FOOD_CLASS: "food", nh.ARMOR_CLASS: "armor", nh.AMULET_CLASS: "amulet"}


def _glyph_tables() -> tuple[np.ndarray, np.ndarray]:
    """Per glyph: its symbol class (CLASSES) and its NetHack map symbol (-1 for none)."""
    lut = np.zeros(nh.MAX_GLYPH + 1, dtype=np.uint8)
    cmap = np.full(nh.MAX_GLYPH + 1, -1, dtype=np.int16)
    for g in range(nh.MAX_GLYPH):
        if nh.glyph_is_monster(g):
            lut[g] = CLASS_ID["monster"]
        elif nh.glyph_is_object(g):
            lut[g] = CLASS_ID[_OCLASS.get(ord(nh.objclass(nh.glyph_to_obj(g)).oc_class), "object")]
        elif nh.glyph_is_cmap(g):
            s = cmap[g] = nh.glyph_to_cmap(g)
            lut[g] = (CLASS_ID["lava"] if s == S_LAVA else CLASS_ID["stairs"] if s == S_DNSTAIR
                      else CLASS_ID["door"] if s in S_DOORS else CLASS_ID["floor"] if s in FLOOR
                      else CLASS_ID["wall"] if 1 <= s <= 11 else 0)
    return lut, cmap


GLYPH_CLASS, GLYPH_CMAP = _glyph_tables()
MAP_SHAPE = (9, 21)  # every level fits; the level's bounding box is centered in it

# the items the tasks and skills are about, in the order of the "inventory" observation, named as
# the hero knows them (an unidentified wand of cold is "an oak wand", a frost horn "a horn")
ITEM_KINDS = ("sword", "wand", "horn", "apple", "key", "robe", "amulet", "towel")
_KIND_WORDS = (("sword", ("sword", "saber", "katana")), ("wand", ("wand",)), ("horn", ("horn",)),
               ("apple", ("apple",)), ("key", ("key", "lock pick", "credit card")),
               ("robe", ("robe",)), ("amulet", ("amulet",)), ("towel", ("towel",)))

GOAL_VOCAB: tuple[str, ...] = (
    "<pad>", "<unk>", "battle", "the", "monster", "reach", "staircase", "past", "lava",
    "applyfrosthorn", "eat", "fight", "navigatelava", "pickup", "puton", "takeoff", "unlock",
    "wear", "wield", "zapwandofcold",
)
GOAL_TOKENS = 8


@functools.lru_cache(maxsize=4096)
def item_kind(text: str) -> str | None:
    """The kind (one of ITEM_KINDS) of a carried item from the game's text for it."""
    text = text.lower()
    return next((kind for kind, words in _KIND_WORDS if any(w in text for w in words)), None)


def _frozen(a: np.ndarray) -> np.ndarray:
    a.flags.writeable = False
    return a


def _text(a: np.ndarray) -> str:
    return bytes(a).decode("latin-1").split("\x00")[0].strip()


class SkillHackTaskEnv(FixedGoal, gym.Env):
    """Base of the SkillHack tasks; subclasses give the level, the goal and the oracle."""

    goal: str = ""
    character = "cav-hum-neu-mal"  # MiniHack's default for its skill tasks
    vocab = GOAL_VOCAB
    goal_length = GOAL_TOKENS
    metadata = {"render_modes": ["ansi"]}

    def __init__(self, max_steps: int = 300, render_mode: str | None = None):
        from minihack import MiniHackSkill

        self.max_steps = max_steps
        self.render_mode = render_mode
        self.nle = MiniHackSkill(des_file=self.des_file(), character=self.character,
                                 max_episode_steps=max_steps, observation_keys=OBS_KEYS)
        self.actions = tuple(int(a) for a in self.nle.actions)
        self._key_index = {a: i for i, a in enumerate(self.actions)}
        self.observation_space = spaces.Dict({
            "map": spaces.Box(0, len(CLASSES) - 1, (*MAP_SHAPE, 1), dtype=np.uint8),
            "inventory": spaces.Box(0, 2, (len(ITEM_KINDS),), dtype=np.uint8),
            "goal_tokens": spaces.MultiDiscrete([len(GOAL_VOCAB)] * GOAL_TOKENS),
        })
        self.action_space = spaces.Discrete(len(self.actions))
        self.goal_text = self.goal
        self._goal_tokens = self.tokenize(self.goal)
        self.success = False
        self.obs: dict[str, np.ndarray] = {}
        self._seed = 0
        self._keys: list[int] = []  # actions of the current episode (for pickling)
        self._box = (slice(0, MAP_SHAPE[0]), slice(0, MAP_SHAPE[1]))
        self._cache: dict = {}  # what is derived from the current game step (inventory, maps)
        self.defer_obs = False  # the option env skips observations inside a skill

    # -- subclass hooks ----------------------------------------------------------------
    def des_file(self) -> str:  # pragma: no cover - abstract
        raise NotImplementedError

    def _succeeded(self, reward: float) -> bool:  # pragma: no cover - abstract
        raise NotImplementedError

    def subtasks_done(self) -> int:  # pragma: no cover - abstract
        raise NotImplementedError

    def oracle_subtask(self) -> str:  # pragma: no cover - abstract
        raise NotImplementedError

    # -- the game state, for skills, captioner and oracle --------------------------------
    def key(self, key: int) -> int:
        """The action index of a NetHack key (a command, a direction or an item letter)."""
        try:
            return self._key_index[int(key)]
        except KeyError:
            raise ValueError(f"key {chr(key)!r} is not in this env's action set") from None

    @property
    def hero(self) -> tuple[int, int]:
        """(row, col) of the hero on the 21x79 map."""
        return int(self.obs["blstats"][1]), int(self.obs["blstats"][0])

    @property
    def hp(self) -> int:
        return int(self.obs["blstats"][10])

    def message(self) -> str:
        return _text(self.obs["message"])

    def more(self) -> bool:
        """Whether the game waits for a keystroke to show the rest of a message."""
        return b"--More--" in bytes(self.obs["tty_chars"][:3].ravel()) if self.obs else False

    def inventory(self) -> list[dict]:
        """Carried items: letter, the game's text, kind, object class and whether in use."""
        if "inventory" not in self._cache:  # parsed once per game step
            self._cache["inventory"] = self._parse_inventory()
        return self._cache["inventory"]

    def _parse_inventory(self) -> list[dict]:
        items = []
        for letter, oclass, text in zip(self.obs["inv_letters"], self.obs["inv_oclasses"], self.obs["inv_strs"]):
            if letter == 0:
                break
            desc = _text(text)
            in_use = any(s in desc for s in ("(weapon in hand)", "(being worn)", "(in use)", "(on left",
                                             "(on right"))
            items.append({"letter": int(letter), "text": desc, "kind": item_kind(desc),
                          "oclass": int(oclass), "in_use": in_use})
        return items

    def find_items(self, kind: str) -> list[dict]:
        return [it for it in self.inventory() if it["kind"] == kind]

    def cmap(self) -> np.ndarray:
        """[21, 79] NetHack map symbol per cell (-1 where the cell shows no map feature); read-only,
        computed once per game step."""
        if "cmap" not in self._cache:
            self._cache["cmap"] = _frozen(GLYPH_CMAP[self.obs["glyphs"]])
        return self._cache["cmap"]

    def classes(self) -> np.ndarray:
        """[21, 79] symbol classes of the map (CLASSES), the hero marked as such; read-only,
        computed once per game step."""
        if "classes" not in self._cache:
            c = GLYPH_CLASS[self.obs["glyphs"]]
            c[self.hero] = CLASS_ID["hero"]
            self._cache["classes"] = _frozen(c)
        return self._cache["classes"]

    def count(self, cls: str) -> int:
        return int((self.classes() == CLASS_ID[cls]).sum())

    def caption(self) -> str:
        """What the hero sees, in NetHack's words: "I see a silver saber, a jackal"."""
        seen = []
        cls = self.classes()
        for r, c in zip(*np.nonzero((cls >= CLASS_ID["weapon"]) & (cls <= CLASS_ID["monster"]))):
            d = _text(self.obs["screen_descriptions"][r, c])
            if d and d not in seen:
                seen.append(d)
        return "I see " + ", ".join(sorted(seen)) if seen else "I see nothing special"

    # -- observation -------------------------------------------------------------------
    def observe(self) -> dict[str, np.ndarray]:
        view = self.classes()[self._box]
        grid = np.zeros(MAP_SHAPE, dtype=np.uint8)
        grid[: view.shape[0], : view.shape[1]] = view
        state = np.zeros(len(ITEM_KINDS), dtype=np.uint8)
        for it in self.inventory():
            if it["kind"] is not None:
                i = ITEM_KINDS.index(it["kind"])
                state[i] = max(state[i], 2 if it["in_use"] else 1)
        return {"map": grid[..., None], "inventory": state, "goal_tokens": self._goal_tokens}

    def _frame(self) -> None:
        """Fix the map window on the level's bounding box (the level does not move)."""
        rows, cols = np.nonzero(self.obs["chars"] != ord(" "))
        r0 = max(0, (rows.min() + rows.max() + 1 - MAP_SHAPE[0]) // 2)
        c0 = max(0, (cols.min() + cols.max() + 1 - MAP_SHAPE[1]) // 2)
        self._box = (slice(r0, r0 + MAP_SHAPE[0]), slice(c0, c0 + MAP_SHAPE[1]))

    # -- gymnasium API -----------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options=None):
        super().reset(seed=seed)
        if seed is None:  # the next level of this env's stream
            seed = int(self.np_random.integers(2**31 - 1))
        self._seed, self._keys = int(seed), []
        self.nle.seed(core=self._seed, disp=self._seed + 1, reseed=False)
        self.obs, _ = self.nle.reset()
        self._cache = {}
        self.success = False
        self._start()
        self._frame()
        return self.observe(), {"goal": self.goal_text}

    def _start(self) -> None:
        """Episode-start bookkeeping of a task (e.g. the lava count)."""

    def _lost(self) -> bool:
        """Whether the task can no longer be solved (the episode then ends, unsuccessful)."""
        return False

    def step(self, action: int):
        self._keys.append(int(action))
        self.obs, reward, terminated, truncated, info = self.nle.step(int(action))
        self._cache = {}
        self.success = self.success or self._succeeded(float(reward))
        terminated = bool(terminated or self.success or self._lost())
        truncated = bool(truncated and not terminated)
        obs = None if self.defer_obs else self.observe()
        return obs, float(self.success), terminated, truncated, {"success": self.success}

    def render(self) -> str:
        return "\n".join(_text(r) for r in self.obs["tty_chars"])

    def close(self) -> None:
        self.nle.close()

    def __getstate__(self):
        return {"seed": self._seed, "keys": list(self._keys), "max_steps": self.max_steps,
                "np_random": self.np_random, "render_mode": self.render_mode}

    def __setstate__(self, state):
        self.__init__(max_steps=state["max_steps"], render_mode=state["render_mode"])
        self.reset(seed=state["seed"])
        self._np_random = state["np_random"]
        for a in state["keys"]:
            self.step(a)


class BattleEnv(SkillHackTaskEnv):
    """Battle: PickUp the silver saber, Wield it, Fight and kill the monster.

    The task, as the paper states it, is a battle with the sword: success is killing the
    monster while wielding the silver saber. The hero (MiniHack's Caveman) comes with a club, so
    a kill with the club ends the episode as a failure: the monster is gone."""

    goal = "Battle the Monster"
    monster = "newt"  # weak enough that the hero, unskilled with a saber, wins the fight

    def des_file(self) -> str:
        return levels.battle(self.monster)

    def _succeeded(self, reward: float) -> bool:
        msg = self.message()
        if "You kill" in msg or "You destroy" in msg:
            sword = self._sword()
            self.killed = True
            return sword is not None and sword["in_use"]
        return False

    def _start(self) -> None:
        self.killed = False

    def _lost(self) -> bool:
        return self.killed  # killed without the saber

    def _sword(self) -> dict | None:
        swords = self.find_items("sword")
        return next((s for s in swords if s["in_use"]), swords[0] if swords else None)

    def subtasks_done(self) -> int:
        sword = self._sword()
        return 0 if sword is None else 1 + int(sword["in_use"])

    def oracle_subtask(self) -> str:
        sword = self._sword()
        if sword is None:
            return "PickUp"
        return "Fight" if sword["in_use"] else "Wield"


class FrozenLavaCrossEnv(SkillHackTaskEnv):
    """FrozenLavaCross: PickUp the wand of cold or frost horn, freeze a bridge over the lava
    with it, NavigateLava to the staircase."""

    goal = "Reach the staircase past the lava"

    def des_file(self) -> str:
        return levels.frozen_lava_cross()

    def _start(self) -> None:
        self.lava0 = self.count("lava")

    def _succeeded(self, reward: float) -> bool:
        return reward > 0  # MiniHack's own goal: the hero stands on the staircase down

    def frozen(self) -> bool:
        return self.count("lava") < self.lava0

    def subtasks_done(self) -> int:
        has = bool(self.find_items("wand") or self.find_items("horn"))
        return int(has) + int(self.frozen())

    def oracle_subtask(self) -> str:
        if self.frozen():
            return "NavigateLava"
        if self.find_items("wand"):
            return "ZapWandOfCold"
        if self.find_items("horn"):
            return "ApplyFrostHorn"
        return "PickUp"
