"""Learned MiniGrid skills: frozen PPO policies behind the same :class:`Skill` interface.

The paper's low-level skills are "pretrained and frozen using PPO and manual reward
specification". Here each skill type (GoToObject, PickupObject, OpenDoor, UnlockDoor, OpenBox)
is one policy, conditioned on the skill's object type and color, which sees:

- ``view``: the 13x13 grid re-centred on the agent and rotated so that the agent faces up
  (25x25 cells, so the whole grid is in view from anywhere), three channels per cell: the
  object type (0 outside the grid), whether the cell holds a *target* of this skill (an object
  of the skill's type and color: "pick:green:key" marks the green keys), and the door state;
- ``carrying``: the type of the carried object.

A policy acts only with the primitive actions its skill needs (turn left, turn right, forward,
and pick up or toggle). What is not learned is what the planner skills also check: whether
the skill applies (its precondition, such as hands empty or a key of the door's color, and a
target that some path reaches) and the completion test. So a learned skill ends with the
same :class:`SkillStatus` values: SUCCESS when its sub-task is done, FAILURE at once from a
wrong state (no reachable target, hands full, no key) or later (the wrong object picked up, a
defective key), BUDGET when it wanders past its step budget (the option env counts it).
Without the reachability test, each call of a skill whose target is locked away cost the
whole 64-step budget instead of one step, and llmxhrl on UnlockReach got 2.5 times fewer
decisions from its primitive-step budget and did not learn (0.04 eval success).

The frozen weights are plain arrays (``<type>.npz``) read by a framework-free forward pass, with
``<type>.json`` beside them: the training config, the pretraining wall time and the success
rate measured on fresh sub-task episodes. The shipped ones live in ``llmhrl/skills/weights/``.
"""

from __future__ import annotations

import functools
import hashlib
import json
from importlib import resources
from pathlib import Path

import numpy as np
from minigrid.core.constants import COLOR_NAMES, OBJECT_TO_IDX

from llmhrl.errors import CheckpointMismatch
from llmhrl.skills.base import Skill, SkillLibrary, SkillStatus
from llmhrl.skills.minigrid import (FORWARD, LEFT, RIGHT, GoToObject, OpenBox, OpenDoor, PickupObject,
                                    PlannerSkill, UnlockDoor, minigrid_skills)

VIEW = 25  # 2 * 13 - 1: the whole 13x13 grid is in view wherever the agent stands
HALF = VIEW // 2
N_TYPES = max(OBJECT_TO_IDX.values()) + 1


class SkillType:
    """One learnable skill type: the planner skill class it learns (whose precondition,
    targets, completion and stuck tests it keeps), its object types, its primitive actions
    and the tasks whose states its sub-task episodes start from."""

    def __init__(self, name: str, planner: type[PlannerSkill], objects: tuple[str, ...], tasks: tuple[str, ...]):
        self.name, self.planner, self.objects, self.tasks = name, planner, objects, tasks
        final = planner.final_action
        self.actions = (LEFT, RIGHT, FORWARD) + ((final,) if final is not None else ())

    def make(self, color: str, obj: str, budget: int = 64) -> PlannerSkill:
        """The planner skill ``<verb>:<color>:<obj>`` of this type."""
        if self.planner in (GoToObject, PickupObject):
            return self.planner(color, obj, budget)
        return self.planner(color, budget)


_ALL = ("unlock_reach", "key_corridor_v0", "key_corridor_v1")
SKILL_TYPES: dict[str, SkillType] = {
    t.name: t for t in (
        SkillType("goto", GoToObject, ("ball", "box", "key"), _ALL),
        SkillType("pick", PickupObject, ("ball", "box", "key"), _ALL),
        SkillType("open_door", OpenDoor, ("door",), ("key_corridor_v1",)),
        SkillType("unlock", UnlockDoor, ("door",), _ALL),
        SkillType("open_box", OpenBox, ("box",), _ALL),
    )
}
_TYPE_OF = {t.planner: t for t in SKILL_TYPES.values()}


