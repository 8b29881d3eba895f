"""Pretraining of the learned low-level skills: PPO on sub-task episodes, then freeze.

``llmhrl skills pretrain env=minigrid`` trains one policy per skill type
(:data:`llmhrl.skills.learned.SKILL_TYPES`) with the high-level PPO learner's code (TorchRL's
``ClipPPOLoss``, GAE, the same collector) on :class:`~llmhrl.skills.subtasks.SubtaskEnv`
episodes, and writes for each type into ``skills.pretrain.out/<type>/``:

- ``metrics.jsonl`` (one line per iteration) and ``checkpoint.pt`` (an interrupted pretraining
  resumes from it to the same result);
- ``<type>.npz``: the frozen weights as float16 arrays, and ``<type>.json``: the training config,
  the wall time and the success rate measured on fresh sub-task episodes.

Copy the ``.npz``/``.json`` pairs to a directory and point ``skills.weights`` at it, or run
``make pretrain-skills``, which retrains the shipped ones in ``llmhrl/skills/weights/``.
"""

from __future__ import annotations

import copy
import json
import logging
import os
import shutil
import time
from dataclasses import fields
from pathlib import Path

import numpy as np
import torch
from omegaconf import DictConfig, OmegaConf

from llmhrl import forkserver
from llmhrl.envs import make_task
from llmhrl.errors import CheckpointMismatch
from llmhrl.learners.ppo import PPOConfig, PPOLearner
from llmhrl.learners.rollout import Collector
from llmhrl.provenance import code_version
from llmhrl.runner import build, checks, machine
from llmhrl.runner.progress import Progress
from llmhrl.runner.rundir import clash_text, config_clash, trim_metrics
from llmhrl.runner.train import restore, save_checkpoint
from llmhrl.skills.base import SkillStatus, run_skill
from llmhrl.skills.learned import SKILL_TYPES, FrozenPolicy, obs_spec, skill_types
from llmhrl.skills.subtasks import SubtaskEnv

EVAL_SEED_BASE = 7_000_000  # evaluation episodes never start where training episodes did


def check(cfg: DictConfig) -> list[str]:
    try:
        known = skill_types(cfg.env.name)
    except ValueError as e:
        raise build.ConfigError(str(e)) from None
    types = list(settings(cfg).types)
    unknown = [t for t in types if t not in known]
    if unknown:
        raise build.ConfigError(f"unknown {cfg.env.name} skill type(s) {unknown}; choose from {list(known)}")
    if int(settings(cfg).get("jobs", 1)) < 1:
        raise build.ConfigError(f"skills.pretrain.jobs must be >= 1, got {settings(cfg).jobs}")
    # the env's settings as merged (Crafter's replace MiniGrid's), checked as the run's are and
    # named where they are set: the learner under skills.pretrain, the budgets under the env's section
    p = settings(cfg)
    section = "skills.pretrain" if cfg.env.name == "minigrid" else "skills.pretrain.crafter"
    view = OmegaConf.create({"skills": {"pretrain": {"learner": p.learner}}})
    OmegaConf.update(view, section, {k: p.get(k) for k in ("env_steps", "eval_episodes", "steps")}, merge=True)
    checks.check_learner(view, "skills.pretrain.learner", "conf/skills/learned.yaml")
    for key in ("env_steps", "eval_episodes", *(f"steps.{t}" for t in p.get("steps") or {})):
        checks._whole(view, f"{section}.{key}", 1, " (conf/skills/learned.yaml)")
    _order(settings(cfg), types)  # an init_from cycle would wait forever
    return types


def settings(cfg: DictConfig) -> DictConfig:
    """The pretraining settings of the config's env (MiniGrid's, with Crafter's overrides)."""
    p = cfg.skills.pretrain
    if cfg.env.name == "minigrid":
        return p
    return OmegaConf.merge({k: v for k, v in p.items() if k != "crafter"}, p.crafter)


