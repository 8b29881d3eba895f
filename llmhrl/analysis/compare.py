"""Comparison pages: the runs of a sweep grouped by one config setting (``--by learner.discount``),
each task, method and prior under each value of it, with rliable's statistics across seeds.

``llmhrl results multirun/discount --by learner.discount --out docs/results`` writes
``docs/results/discount.md``:

- per task, method and prior, under each value: the seeds' final success and steps to 90%, the IQM
  of both with stratified bootstrap 95% CIs, and the probability that a run under one value beats a
  run under the other (on final success, and on steps to 90%: fewer is better);
- per task and value, the prior's effect: vanilla's median steps to 90% over the method's;
- every run, per seed.

A run that never reaches 90% counts as the steps it trained (its budget) in every statistic of
steps to 90%: a censored value, which favours it. How many seeds got there is said beside it.
"""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path

import numpy as np

from llmhrl.analysis import stats
from llmhrl.analysis.figures import as_dirs, load_runs, unfinished_runs
from llmhrl.analysis.retrace import versions_text
from llmhrl.analysis.summary import steps_to_success
from llmhrl.errors import UserError
from llmhrl.runner.resolvers import prior_tag


class NoRuns(UserError):
    """No run to compare, or a run without the setting compared."""


def page_runs(sweep, name: str | None, tasks) -> tuple[list[Path], str, list[dict]]:
    """A page's sweep directories, its name (the one directory's by default) and their finished
    runs; NoRuns where none has finished."""
    sweeps = as_dirs(sweep)
    if name is None:
        if len(sweeps) > 1:
            raise ValueError("a page over several directories needs its name (--page NAME)")
        name = sweeps[0].name
    runs = load_runs(sweeps, tasks)
    if not runs:
        raise NoRuns(f"no finished run (eval.json) under {', '.join(map(str, sweeps))}")
    return sweeps, name, runs


def _prior(run: dict, cfg: dict) -> str:
    method = cfg.get("method") or {}
    prior = cfg.get("prior") or {}
    return prior_tag(prior.get("name"), prior.get("error_rate"), method.get("use_prior", True), prior.get("answers"))


def comparison_rows(runs: list[dict], by: str | None) -> list[dict]:
    """One row per finished run: what it was, the value of ``by`` it ran under ("" for None), its final success
    and its steps to 90% (None where it never got there) and the steps it trained."""
    from omegaconf import OmegaConf

    rows = []
    for r in runs:
        cfg = r["config"]
        value = "" if by is None else OmegaConf.select(OmegaConf.create(cfg), by)
        if value is None:
            raise NoRuns(f"run {r['name']} has no setting {by} in its config.yaml; compare runs that "
                         f"all set it (a run of older code than the setting lacks it)")
        learner = (cfg.get("learner") or {}).get("name", "ppo")
        rows.append({"task": r["task"], "method": r["method"], "prior": _prior(r, cfg), "learner": learner,
                     "by": str(value), "seed": int(r["seed"]), "success": float(r["eval"]["success_rate"]),
                     "steps_to_90": steps_to_success(r["rows"], 0.9) if r["rows"] else None,
                     "trained": int(r["eval"].get("train_env_steps") or (r["rows"][-1]["env_steps"] if r["rows"] else 0)),
                     "wall_s": r["eval"].get("train_wall_s"), "code_version": r["eval"].get("code_version"),
                     "run": r["name"]})
    return sorted(rows, key=lambda x: (x["task"], x["method"], x["prior"], x["by"], x["seed"]))


def _censored(rows: list[dict]) -> np.ndarray:
    return np.array([r["steps_to_90"] if r["steps_to_90"] is not None else r["trained"] for r in rows], float)


def _steps(x: float) -> str:
    return f"{x / 1000:.0f}k" if x >= 10_000 else f"{x:.0f}"


def _est_steps(e: stats.Estimate) -> str:
    return f"{_steps(e.value)} [{_steps(e.low)}, {_steps(e.high)}]"


def cell_stats(rows: list[dict], reps: int = stats.REPS) -> dict:
    """The statistics of one task, method, prior and value over its seeds."""
    succ = np.array([r["success"] for r in rows])
    steps = _censored(rows)
    return {"n": len(rows), "success": succ, "steps": steps,
            "reached": sum(r["steps_to_90"] is not None for r in rows),
            "iqm_success": stats.iqm(succ, reps), "iqm_steps": stats.iqm(steps, reps),
            "median_steps": float(np.median(steps))}