def skill_types(env_name: str) -> dict:
    """The learnable skill types of an env family."""
    if env_name == "crafter":
        from llmhrl.skills.learned_crafter import CRAFTER_SKILL_TYPES

        return CRAFTER_SKILL_TYPES
    if env_name == "minigrid":
        return SKILL_TYPES
    raise ValueError(f"learned skills exist for env=minigrid and env=crafter, not env={env_name}")


# -- observation ---------------------------------------------------------------------------
def _rotation(d: int) -> int:
    """Quarter turns that bring direction ``d`` to "up" in the view (checked in the tests)."""
    return (3 - d) % 4


def skill_view(env, target_cells) -> np.ndarray:
    """[25, 25, 3] egocentric view: object type, target flag, door state (see module doc)."""
    canvas = _canvas(env, target_cells)
    ax, ay = int(env.agent_pos[0]), int(env.agent_pos[1])
    view = canvas[ax:ax + VIEW, ay:ay + VIEW]  # agent at [HALF, HALF]; indexed [x, y]
    return np.ascontiguousarray(np.rot90(view, _rotation(int(env.agent_dir)), axes=(0, 1)))


def _canvas(env, target_cells) -> np.ndarray:
    """The grid's channels padded by HALF cells of "outside". Kept on the env per grid version
    and target set (the agent's moves change neither), so a skill's steps only crop it."""
    targets = frozenset(target_cells)
    version = getattr(env, "grid_version", None)
    key = (id(env.grid), version, targets)
    cached = env.__dict__.get("_llmhrl_canvas")
    if version is not None and cached is not None and cached[0] == key:
        return cached[1]
    w, h = env.grid.width, env.grid.height
    canvas = np.zeros((w + 2 * HALF, h + 2 * HALF, 3), dtype=np.int64)
    img = _encode(env)
    canvas[HALF:HALF + w, HALF:HALF + h, 0] = img[..., 0]
    canvas[HALF:HALF + w, HALF:HALF + h, 2] = np.where(img[..., 0] == OBJECT_TO_IDX["door"], img[..., 2], 0)
    for x, y in targets:
        canvas[HALF + x, HALF + y, 1] = 1
    env._llmhrl_canvas = (key, canvas)
    return canvas


def _encode(env) -> np.ndarray:
    """The grid's (type, color, state) encoding without the agent (the agent is the centre)."""
    enc = getattr(env, "_encode_grid", None)
    return enc() if enc is not None else env.grid.encode()


def skill_obs(env, skill: PlannerSkill) -> dict[str, np.ndarray]:
    """What a learned skill's policy sees when running ``skill`` (its targets marked)."""
    c = env.carrying
    return {"view": skill_view(env, skill.targets(env)),
            "carrying": np.array([OBJECT_TO_IDX[c.type] if c is not None else 0], dtype=np.int64)}


def obs_spec() -> dict:
    """key -> (shape, categories per channel), as the option env's ``observation_spec``."""
    return {"view": ((VIEW, VIEW, 3), (N_TYPES, 2, 3)), "carrying": ((1,), N_TYPES)}