def sub_env(cfg: DictConfig, name: str):
    p = settings(cfg)
    if cfg.env.name == "crafter":
        from llmhrl.skills.crafter import crafter_skills
        from llmhrl.skills.learned_crafter import CRAFTER_SKILL_TYPES, CrafterSubtaskEnv

        game = OmegaConf.to_container(cfg.env.game, resolve=True)
        return CrafterSubtaskEnv(CRAFTER_SKILL_TYPES[name], lambda t: make_task(t, **game),
                                 crafter_skills(int(cfg.env.skill_budget)), budget=int(cfg.env.skill_budget),
                                 shaping=float(p.shaping), step_cost=float(p.step_cost), reuse=int(p.reuse),
                                 death_penalty=float(p.death_penalty), explore=float(p.explore),
                                 zombies=float(p.zombies), damage_penalty=float(p.damage_penalty),
                                 night=float(p.get("night", 0.0)),
                                 defeat_reward=float(p.get("defeat_reward", 0.0)))
    from llmhrl.skills.minigrid import minigrid_skills

    return SubtaskEnv(SKILL_TYPES[name], make_task, minigrid_skills(budget=int(cfg.env.skill_budget)),
                      budget=int(cfg.env.skill_budget), shaping=float(p.shaping), step_cost=float(p.step_cost),
                      explore=float(p.explore), roam=float(p.get("roam", 0.0)))


def _spec(cfg: DictConfig, sub) -> dict:
    if cfg.env.name == "crafter":
        from llmhrl.skills.learned_crafter import crafter_obs_spec

        return crafter_obs_spec(sub.env)
    return obs_spec()


def _learner(cfg: DictConfig, n_actions: int, spec: dict | None = None) -> PPOLearner:
    names = {f.name for f in fields(PPOConfig)}
    lcfg = PPOConfig(**{k: v for k, v in settings(cfg).learner.items() if k in names}, skill_head=False)
    return PPOLearner(spec or obs_spec(), n_actions, lcfg)


def export(learner: PPOLearner) -> dict[str, np.ndarray]:
    """The learner's actor as the arrays :class:`FrozenPolicy` reads (float16)."""
    trunk = learner.common.module
    head = learner.actor.module[0].module.head
    arrays = {}
    for key in trunk.encoder.keys:
        emb = trunk.encoder.embeds[key]
        if trunk.encoder.grid[key]:
            arrays.update({f"obs.{key}.{c}": t.weight for c, t in enumerate(emb)})
        else:
            arrays[f"obs.{key}"] = emb.weight
    arrays.update({
        "trunk.w": trunk.net[0].weight, "trunk.b": trunk.net[0].bias,
        "head.0.w": head[0].weight, "head.0.b": head[0].bias,
        "head.1.w": head[2].weight, "head.1.b": head[2].bias,
    })
    return {k: v.detach().cpu().numpy().astype(np.float16) for k, v in arrays.items()}


def pretrain_all(cfg: DictConfig, progress: bool = True) -> dict[str, dict]:
    """Pretrain every listed type. With ``skills.pretrain.jobs`` > 1, types whose ``init_from``
    source has finished train side by side in worker processes, each seeded as it would be alone
    and with ``train.torch_threads=auto`` resolved to ``cores // jobs``: the same weights as one
    job at that thread count."""
    types = check(cfg)
    out = Path(settings(cfg).out)
    for t in types:  # before anything trains: a clash found after hours of other types' training
        check_resumes_the_same(cfg, t, out / t)
    jobs = int(settings(cfg).get("jobs", 1))
    if jobs == 1 or len(types) == 1:
        return {t: pretrain(cfg, t, out / t, progress) for t in types}
    return _pretrain_parallel(cfg, types, out, jobs)


def _order(p: DictConfig, types: list[str]) -> dict[str, str | None]:
    """Each listed type's prerequisite among the listed types (its ``init_from`` source), or None.
    A source that is not listed must already be pretrained (its checkpoint is read)."""
    deps = {t: (_init_from(p, t) if _init_from(p, t) in types else None) for t in types}
    for t in types:
        seen, u = {t}, deps[t]
        while u is not None:
            if u in seen:
                raise build.ConfigError(f"skills.pretrain.init_from has a cycle through {t!r}")
            seen.add(u)
            u = deps[u]
    return deps


def _pretrain_worker(container: dict, name: str, out: str) -> dict:
    return pretrain(OmegaConf.create(container), name, Path(out), progress=False)


