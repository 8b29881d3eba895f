"""Training entry point: config -> parts -> LLMxHRL training loop -> run directory.

Run directory (Hydra's output dir): ``config.yaml`` (resolved), ``metrics.jsonl`` (one line per
iteration), ``checkpoint.pt`` (everything needed to resume exactly), ``eval.json``.
A run whose ``eval.json`` exists is skipped; a run with a checkpoint resumes from it.
"""

from __future__ import annotations

import fcntl
import json
import pickle
import time
from pathlib import Path

import numpy as np
import torch
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf

from llmhrl.errors import CheckpointMismatch
from llmhrl.learners.schedules import lambda_at
from llmhrl.priors.llm import PriorUnavailable
from llmhrl.runner import build, machine, resolvers  # noqa: F401  (config resolvers)
from llmhrl.runner.conf import CONF_DIR  # noqa: F401  (re-exported: tests and tools compose with it)
from llmhrl.runner.conf import task_skills_settings
from llmhrl.runner.evaluate import evaluate, evaluate_fixed
from llmhrl.runner.loggers import make_logger
from llmhrl.runner.progress import Progress
from llmhrl.runner.rundir import (LOADED_VERSION, clash_text, config_clash, run_name, save_atomic, trim_metrics,  # noqa: F401
                                  write_eval)
from llmhrl.runner.runlog import RunLog


def run_dir() -> Path:
    try:
        return Path(HydraConfig.get().runtime.output_dir)
    except ValueError:  # not under Hydra (e.g. compose in tests)
        return Path.cwd()