# -- frozen policy -------------------------------------------------------------------------
class FrozenPolicy:
    """A pretrained network as arrays, evaluated with numpy: the high-level learner's network,
    exported. Each observation array is embedded (a grid of multi-channel cells sums one table
    per channel: ``obs.<key>.<c>``; another array embeds each element: ``obs.<key>``), the
    embeddings are concatenated in key order, then a tanh trunk and a tanh MLP head."""

    def __init__(self, arrays: dict[str, np.ndarray], meta: dict, path: Path | None = None):
        self.meta, self.path = meta, path
        self.sha256 = None  # of the .npz file it was loaded from
        self.arrays = {k: np.asarray(v, dtype=np.float32) for k, v in arrays.items()}
        keys = sorted({k.split(".")[1] for k in self.arrays if k.startswith("obs.")})
        self.tables = []
        for key in keys:
            if f"obs.{key}" in self.arrays:
                self.tables.append((key, None, self.arrays[f"obs.{key}"]))
            else:
                n = sum(1 for k in self.arrays if k.startswith(f"obs.{key}."))
                self.tables.append((key, [self.arrays[f"obs.{key}.{c}"] for c in range(n)], None))
        f = self.arrays
        self.w1, self.b1 = f["trunk.w"], f["trunk.b"]
        self.w2, self.b2 = f["head.0.w"], f["head.0.b"]
        self.w3, self.b3 = f["head.1.w"], f["head.1.b"]

    @classmethod
    def load(cls, path: Path | str) -> FrozenPolicy:
        """Load ``<type>.npz`` (and its ``.json``); one copy per file and process, shared by
        every skill and env that uses it."""
        p = Path(path)
        if not p.exists() and _shipped_part(p) is not None:
            # a checkpoint of older code names the shipped weights of the checkout that made it
            # (a worktree since removed, another clone): they are this package's shipped weights
            p = _shipped_root() / _shipped_part(p)
        return _load(str(p.resolve().with_suffix(".npz")))

    def __reduce__(self):
        # a checkpoint stores where the frozen weights are (the shipped ones relative to the
        # package, so a run resumes from another checkout) and their content hash, not a copy
        if self.path is None:
            return (FrozenPolicy, (self.arrays, self.meta))
        part = _shipped_part(self.path)
        ref = f"{SHIPPED}{part.as_posix()}" if part is not None else str(self.path)
        return (_restore, (ref, self.sha256))

    def logits(self, obs: dict[str, np.ndarray]) -> np.ndarray:
        parts = []
        for key, channels, table in self.tables:
            x = obs[key]
            if channels is None:
                parts.append(table[x].ravel())
            else:
                parts.append(sum(t[x[..., c]] for c, t in enumerate(channels)).ravel())
        h = np.tanh(self.w1 @ np.concatenate(parts) + self.b1)
        return self.w3 @ np.tanh(self.w2 @ h + self.b2) + self.b3


SHIPPED = "shipped:"


def _shipped_root() -> Path:
    return Path(str(resources.files("llmhrl.skills") / "weights"))


def _shipped_part(path: Path) -> Path | None:
    """``<env>/<type>.npz`` where ``path`` is a shipped weights file (of this checkout or of
    another one: ``.../llmhrl/skills/weights/<env>/<type>.npz``), else None."""
    parts = Path(path).parts
    if len(parts) >= 5 and parts[-5:-2] == ("llmhrl", "skills", "weights"):
        return Path(*parts[-2:])
    return None