def comparison_page(sweep, out: Path, by: str, command: str, name: str | None = None, tasks=None,
                    reps: int = stats.REPS) -> Path:
    """Write ``out/<name>.md`` (the sweep directory's name by default) comparing the values of
    ``by`` over the sweep's finished runs."""
    sweeps, name, runs = page_runs(sweep, name, tasks)
    rows = comparison_rows(runs, by)
    values = sorted({r["by"] for r in rows})
    groups: dict[tuple, dict[str, list[dict]]] = defaultdict(lambda: defaultdict(list))
    for r in rows:
        groups[(r["task"], r["learner"], r["method"], r["prior"])][r["by"]].append(r)
    left = unfinished_runs(sweeps, tasks)
    where = ", ".join(f"`{d}`" for d in sweeps)
    lines = [f"# Results: `{name}`, by `{by}`", "",
             f"Generated by `{command}` from {len(rows)} runs in "
             f"{where}" + (f" ({len(left)} more not finished, in no table)" if left else "")
             + f". {versions_text(rows, sweeps)}", "",
             "Priors: " + ", ".join(f"`{p}`" for p in sorted({r['prior'] for r in rows})) +
             ". `none` is a method that builds no prior (vanilla). `minilm` and `simulated0.1` are not "
             "language models: a goal parser over sentence embeddings, and the task's oracle with 10% "
             "of its answers flipped.", "",
             f"Statistics across seeds with rliable: IQM (interquartile mean) with a stratified "
             f"bootstrap 95% CI ({reps:,} resamples), and P(a > b), the probability that a run under "
             f"`{by}` = a beats one under b (0.5: no difference; its CI is bootstrapped too). Steps to 90%: the primitive steps at which training success first "
             f"reaches 90% (`llmhrl.analysis.summary.steps_to_success`); a run that never gets there "
             f"counts as the steps it trained (censored, which favours it), and `reached` says how many "
             f"seeds got there. Few seeds give wide intervals: a P whose CI holds 0.5 is no "
             f"difference these seeds can show.", ""]
    # each pair once; "decision" before "smdp" (alphabetical) reads as the new value over the old
    pairs = [(a, b) for i, a in enumerate(values) for b in values[i + 1:]]
    by_task = defaultdict(list)
    for key in groups:
        by_task[key[0]].append(key)
    for task in sorted(by_task):
        lines += [f"## {task}", "",
                  f"| learner | method | prior | `{by}` | seeds | reached 90% | IQM final success | "
                  f"IQM steps to 90% | median steps to 90% |", "|---|---|---|---|---|---|---|---|---|"]
        cells = {}
        for key in sorted(by_task[task]):
            for v in values:
                if v not in groups[key]:
                    continue
                c = cells[key + (v,)] = cell_stats(groups[key][v], reps)
                lines.append(f"| {key[1]} | {key[2]} | {key[3]} | {v} | {c['n']} | {c['reached']}/{c['n']} | "
                             f"{c['iqm_success'].text()} | {_est_steps(c['iqm_steps'])} | "
                             f"{_steps(c['median_steps'])} |")
        if pairs:
            lines += ["", f"| learner | method | prior | P(a > b) | on final success | on steps to 90% (fewer) |",
                      "|---|---|---|---|---|---|"]
        for key in sorted(by_task[task]):
            for a, b in pairs:
                ca, cb = cells.get(key + (a,)), cells.get(key + (b,))
                if ca is None or cb is None:
                    continue
                ps = stats.probability_of_improvement(ca["success"], cb["success"], reps)
                pt = stats.probability_of_improvement(-ca["steps"], -cb["steps"], reps)
                lines.append(f"| {key[1]} | {key[2]} | {key[3]} | a={a}, b={b} | {ps.text()} | {pt.text()} |")
        lines += ["", *_effect_lines(task, by_task[task], cells, values, by), ""]
    lines += run_lines(rows, left, by)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    page = out / f"{name}.md"
    page.write_text("\n".join(lines) + "\n")
    return page


def run_lines(rows: list[dict], left: list[dict], by: str | None = None) -> list[str]:
    """A page's "Every run" table (with the column of ``by`` where given) and its "Not finished" list."""
    col, sep = (f" `{by}` |", "---|") if by else ("", "")
    lines = ["## Every run", "",
             f"| task | learner | method | prior |{col} seed | final success | steps to 90% | trained steps | "
             f"wall s | code | run |", "|---|---|---|---|" + sep + "---|---|---|---|---|---|---|"]
    for r in rows:
        s90 = "-" if r["steps_to_90"] is None else str(r["steps_to_90"])
        wall = "-" if r["wall_s"] is None else f"{r['wall_s']:.0f}"
        value = f" {r['by']} |" if by else ""
        lines.append(f"| {r['task']} | {r['learner']} | {r['method']} | {r['prior']} |{value} {r['seed']} | "
                     f"{r['success']:.2f} | {s90} | {r['trained']} | {wall} | `{r['code_version']}` | `{r['run']}` |")
    if left:
        lines += ["", "## Not finished", "", "| run | task | method | seed |", "|---|---|---|---|"]
        lines += [f"| `{r['name']}` | {r['task']} | {r['method']} | {r['seed']} |" for r in left]
    return lines


def _effect_lines(task: str, keys: list[tuple], cells: dict, values: list[str], by: str) -> list[str]:
    """The prior's effect under each value: vanilla's median steps to 90% over each method's, each
    median over its own seeds (censored at the budget)."""
    base = [k for k in keys if k[2] == "vanilla"]
    others = [k for k in keys if k[2] != "vanilla"]
    if not base or not others:
        return []
    out = [f"The prior's effect, vanilla's median steps to 90% over the method's (above 1: the prior "
           f"needs fewer), under each `{by}`:", "",
           f"| learner | method | prior | " + " | ".join(f"`{by}={v}`" for v in values) + " |",
           "|---|---|---|" + "---|" * len(values)]
    for k in sorted(others):
        b = next((x for x in base if x[1] == k[1]), None)
        if b is None:
            continue
        cols = []
        for v in values:
            cb, ck = cells.get(b + (v,)), cells.get(k + (v,))
            if cb is None or ck is None:
                cols.append("-")
                continue
            ratio = cb["median_steps"] / ck["median_steps"]
            cols.append(f"{ratio:.2f} ({_steps(cb['median_steps'])} / {_steps(ck['median_steps'])})")
        out.append(f"| {k[1]} | {k[2]} | {k[3]} | " + " | ".join(cols) + " |")
    return out