def _pretrain_parallel(cfg: DictConfig, types: list[str], out: Path, jobs: int) -> dict[str, dict]:
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

    deps = _order(settings(cfg), types)
    container = OmegaConf.to_container(cfg, resolve=True)
    if str(cfg.train.torch_threads) == "auto":
        container["train"]["torch_threads"] = max(1, machine._cores() // jobs)
    metas: dict[str, dict] = {}
    running: dict = {}
    # each worker forks from a server that imported this module once (llmhrl/forkserver.py)
    pool = ProcessPoolExecutor(max_workers=jobs, mp_context=forkserver.context([__name__]),
                               initializer=forkserver.adopt, initargs=(dict(os.environ),))
    try:
        while len(metas) < len(types):
            for t in types:
                ready = deps[t] is None or deps[t] in metas
                if t not in metas and t not in running.values() and ready and len(running) < jobs:
                    print(f"skills pretrain {t}: started ({len(running) + 1} of {jobs} jobs)", flush=True)
                    running[pool.submit(_pretrain_worker, container, t, str(out / t))] = t
            done, _ = wait(running, return_when=FIRST_COMPLETED)
            for fut in done:
                t = running.pop(fut)
                metas[t] = fut.result()  # a failed type raises here
                print(f"skills pretrain {t}: done in {metas[t]['pretrain_wall_s']:.0f} s, learned success "
                      f"{metas[t]['learned_success']:.3f}", flush=True)
    except BaseException:
        # a failed type (or Ctrl-C) stops the others now instead of after their whole budgets;
        # finished types are kept, and the stopped ones resume from their last checkpoint
        for proc in list(getattr(pool, "_processes", {}).values()):
            proc.terminate()
        raise
    finally:
        pool.shutdown(wait=True, cancel_futures=True)
    return {t: metas[t] for t in types}


# the pretraining settings that say how a type is run, not what it learns: they may change
# between starts; its budget may grow while it is unfinished (a checkpoint continues to it)
_PRETRAIN_OPERATIONAL = ("types", "out", "jobs", "eval_episodes", "crafter")


def type_settings(cfg: DictConfig, name: str) -> dict:
    """What skill type ``name``'s training computes from: its env's pretraining settings for it
    (its own budget and ``init_from`` source, not the other types'), the env's skill budget and
    game settings, and the seed. Kept in ``<out>/settings.json``; a checkpoint resumes, and a
    finished type is skipped, only under the same."""
    p = settings(cfg)
    own = {k: v for k, v in OmegaConf.to_container(p, resolve=True).items()
           if k not in (*_PRETRAIN_OPERATIONAL, "steps", "env_steps", "finetune", "init_from")}
    ft = p.get("finetune") or {}
    main = int((p.get("steps") or {}).get(name, p.env_steps))
    tuned = name in (ft.get("types") or [])
    own.update(env=str(cfg.env.name), seed=int(cfg.seed), skill_budget=int(cfg.env.skill_budget),
               init_from=_init_from(p, name), env_steps=main,
               # the fine-tuning stage's starts matter only where it runs
               finetune={"env_steps": int(ft.env_steps), "roam": float(ft.roam)} if tuned else {"env_steps": 0})
    if cfg.env.name == "crafter":
        own["game"] = OmegaConf.to_container(cfg.env.game, resolve=True)
    return own


def check_resumes_the_same(cfg: DictConfig, name: str, out: Path) -> None:
    """Refuses to resume a checkpoint, or to skip a finished type, that was started with other
    settings (:func:`type_settings`) than this pretraining's: resuming would mix two trainings,
    and skipping would report the other one's weights and success as this one's. An unfinished
    type may continue to a larger budget. Directories written before ``settings.json`` existed
    are not checked."""
    started = out / "settings.json"
    finished = (out / f"{name}.json").exists()
    if cfg.train.force or not started.exists() or not (finished or (out / "checkpoint.pt").exists()):
        return
    now = type_settings(cfg, name)
    then = json.loads(started.read_text())
    budgets = ("env_steps", "finetune.env_steps")
    clash = [line for line in config_clash(then, now, uses_prior=False)
             if finished or line.split(":")[0] not in budgets]
    if not clash:
        return
    what, why = (("a finished pretraining", "skipping it would report its weights and success as this one's")
                 if finished else ("the checkpoint of a pretraining", "resuming it would mix two trainings"))
    grow = finished and all(line.split(":")[0] in budgets for line in clash)
    fixes = (f"Delete {out / (name + '.json')} to continue it from its checkpoint to the new budget, rerun"
             if grow else "Rerun")
    raise CheckpointMismatch(
        f"skills pretrain {name}: {out} holds {what} with other settings ({clash_text(clash)}): "
        f"{why}. {fixes} with the settings of its settings.json, add train.force=true to retrain it "
        f"from scratch, or choose another skills.pretrain.out")


def pretrain(cfg: DictConfig, name: str, out: Path, progress: bool = True) -> dict:
    """Train skill type ``name`` into ``out``; returns its metadata (skips a finished type)."""
    check_resumes_the_same(cfg, name, out)
    meta_path = out / f"{name}.json"
    if meta_path.exists() and not cfg.train.force:
        return json.loads(meta_path.read_text())
    out.mkdir(parents=True, exist_ok=True)
    p = settings(cfg)
    seed = int(cfg.seed)
    threads = machine.threads(cfg.train.torch_threads)
    machine.set_threads(threads)
    warning = machine.crowded(threads)
    if warning:
        logging.getLogger("llmhrl.skills").warning(f"skills pretrain {name}: {warning}")
    torch.manual_seed(seed)
    envs = [sub_env(cfg, name) for _ in range(int(p.learner.num_envs))]
    learner = _learner(cfg, envs[0].n_actions, _spec(cfg, envs[0]))
    collector = Collector(envs, learner, envs[0].n_actions, seed=seed)
    gen = torch.Generator().manual_seed(seed)
    main = int((p.get("steps") or {}).get(name, p.env_steps))
    ft = p.get("finetune") or {}
    extra = int(ft.get("env_steps", 0)) if name in (ft.get("types") or []) else 0
    budget = main + extra
    iteration, episodes = 0, 0
    ckpt, metrics = out / "checkpoint.pt", out / "metrics.jsonl"
    ckpt_main = out / "checkpoint_main.pt"  # the end of the main stage: what init_from reads
    if cfg.train.force:
        ckpt.unlink(missing_ok=True)
        ckpt_main.unlink(missing_ok=True)
    save_atomic_json(type_settings(cfg, name), out / "settings.json")
    if ckpt.exists():
        collector, state = restore(ckpt, learner, gen)
        iteration, episodes = state["iteration"], state["episodes"]
    elif _init_from(p, name):
        _warm_start(learner, out.parent / _init_from(p, name))
    trim_metrics(metrics, iteration)
    wall0 = _wall(metrics)
    bar = Progress(budget, initial=min(collector.env_steps, budget), unit="step", enabled=progress,
                   desc=f"skill {name}")
    t0 = time.perf_counter()
    while collector.env_steps < budget:
        if extra and collector.env_steps >= main:
            if not ckpt_main.exists():
                shutil.copy2(ckpt, ckpt_main)
            for e in collector.envs:  # the fine-tuning stage's starts
                e.roam = float(ft.roam)
        t_it = time.perf_counter()
        s0 = collector.env_steps
        batch = collector.collect(int(p.learner.rollout_len), None, 0.0)
        learner.advantages(batch, learner.value(learner.obs_td(collector.obs)))
        losses = learner.update(batch, gen)
        iteration += 1
        done = collector.drain()
        episodes += len(done)
        row = {"iteration": iteration, "env_steps": collector.env_steps, "episodes": episodes,
               "train_success": float(np.mean([e["success"] for e in done])) if done else None,
               "mean_length": float(np.mean([e["decisions"] for e in done])) if done else None,
               "steps_per_s": (collector.env_steps - s0) / (time.perf_counter() - t_it),
               "wall_s": wall0 + time.perf_counter() - t0, **losses}
        with metrics.open("a") as f:
            f.write(json.dumps(row) + "\n")
        bar.update_to(collector.env_steps, success=f"{row['train_success'] or 0:.2f}",
                      sps=f"{row['steps_per_s']:.0f}")
        if (iteration % int(cfg.train.checkpoint_every) == 0 or collector.env_steps >= budget
                or (extra and s0 < main <= collector.env_steps)):
            save_checkpoint(ckpt, learner, collector, gen, iteration, collector.env_steps, episodes, None)
    bar.close()
    wall = wall0 + time.perf_counter() - t0
    arrays = export(learner)
    np.savez_compressed(out / f"{name}.npz", **arrays)
    policy = FrozenPolicy(arrays, {})
    result = evaluate_type(cfg, name, policy, int(p.eval_episodes))
    meta = {"skill_type": name, "env": cfg.env.name, "seed": seed, "train_env_steps": collector.env_steps,
            "pretrain_wall_s": wall, "code": code_version(), "eval_episodes": int(p.eval_episodes), **result,
            "eval_settings": _eval_settings(cfg, 0),
            "config": OmegaConf.to_container(p, resolve=True),
            # the types after the first start from its trunk, so they retrain in one run
            "retrain": f"llmhrl skills pretrain env={cfg.env.name} train.force=true (make pretrain-skills)"}
    save_atomic_json(meta, meta_path)
    return meta


def _init_from(p: DictConfig, name: str) -> str | None:
    """The skill type whose trunk ``name`` starts from (``init_from``: a type, or a mapping
    with a ``default``); None for itself or for none."""
    src = p.get("init_from")
    if src is not None and not isinstance(src, str):
        src = src.get(name, src.get("default"))
    return None if src in (None, name) else str(src)


def _warm_start(learner: PPOLearner, src: Path) -> None:
    """Start a skill type's observation trunk from another type's (its navigation is shared),
    as it was at the end of that type's main stage (before any fine-tuning); the action head
    and the critic start fresh, since the action sets differ."""
    path = src / "checkpoint_main.pt"
    if not path.exists():
        path = src / "checkpoint.pt"
    if not path.exists():
        raise build.ConfigError(f"skills.pretrain.init_from: no checkpoint at {path}; pretrain that "
                                f"skill type first (it is listed first in skills.pretrain.types)")
    state = torch.load(path, weights_only=False)["learner"]
    learner.common.load_state_dict(state["common"])


def _wall(metrics: Path) -> float:
    """Wall time already spent by a resumed pretraining (from its metrics)."""
    if not metrics.exists() or not metrics.read_text().strip():
        return 0.0
    return float(json.loads(metrics.read_text().splitlines()[-1])["wall_s"])


def _eval_settings(cfg: DictConfig, seed: int) -> dict:
    """How a success rate was measured: the evaluation seed and how the learned skills ran."""
    return {"seed": seed, "sample": bool(cfg.skills.sample), "escape": cfg.skills.get("escape", 1)}


def record_eval(cfg: DictConfig, meta_path: Path, result: dict, episodes: int, seed: int) -> None:
    """Write a new measurement (:func:`evaluate_type`) into a weights' ``.json``, replacing the
    one taken at pretraining; the training config and wall time stay."""
    meta = json.loads(Path(meta_path).read_text()) if Path(meta_path).exists() else {}
    meta.update(result, eval_episodes=episodes, eval_settings=_eval_settings(cfg, seed))
    save_atomic_json(meta, Path(meta_path))


def save_atomic_json(obj: dict, path: Path) -> None:
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps(obj, indent=2))
    tmp.replace(path)