def train(cfg: DictConfig, out: Path, checked: bool = False) -> dict:
    """Train one run into ``out``; returns the evaluation dict.

    The config is checked first (:func:`build.check`, which also reaches an LLM prior's server
    once), unless ``checked``: the entry point checks it before importing this module. The run's
    parts are then built without checking the prior's access again.

    The run directory is locked while a process works in it: two jobs of a sweep that share a
    directory (a method that builds no prior, swept over prior settings) run one after the
    other, and the second finds the first's eval.json and skips."""
    if not checked:
        build.check(cfg)
    out.mkdir(parents=True, exist_ok=True)
    with (out / ".lock").open("w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)  # released when the file closes
        log = RunLog(out, run_name(cfg))
        try:
            result = _train(cfg, out, log)
        except BaseException as e:
            first = str(e).splitlines()[0] if str(e) else ""
            then = ("its checkpoint cannot resume here (the error says why and what to do)"
                    if isinstance(e, CheckpointMismatch) else
                    "the same command resumes from its last checkpoint" if (out / "checkpoint.pt").exists()
                    else "no checkpoint yet: the same command starts it again")
            log.error(f"stopped by {type(e).__name__}{': ' + first if first else ''}; {then}")
            raise
        finally:
            log.close()
        return result


def _check_resumes_the_same_run(cfg: DictConfig, out: Path) -> None:
    """A checkpoint resumes only the run it was written by, and a finished run is skipped only
    for the run it is: the same command, up to settings of how the run is carried out (progress,
    checkpoint interval, threads, evaluation, logging). Another method, task, prior or budget in
    the same directory would mix two runs into one, or report one's result as the other's."""
    started = out / "config.yaml"
    finished = (out / "eval.json").exists()
    if cfg.train.force or not (finished or (out / "checkpoint.pt").exists()) or not started.exists():
        return
    clash = config_clash(OmegaConf.to_container(OmegaConf.load(started)),
                         OmegaConf.to_container(cfg, resolve=True), bool(cfg.method.use_prior))
    if clash:
        what, why = (("a finished run", "skipping as finished would report its result as this run's")
                     if finished else ("the checkpoint of a run", "resuming it would mix two runs"))
        raise CheckpointMismatch(
            f"{out} holds {what} started with other settings ({clash_text(clash)}): {why}. "
            f"Rerun with the settings of its config.yaml, add train.force=true to retrain it from "
            f"scratch, or give this run another hydra.run.dir")


def _train(cfg: DictConfig, out: Path, log: RunLog) -> dict:
    _check_resumes_the_same_run(cfg, out)
    if (out / "eval.json").exists() and not cfg.train.force:
        done = json.loads((out / "eval.json").read_text())
        log.info(f"finished before (eval success {done.get('success_rate', float('nan')):.2f}, "
                 f"eval.json in {out}); skipped (train.force=true retrains it)")
        return done
    cfg.train.torch_threads = machine.threads(cfg.train.torch_threads, cfg.learner)  # recorded as a number
    (out / "config.yaml").write_text(OmegaConf.to_yaml(cfg, resolve=True))
    machine.set_threads(cfg.train.torch_threads)
    torch.manual_seed(cfg.seed)
    if not cfg.method.get("learns", True):
        log.info(f"{cfg.method.name} does not learn; evaluating it ({out})")
        return _ended(log, run_fixed(cfg, out), deployed_prior=cfg.method.use_prior)
    if cfg.learner.name == "qlearning":  # tabular, budgeted in episodes
        from llmhrl.runner.tabular import train_tabular

        log.info(f"tabular Q-learning, {cfg.train.episodes} episodes ({out})")
        return _ended(log, train_tabular(cfg, out, log.progress))

    async_actors = cfg.learner.name == "impala"  # actors build their own envs and prior
    envs = [build.option_env(cfg) for _ in range(1 if async_actors else cfg.learner.num_envs)]
    skills = envs[0].library.descriptions
    learner = build.learner(cfg, envs[0])
    provider = build.prior_provider(cfg, preflight=False) if cfg.method.use_prior else None
    prior_fn = build.prior_fn(provider, skills) if provider and not async_actors else None
    collector = build.collector(cfg, learner, None if async_actors else envs)
    gen = torch.Generator().manual_seed(cfg.seed)
    budget = int(cfg.train.env_steps)
    iteration, hl_steps, episodes, wall_before = 0, 0, 0, 0.0

    ckpt_path = out / "checkpoint.pt"
    metrics_path = out / "metrics.jsonl"
    if cfg.train.force:  # retrain from scratch: a finished run's checkpoint must not resume
        ckpt_path.unlink(missing_ok=True)
    if ckpt_path.exists():
        collector, state = restore(ckpt_path, learner, gen)
        iteration, hl_steps, episodes = state["iteration"], state["hl_steps"], state["episodes"]
        wall_before = state.get("wall_s")  # None: a checkpoint of older code, which did not count it
        if provider is not None and state.get("prior") is not None:
            provider.load_state(state["prior"])
    trim_metrics(metrics_path, iteration)  # 0 when the run starts afresh
    log.info(f"prior {_prior_name(provider)}, {cfg.learner.name}, "
             f"{OmegaConf.select(cfg, 'skills.name', default='planner')} skills, {budget} primitive "
             f"steps, {cfg.train.torch_threads} torch thread(s), code {LOADED_VERSION}; run directory {out}")
    specialized = task_skills_settings(cfg)
    if specialized:
        settings = ", ".join(f"{k}={v}" for k, v in specialized[1].items())
        log.info(f"{cfg.task.name} on {cfg.skills.name} skills: the settings of {specialized[0]} "
                 f"({settings}; a command-line override wins)")
    log.info(f"resumed from its checkpoint at iteration {iteration}, {collector.env_steps} steps, "
             + (f"{wall_before:.0f} s of training before" if wall_before is not None else
                "its earlier wall time not recorded (older code): train_wall_s counts from here")
             if iteration else "started afresh")
    warning = machine.crowded(int(cfg.train.torch_threads))
    if warning:
        log.warning(warning)

    logger = make_logger(cfg, out)
    bar = Progress(budget, initial=min(collector.env_steps, budget), unit="step",
                   enabled=cfg.train.progress, desc=run_name(cfg),
                   log=log.progress)
    # the run's wall time adds up over its starts (what each spent up to its last checkpoint)
    t_start = time.perf_counter() - (wall_before or 0.0)
    try:
        _loop(cfg, collector, learner, provider, prior_fn, gen, budget, logger, bar, metrics_path,
              ckpt_path, [iteration, hl_steps, episodes], t_start)
    except PriorUnavailable as e:
        last = torch.load(ckpt_path, weights_only=False, map_location="cpu")["iteration"] if ckpt_path.exists() else None
        where = (f"its last checkpoint (iteration {last}) is intact in {ckpt_path}" if last
                 else "no checkpoint had been written yet")
        raise PriorUnavailable(f"{e}\nThe run stopped: the prior could not answer; {where}. Fix the "
                               f"cause and rerun the same command to resume (prior.on_failure=skip "
                               f"trains on without the prior instead).") from None
    finally:
        bar.close()  # its last line says how far the run got, however it stopped
        _close(collector)

    result = evaluate(build.eval_envs(cfg), learner, cfg.eval.episodes, cfg.eval.greedy, cfg.seed)
    write_eval(out, cfg, result, provider, collector.env_steps, t_start)
    logger.log({f"eval/{k}": v for k, v in result.items() if isinstance(v, (int, float))})
    logger.finish()
    if provider is not None:
        log.info(f"prior during training: {_prior_counts(_prior_metrics(collector, provider), provider.is_language_model)}")
    return _ended(log, result)




def _prior_name(provider) -> str:
    if provider is None:
        return "none"
    return provider.name + (" (a language model)" if provider.is_language_model else " (not a language model)")


def _prior_counts(metrics: dict, is_language_model: bool) -> str:
    counts = (("prior_live_calls", "model calls" if is_language_model else "answers computed"),
              ("prior_cache_hits", "disk-cache answers"), ("prior_shipped_hits", "shipped answers"),
              ("prior_memo_hits", "memory hits"), ("prior_queries", "decisions asked"))
    return ", ".join(f"{metrics[k]} {what}" for k, what in counts if metrics.get(k) is not None)


def _ended(log: RunLog, result: dict, deployed_prior: bool = False) -> dict:
    how = ("with its prior" if deployed_prior else "lambda 0, no prior")
    trained, unit = result.get("train_env_steps"), "primitive steps"
    if result.get("train_episodes"):  # tabular runs are budgeted in episodes
        trained, unit = result["train_episodes"], "episodes"
    log.info(f"evaluation: success {result['success_rate']:.2f} over {result.get('episodes', '?')} "
             f"episodes ({how}); " + (f"trained {trained} {unit}; " if trained else "")
             + f"{result.get('train_wall_s', 0.0):.0f} s in all")
    return result


def _close(collector) -> None:
    close = getattr(collector, "close", None)  # actor processes of the IMPALA learner
    if close is not None:
        close()


def run_fixed(cfg: DictConfig, out: Path) -> dict:
    """A baseline that does not learn (oracle, saycan): evaluated only, as the paper's lines."""
    t0 = time.perf_counter()
    provider = build.prior_provider(cfg, preflight=False) if cfg.method.use_prior else None
    result = evaluate_fixed(build.option_env(cfg, shaped=False), cfg.method.policy, cfg.eval.episodes,
                            cfg.seed, provider)
    return write_eval(out, cfg, result, provider, 0, t0)




def _loop(cfg, collector, learner, provider, prior_fn, gen, budget, logger, bar, metrics_path,
          ckpt_path, counters, t_start) -> None:
    """Collect, update, log and checkpoint until the budget of primitive steps is spent."""
    iteration, hl_steps, episodes = counters
    prior_name = provider.name if provider else None
    # a checkpoint every checkpoint_every iterations, but not more often than every
    # checkpoint_interval_s seconds: it pickles the envs and the prior's memo, which grows
    interval_s = float(OmegaConf.select(cfg, "train.checkpoint_interval_s", default=0) or 0)
    last_ckpt = time.perf_counter()
    every = int(OmegaConf.select(cfg, "eval.every", default=0) or 0)
    while collector.env_steps < budget:
        t0 = time.perf_counter()
        steps0 = collector.env_steps
        lam = lambda_at(steps0 / budget, **cfg.method.lambda_schedule) if provider else 0.0
        batch = collector.collect(cfg.learner.rollout_len, prior_fn, lam)
        last = learner.obs_td(collector.obs)
        learner.progress = steps0 / budget  # for learners with a schedule (IMPALA's lr)
        learner.advantages(batch, learner.value(last))
        losses = learner.update(batch, gen)
        iteration += 1
        hl_steps += batch.numel()
        done_eps = collector.drain()
        episodes += len(done_eps)
        dt = time.perf_counter() - t0
        row = {
            "iteration": iteration,
            "env_steps": collector.env_steps,
            "hl_steps": hl_steps,
            "episodes": episodes,
            "train_success": float(np.mean([e["success"] for e in done_eps])) if done_eps else None,
            "train_return": float(np.mean([e["return"] for e in done_eps])) if done_eps else None,
            "lambda": lam,
            "prior": prior_name,
            **_prior_metrics(collector, provider),
            "steps_per_s": (collector.env_steps - steps0) / dt,
            **losses,
        }
        if every and (collector.env_steps // every > steps0 // every or collector.env_steps >= budget):
            row.update(periodic_eval(cfg, learner))
        with metrics_path.open("a") as f:
            f.write(json.dumps(row) + "\n")
        logger.log(row)
        shown = {"success": f"{row['train_success'] or 0:.2f}", "sps": f"{row['steps_per_s']:.0f}",
                 "lam": f"{lam:.2f}"}
        if "eval_success" in row:
            shown["eval"] = f"{row['eval_success']:.2f}"
        if provider is not None and provider.counts_requests and row.get("prior_live_calls"):
            # a language model that answers slowly says why the run is slow
            shown["model calls"] = row["prior_live_calls"]
        bar.update_to(collector.env_steps, **shown)
        due = (iteration % cfg.train.checkpoint_every == 0
               and time.perf_counter() - last_ckpt >= interval_s)
        if due or collector.env_steps >= budget:
            save_checkpoint(ckpt_path, learner, collector, gen, iteration, hl_steps, episodes, provider,
                            wall_s=time.perf_counter() - t_start)
            last_ckpt = time.perf_counter()


def periodic_eval(cfg: DictConfig, learner) -> dict:
    """The deployed policy (lambda 0, no prior) on the final evaluation's first
    ``eval.every_episodes`` layouts, in envs built for it, so that training (and the final
    evaluation) do not depend on it: the ``eval_*`` columns of ``metrics.jsonl``."""
    n = int(OmegaConf.select(cfg, "eval.every_episodes", default=20))
    r = evaluate(build.eval_envs(cfg, n), learner, n, cfg.eval.greedy, cfg.seed)
    return {"eval_success": r["success_rate"], "eval_return": r["mean_return"],
            "eval_decisions": r["mean_decisions"], "eval_episodes": n}


def _prior_metrics(collector, provider) -> dict:
    if provider is None:
        return {"prior_queries": 0}
    own = getattr(collector, "prior_metrics", None)  # counted in the IMPALA actors
    return own() if own is not None else provider.stats.as_metrics()


def save_checkpoint(path, learner, collector, gen, iteration, hl_steps, episodes, provider,
                    wall_s: float | None = None):
    learner_ref, collector.learner = collector.learner, None
    try:
        blob = pickle.dumps(collector)
    finally:
        collector.learner = learner_ref
    state = {
        "learner": learner.state_dict(), "collector": blob, "gen": gen.get_state(),
        "torch_rng": torch.get_rng_state(), "iteration": iteration, "hl_steps": hl_steps,
        "episodes": episodes,
        "prior": provider.state() if provider else None,
        "wall_s": wall_s,
    }
    save_atomic(state, path)


def restore(path: Path, learner, gen: torch.Generator):
    """Load a checkpoint written by :func:`save_checkpoint` into ``learner`` and ``gen`` and the
    torch RNG; returns the collector it holds (wired to ``learner``) and the whole state."""
    state = torch.load(path, weights_only=False, map_location="cpu")  # copied to the learner's device
    learner.load_state_dict(state["learner"])
    collector = pickle.loads(state["collector"])
    collector.learner = learner
    gen.set_state(state["gen"])
    torch.set_rng_state(state["torch_rng"])
    return collector, state