def _sha256(path: Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def _restore(ref: str, sha256: str) -> FrozenPolicy:
    """The frozen policy a checkpoint names, refused where its weights changed since."""
    path = _shipped_root() / ref[len(SHIPPED):] if ref.startswith(SHIPPED) else Path(ref)
    if not path.exists():
        raise CheckpointMismatch(
            f"the checkpoint's learned skills use {path}, which is gone: restore that file, "
            f"or start the run afresh in a new output directory")
    if _sha256(path) != sha256:
        raise CheckpointMismatch(
            f"the learned-skill weights {path} changed since this checkpoint was written, so "
            f"resuming would mix two skill libraries: restore the old weights (git checkout), or "
            f"start the run afresh in a new output directory")
    return FrozenPolicy.load(path)


@functools.lru_cache(maxsize=None)
def _load(path: str) -> FrozenPolicy:
    p = Path(path)
    with np.load(p) as z:
        arrays = dict(z)
    meta_path = p.with_suffix(".json")
    meta = json.loads(meta_path.read_text()) if meta_path.exists() else {}
    policy = FrozenPolicy(arrays, meta, p)
    policy.sha256 = _sha256(p)
    return policy


def weights_dir(env_name: str = "minigrid") -> Path:
    """The shipped weights of an env's learned skills (inside the installed package)."""
    return Path(str(resources.files("llmhrl.skills") / "weights" / env_name))


def load_policies(directory: Path | str | None = None, env: str = "minigrid",
                  types=None) -> dict[str, FrozenPolicy]:
    """The frozen policy of each skill type of ``env`` from ``directory`` (default: shipped)."""
    types = skill_types(env) if types is None else types
    directory = Path(directory) if directory else weights_dir(env)
    missing = [t for t in types if not (directory / f"{t}.npz").exists()]
    if missing:
        raise FileNotFoundError(
            f"no learned-skill weights for {', '.join(missing)} in {directory}: train them with "
            f"`llmhrl skills pretrain env={env}` (writes runs/skills/{env}/<type>/) and point "
            f"skills.weights at a directory of their .npz/.json files, or use skills=planner")
    return {t: FrozenPolicy.load(directory / f"{t}.npz") for t in types}


def choose(logits: np.ndarray, rng: np.random.Generator | None, temperature: float = 1.0) -> int:
    """An action index: sampled from softmax(logits / temperature) with ``rng``, or the argmax
    without."""
    if rng is None:
        return int(np.argmax(logits))
    z = logits / temperature
    p = np.exp(z - z.max())
    return int(rng.choice(len(p), p=p / p.sum()))


class LoopEscape:
    """A frozen policy sees no history, so where it is wrong it can walk the same short cycle
    until its budget runs out (on KeyCorridor v1, 4-5% of the pick-key and go-to-ball calls of
    an exploring high level did). A learned skill therefore counts the poses it stood in during
    the current call; from the ``after``-th return to a pose on, it samples at temperature
    ``1 + returns`` there, which breaks the cycle. Shortest paths never return to a pose, so a
    policy that is right is not changed. ``after=None`` turns it off."""

    def __init__(self, after: int | None = 1):
        self.after = after
        self.visits: dict = {}

    def reset(self) -> None:
        self.visits = {}

    def temperature(self, pose) -> float:
        if self.after is None:
            return 1.0
        n = self.visits.get(pose, 0)
        self.visits[pose] = n + 1
        return 1.0 + n if n >= self.after else 1.0

    def act(self, logits: np.ndarray, pose, rng: np.random.Generator, sample: bool) -> int:
        """The action index for ``logits`` at ``pose``: as :func:`choose` (sampled or argmax)
        until the pose has been returned to ``after`` times, then sampled at a higher
        temperature (with ``rng`` also when the skill acts by argmax)."""
        t = self.temperature(pose)
        return choose(logits, rng if sample or t > 1.0 else None, t)


class LearnedSkill(Skill):
    """A frozen policy run as a skill: the planner skill it replaces (same description) decides
    whether it applies (precondition and a target some path reaches), when it is done and
    when it is stuck; the policy does all the acting."""

    def __init__(self, spec: PlannerSkill, policy: FrozenPolicy, sample: bool = False, seed: int = 0,
                 escape: int | None = 1):
        super().__init__(spec.description, spec.budget)
        self.spec, self.policy, self.sample = spec, policy, sample
        self.actions = _TYPE_OF[type(spec)].actions
        self.rng = np.random.default_rng(seed)
        self.escape = LoopEscape(escape)
        self._last = None

    def begin(self, env) -> None:
        self.spec.begin(env)
        self.escape.reset()
        self._last = None

    def act(self, env) -> int | SkillStatus:
        spec = self.spec
        if not spec.applies:
            return SkillStatus.FAILURE
        if spec.done(env):
            return SkillStatus.SUCCESS
        if spec.stuck(env, self._last):
            return SkillStatus.FAILURE
        logits = self.policy.logits(skill_obs(env, spec))
        pose = (int(env.agent_pos[0]), int(env.agent_pos[1]), int(env.agent_dir))
        self._last = self.actions[self.escape.act(logits, pose, self.rng, self.sample)]
        return self._last


def learned_minigrid_skills(directory: Path | str | None = None, colors=COLOR_NAMES, budget: int = 64,
                            sample: bool = False, seed: int = 0, escape: int | None = 1) -> SkillLibrary:
    """The MiniGrid library of :func:`~llmhrl.skills.minigrid.minigrid_skills`, in the same order
    and with the same descriptions, with each skill's acting learned (Drop stays a two-step
    controller)."""
    pol = load_policies(directory)
    planner = minigrid_skills(colors, budget)
    skills = [LearnedSkill(s, pol[_TYPE_OF[type(s)].name], sample, seed, escape) if type(s) in _TYPE_OF else s
              for s in planner.skills]
    return SkillLibrary(skills, noop_action=planner.noop_action)