def evaluate_type(cfg: DictConfig, name: str, policy: FrozenPolicy, episodes: int, seed: int = 0) -> dict:
    """Success rate and mean length of the learned skill and of the planner skill with the same
    description, from the same fresh sub-task starts."""
    sub = sub_env(cfg, name)
    res = {"learned": [], "planner": []}
    for ep in range(episodes):
        sub.reset(seed=EVAL_SEED_BASE + seed * 100_000 + ep)
        for kind in ("learned", "planner"):
            env = copy.deepcopy(sub.env)
            skill = (sub.learned_skill(policy, int(cfg.env.skill_budget), bool(cfg.skills.sample),
                                       seed * 100_000 + ep, cfg.skills.get("escape", 1))
                     if kind == "learned" else sub.planner_skill())
            status, k = run_skill(skill, env)
            res[kind].append((status is SkillStatus.SUCCESS, k))
    out = {}
    for kind, rows in res.items():
        ok = [s for s, _ in rows]
        out[f"{kind}_success"] = float(np.mean(ok))
        out[f"{kind}_mean_length"] = float(np.mean([k for s, k in rows if s])) if any(ok) else None
    out["success_rate"] = out["learned_success"]
    return out


def ship(src: Path, dst: Path) -> list[Path]:
    """Copy the frozen ``<type>.npz``/``.json`` pairs of a pretraining into a weights directory."""
    dst.mkdir(parents=True, exist_ok=True)
    copied = []
    for npz in sorted(Path(src).glob("*/*.npz")):
        for f in (npz, npz.with_suffix(".json")):
            shutil.copy2(f, dst / f.name)
            copied.append(dst / f.name)
    return copied
