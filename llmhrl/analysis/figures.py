"""Figures and tables from a sweep directory (``llmhrl plot <dir>``).

Per task: training success against primitive environment steps, rliable's sample-efficiency
curve (the IQM over seeds with a stratified bootstrap 95% band), for every method that learns; the methods that do not (oracle, saycan) as
horizontal lines at their evaluation success, as in the paper. Beside each figure, a markdown
table: final (evaluation) success, primitive steps to 50% and 90% training success, and the
interquartile mean (IQM) of the final success across seeds with rliable's stratified bootstrap
95% interval. Every title and table names the prior that produced it.
"""

from __future__ import annotations

import json
from collections import defaultdict
from contextlib import contextmanager
from contextvars import ContextVar
from pathlib import Path

import numpy as np

from llmhrl.analysis import stats
from llmhrl.analysis.stats import interquartile_mean as iqm
from llmhrl.analysis.summary import find_runs, natural_key, run_config, steps_to_success, summarize
from llmhrl.errors import UserError

SKILLS_SUFFIX = "+learned skills"  # a run with skills=learned is its own line, next to the planner one
LEARNED_ORDER = ("llmxhrl", "shaped", "vanilla", *(m + SKILLS_SUFFIX for m in ("llmxhrl", "shaped", "vanilla")))
FIXED_ORDER = ("oracle", "saycan", "oracle" + SKILLS_SUFFIX, "saycan" + SKILLS_SUFFIX)
COLORS = {"llmxhrl": "tab:blue", "shaped": "tab:green", "vanilla": "tab:orange",
          "oracle": "black", "saycan": "tab:red"}
LABELS = {"llmxhrl": "LLMxHRL (ours)", "shaped": "Shaped HRL", "vanilla": "Vanilla HRL",
          "oracle": "Oracle", "saycan": "SayCan w/o Aff"}


def _label(m: str) -> str:
    base = base_method(m)
    return LABELS.get(base, base) + (" + learned skills" if m != base else "")


PRIOR_METHODS = ("llmxhrl", "saycan")  # the methods that ask a prior

_WRITE_FIGURES: ContextVar[bool] = ContextVar("write_figures", default=True)


@contextmanager
def figure_files(write: bool):
    """Within it, ``write=False`` draws no figure file: every page and table comes out the same,
    naming the files a run with figures writes (``llmhrl results --no-figures``, which the
    regeneration test uses, since it compares the markdown only)."""
    token = _WRITE_FIGURES.set(write)
    try:
        yield
    finally:
        _WRITE_FIGURES.reset(token)


def base_method(m: str) -> str:
    """The method of a run's label, whichever skill library it ran ("llmxhrl+learned skills")."""
    return m.removesuffix(SKILLS_SUFFIX)


def _color(m: str) -> str:
    return COLORS.get(base_method(m), "tab:gray")


class DuplicateRuns(UserError, ValueError):
    """Two directories hold a run of the same task, method, prior, seed and budget."""


def load_runs(roots, tasks=None) -> list[dict]:
    """Every finished run under ``roots`` (a directory or several): config, eval and (for
    learners) metrics; only those of ``tasks`` where it is given. Two runs of the same task,
    method, prior and seed in different directories are an error: which one counts is the
    user's to say (name fewer directories). Each run's ``name`` is its path under its root,
    after the root's own name where there are several."""
    roots = as_dirs(roots)
    runs, seen = [], {}
    for d, root in _walk(roots):
        if not (d / "eval.json").exists():
            continue  # still training: see unfinished_runs
        ev = json.loads((d / "eval.json").read_text())
        cfg = run_config(d)
        rows = []
        if (d / "metrics.jsonl").exists():
            rows = [json.loads(x) for x in (d / "metrics.jsonl").read_text().splitlines() if x.strip()]
        method = method_label(ev["method"], cfg)
        if tasks and ev["task"] not in tasks:
            continue
        run = {"dir": d, "name": _name(d, root, roots), "config": cfg,
               "task": ev["task"], "method": method, "seed": ev["seed"],
               "prior": ev.get("train_prior") or ev.get("prior"), "eval": ev, "rows": rows,
               "error_rate": (cfg.get("prior") or {}).get("error_rate"),
               "budget": (cfg.get("train") or {}).get("env_steps"),
               "episodes": ev.get("train_episodes")}
        key = (run["task"], method, str(run["prior"]), run["error_rate"], run["seed"], run["budget"])
        if key in seen and len(roots) > 1:
            raise DuplicateRuns(f"two runs of {key[0]} {method} prior {key[2]} seed {key[4]}: {seen[key]} and "
                             f"{d}; name only the directories whose runs should count")
        seen[key] = d
        runs.append(run)
    return runs


def unfinished_runs(roots, tasks=None) -> list[dict]:
    """:func:`summarize` of every run under ``roots`` that has no eval.json (still training, or
    stopped before its evaluation), of ``tasks`` where given, named and labelled as
    :func:`load_runs` names and labels the finished ones."""
    roots = as_dirs(roots)
    out = []
    for d, root in _walk(roots):
        if (d / "eval.json").exists():
            continue
        r = summarize(d)
        if tasks and r["task"] not in tasks:
            continue
        out.append({**r, "method": method_label(r["method"], run_config(d)), "name": _name(d, root, roots)})
    return out


def method_label(method: str, cfg: dict) -> str:
    """A run's method as figures and tables name it: with SKILLS_SUFFIX where it ran on the learned
    skills (``cfg``: its config.yaml as a dict)."""
    learned = ((cfg.get("skills") or {}).get("name") or "planner") == "learned"
    return method + (SKILLS_SUFFIX if learned else "")


def _walk(roots: list[Path]) -> list[tuple[Path, Path]]:
    """(run directory, its root) for every run under ``roots``; one reached from two roots once."""
    found = {}
    for root in roots:
        for d in find_runs(root):
            found.setdefault(d.resolve(), (d, root))
    return sorted(found.values(), key=lambda pair: natural_key(pair[0]))  # find_runs' order


def _name(d: Path, root: Path, roots: list[Path]) -> str:
    """A run's path under its root, after the root's own name where there are several roots."""
    rel = d.relative_to(root).as_posix() if d != root else d.name
    return rel if len(roots) == 1 else f"{root.name}/{rel}"


def as_dirs(roots) -> list[Path]:
    """A directory, or several, as a list of paths."""
    return [Path(roots)] if isinstance(roots, (str, Path)) else [Path(r) for r in roots]


def curve(rows: list[dict], grid: np.ndarray, window: int = 3, min_episodes: int = 10) -> np.ndarray:
    """Training success on ``grid``: over the last ``window`` iterations that finished
    episodes, weighted by how many each finished, and only once they hold ``min_episodes``
    (the first episodes to end are the short, successful ones); NaN before that."""
    xs, ys, recent = [], [], []
    prev = 0
    for r in rows:
        n = r.get("episodes", prev + 1) - prev
        prev = r.get("episodes", prev + 1)
        if r.get("train_success") is None or n <= 0:
            continue
        recent = (recent + [(r["train_success"], n)])[-window:]
        if sum(k for _, k in recent) < min_episodes and not xs:
            continue
        xs.append(r["env_steps"])
        ys.append(sum(s * k for s, k in recent) / sum(k for _, k in recent))
    if not xs:
        return np.full_like(grid, np.nan, dtype=float)
    idx = np.searchsorted(np.asarray(xs), grid, side="right") - 1
    out = np.where(idx >= 0, np.asarray(ys)[np.clip(idx, 0, None)], np.nan)
    return np.where(grid > xs[-1], ys[-1], out)


def eval_curve(rows: list[dict], grid: np.ndarray) -> np.ndarray | None:
    """The deployed policy's success (``eval.every``: lambda 0, no prior) on ``grid``, held from
    each evaluation to the next; NaN before the first; None for a run without them."""
    xs = [r["env_steps"] for r in rows if r.get("eval_success") is not None]
    if not xs:
        return None
    ys = np.asarray([r["eval_success"] for r in rows if r.get("eval_success") is not None], dtype=float)
    idx = np.searchsorted(np.asarray(xs), grid, side="right") - 1
    return np.where(idx >= 0, ys[np.clip(idx, 0, None)], np.nan)


def band(curves: np.ndarray):
    """IQM over seeds (rows) and its stratified bootstrap 95% band, with rliable."""
    return stats.iqm_curve(curves)


def _fmt_steps(values: list) -> str:
    reached = [v for v in values if v is not None]
    if not reached:
        return "never"
    med = float(np.median(reached))
    text = f"{med / 1000:.0f}k" if med >= 10_000 else f"{med:.0f}"
    return text if len(reached) == len(values) else f"{text} ({len(reached)}/{len(values)} seeds)"


def task_table(runs: list[dict], prior: str, accuracy: dict | None) -> str:
    by_method = defaultdict(list)
    for r in runs:
        by_method[r["method"]].append(r)
    lines = [f"Prior: {prior}" + (f" (measured top-1 accuracy {accuracy['top1_accuracy']:.2f}, Yes "
                                   f"precision {accuracy['yes_precision']:.2f}, recall "
                                   f"{accuracy['yes_recall']:.2f})" if accuracy else ""), "",
             "| method | seeds | final success (mean) | IQM [95% CI] (rliable) | steps to 50% | steps to 90% |",
             "|---|---|---|---|---|---|"]
    for m in [*LEARNED_ORDER, *FIXED_ORDER, *sorted(set(by_method) - set(LEARNED_ORDER) - set(FIXED_ORDER))]:
        rs = by_method.get(m)
        if not rs:
            continue
        final = np.array([r["eval"]["success_rate"] for r in rs])
        e = stats.iqm(final)
        if m in FIXED_ORDER or not any(r["rows"] for r in rs):
            s50 = s90 = "(no training)"
        else:
            s50 = _fmt_steps([steps_to_success(r["rows"], 0.5) for r in rs])
            s90 = _fmt_steps([steps_to_success(r["rows"], 0.9) for r in rs])
        lines.append(f"| {_label(m)} | {len(rs)} | {final.mean():.2f} | {e.text()} | {s50} | {s90} |")
    return "\n".join(lines) + "\n"


def plot_task(runs: list[dict], task: str, prior: str, accuracy: dict | None, out: Path) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    learned = [r for r in runs if r["rows"]]
    top = max([r["rows"][-1]["env_steps"] for r in learned] + [1])
    grid = np.linspace(0, top, 200)
    fig, ax = plt.subplots(figsize=(5.5, 3.8))
    for m in LEARNED_ORDER:
        rs = [r for r in learned if r["method"] == m]
        if not rs:
            continue
        mean, lo, hi = band(np.stack([curve(r["rows"], grid) for r in rs]))
        style = ":" if m.endswith(SKILLS_SUFFIX) else "-"
        ax.plot(grid, mean, color=_color(m), linestyle=style, label=f"{_label(m)} ({len(rs)} seed{'' if len(rs) == 1 else 's'})")
        ax.fill_between(grid, lo, hi, color=_color(m), alpha=0.2, linewidth=0)
        evals = [c for c in (eval_curve(r["rows"], grid) for r in rs) if c is not None]
        if len(evals) == len(rs):  # every seed evaluated during training (eval.every)
            ax.plot(grid, np.stack(evals).mean(0), color=_color(m), linestyle="--", linewidth=0.9,
                    label=f"{_label(m)}: deployed (lambda 0)")
    for m in FIXED_ORDER:
        rs = [r for r in runs if r["method"] == m]
        if rs:
            ax.axhline(np.mean([r["eval"]["success_rate"] for r in rs]), color=_color(m),
                       linestyle="--" if not m.endswith(SKILLS_SUFFIX) else "-.", label=_label(m))
    acc = f", top-1 acc. {accuracy['top1_accuracy']:.2f}" if accuracy else ""
    return _finish_curves(fig, ax, top, "Success rate", f"{task}\nprior: {prior}{acc}", 7, out / task)


def _save(fig, stem: Path) -> list[Path]:
    """``fig`` as ``stem``.png and ``stem``.pdf, closed; without a creation date, so that the same
    runs give the same files."""
    import matplotlib.pyplot as plt

    paths = [stem.with_name(stem.name + ".png"), stem.with_name(stem.name + ".pdf")]
    if not _WRITE_FIGURES.get():
        plt.close(fig)
        return paths
    fig.tight_layout()
    for p in paths:
        fig.savefig(p, dpi=150, metadata={"CreationDate": None} if p.suffix == ".pdf" else None)
    plt.close(fig)
    return paths


def _finish_curves(fig, ax, top: float, ylabel: str, title: str, legend_size: int, stem: Path) -> list[Path]:
    """Axes of a success-against-steps figure, saved as ``stem``.png and .pdf."""
    ax.set_xlabel("Environment steps (primitive)")
    ax.set_ylabel(ylabel)
    ax.set_ylim(-0.02, 1.02)
    ax.set_xlim(0, top * 1.02)
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=legend_size, loc="lower right")
    return _save(fig, stem)


def prior_quality_plot(runs: list[dict], out: Path) -> list[Path]:
    """Final success and steps to 90% against the simulated prior's per-question accuracy."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (a1, a2) = plt.subplots(1, 2, figsize=(9, 3.6))
    lines = ["| method | prior accuracy (1 - error rate) | seeds | final success | steps to 90% |",
             "|---|---|---|---|---|"]
    for m in PRIOR_METHODS:
        pts = defaultdict(list)
        for r in runs:
            if r["method"] == m and r["error_rate"] is not None:
                pts[1.0 - float(r["error_rate"])].append(r)
        if not pts:
            continue
        xs = sorted(pts)
        final = [np.mean([r["eval"]["success_rate"] for r in pts[x]]) for x in xs]
        a1.plot(xs, final, "o-", color=COLORS[m], label=LABELS[m])
        if m == "llmxhrl":
            s90 = [[steps_to_success(r["rows"], 0.9) for r in pts[x]] for x in xs]
            med = [np.median([v for v in s if v is not None]) if any(v is not None for v in s) else np.nan
                   for s in s90]
            a2.plot(xs, med, "o-", color=COLORS[m], label=LABELS[m])
        for i, x in enumerate(xs):
            s = "-" if m == "saycan" else _fmt_steps([steps_to_success(r["rows"], 0.9) for r in pts[x]])
            lines.append(f"| {LABELS[m]} | {x:.2f} | {len(pts[x])} | {final[i]:.2f} | {s} |")
    van = [r for r in runs if r["method"] == "vanilla"]
    if van:
        a1.axhline(np.mean([r["eval"]["success_rate"] for r in van]), color=COLORS["vanilla"],
                   linestyle="--", label=LABELS["vanilla"])
        van90 = [v for v in (steps_to_success(r["rows"], 0.9) for r in van) if v is not None]
        if van90:
            a2.axhline(np.median(van90), color=COLORS["vanilla"], linestyle="--", label=LABELS["vanilla"])
            a2.legend(fontsize=7)
        lines.append(f"| {LABELS['vanilla']} | (no prior) | {len(van)} | "
                     f"{np.mean([r['eval']['success_rate'] for r in van]):.2f} | "
                     f"{_fmt_steps([steps_to_success(r['rows'], 0.9) for r in van])} |")
    a1.set_xlabel("simulated prior: per-question accuracy")
    a1.set_ylabel("final success")
    a2.set_xlabel("simulated prior: per-question accuracy")
    a2.set_ylabel("steps to 90% training success")
    a1.legend(fontsize=7)
    fig.suptitle("How good must the prior be? (simulated prior, not a language model)", fontsize=9)
    paths = _save(fig, out / "prior_quality")
    (out / "prior_quality.md").write_text("Simulated prior (not a language model)\n\n" + "\n".join(lines) + "\n")
    return [*paths, out / "prior_quality.md"]


def episode_bars(runs: list[dict], prior: str, out: Path, accuracy: dict | None = None) -> list[Path]:
    """The paper's robot figure: evaluation success after each episode budget, llmxhrl against
    vanilla, bars = IQM over seeds with its stratified bootstrap 95% interval (rliable); and its table."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    groups = sorted({(r["task"], r["episodes"]) for r in runs})
    methods = [m for m in ("llmxhrl", "vanilla", *FIXED_ORDER) if any(r["method"] == m for r in runs)]
    fig, ax = plt.subplots(figsize=(1.6 + 1.5 * len(groups), 3.2))
    width = 0.8 / len(methods)
    lines = ["| task | episodes | method | seeds | success (mean) | IQM [95% CI] (rliable) |", "|---|---|---|---|---|---|"]
    for j, m in enumerate(methods):
        for i, (task, eps) in enumerate(groups):
            x = [r["eval"]["success_rate"] for r in runs if r["method"] == m and r["task"] == task
                 and (r["episodes"] == eps or r["episodes"] is None)]
            if not x:
                continue
            e = stats.iqm(x)
            mean, lo, hi = e.value, e.low, e.high
            ax.bar(i + (j - (len(methods) - 1) / 2) * width, mean, width, color=COLORS.get(m),
                   yerr=[[mean - lo], [hi - mean]], capsize=3, label=LABELS.get(m, m) if i == 0 else None)
            lines.append(f"| {task} | {eps} | {m} | {len(x)} | {np.mean(x):.2f} | {e.text()} |")
    ax.set_xticks(range(len(groups)), [f"{t}\n{e} episodes" for t, e in groups], fontsize=8)
    ax.set_ylabel("success rate")
    ax.set_ylim(0, 1.05)
    acc = ""
    if accuracy:
        acc = "; prior top-1 " + ", ".join(f"{t} {a:.2f}" for t, a in sorted(accuracy.items()) if a is not None)
    ax.set_title(f"uArm block tasks (prior: {prior}{acc})", fontsize=8)
    ax.legend(fontsize=7)
    paths = _save(fig, out / "uarm")
    (out / "uarm.md").write_text(f"## uArm (prior: {prior}{acc})\n\n" + "\n".join(lines) + "\n")
    return [*paths, out / "uarm.md"]


PRIOR_COLORS = ("tab:purple", "tab:blue", "tab:cyan", "tab:olive", "tab:brown", "tab:pink")


def priors_plot(runs: list[dict], task: str, out: Path) -> list[Path]:
    """One task's training curves of llmxhrl under every prior of the sweep (a real LLM drawn
    solid, stand-ins dashed), vanilla beside them, the oracle as a line."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    here = [r for r in runs if r["task"] == task]
    learned = [r for r in here if r["rows"]]
    top = max([r["rows"][-1]["env_steps"] for r in learned] + [1])
    grid = np.linspace(0, top, 200)
    fig, ax = plt.subplots(figsize=(5.8, 3.9))
    ours = sorted({r["method"] for r in learned if base_method(r["method"]) == "llmxhrl"})
    priors = sorted({r["prior"] for r in learned if r["method"] in ours and r["prior"]},
                    key=lambda p: (not any(r["eval"].get("train_prior_is_language_model") for r in here
                                           if r["prior"] == p), p))
    lines = [(m, p, PRIOR_COLORS[(i * len(ours) + j) % len(PRIOR_COLORS)])
             for i, p in enumerate(priors) for j, m in enumerate(ours)]
    vanilla = sorted({r["method"] for r in learned if base_method(r["method"]) == "vanilla"})
    for m, prior, color in [*lines, *((v, None, COLORS["vanilla"]) for v in vanilla)]:
        rs = [r for r in learned if r["method"] == m and r["prior"] == prior]
        if not rs:
            continue
        lm = any(r["eval"].get("train_prior_is_language_model") for r in rs)
        mean, lo, hi = band(np.stack([curve(r["rows"], grid) for r in rs]))
        name = _label(m) + (f" + {prior}" + (" (LLM)" if lm else " (not an LLM)") if prior else "")
        ax.plot(grid, mean, color=color, linestyle="-" if lm or not prior else "--",
                label=f"{name}, {len(rs)} seed{'s' if len(rs) > 1 else ''}")
        ax.fill_between(grid, lo, hi, color=color, alpha=0.15, linewidth=0)
    oracle = [r["eval"]["success_rate"] for r in here if base_method(r["method"]) == "oracle"]
    if oracle:
        ax.axhline(np.mean(oracle), color=COLORS["oracle"], linestyle=":", label=LABELS["oracle"])
    return _finish_curves(fig, ax, top, "Training success rate",
                          f"{task}: LLMxHRL with each prior (IQM over seeds, 95% band)", 6, out / f"{task}_priors")


def prior_accuracy_plot(runs: list[dict], out: Path, accuracy_fn) -> list[Path]:
    """Final success against the information each prior gives the policy (``prior inspect``'s
    gain of the right skill's log-probability over uniform, nats), with its top-1 accuracy in the
    table, across every prior of the
    sweep (language models filled, stand-ins hollow), llmxhrl and saycan, vanilla as the floor:
    one panel per task (per task and episode budget for episode-budgeted runs); below it, where
    vanilla ran, llmxhrl's speed-up: vanilla's median primitive steps to 90% training success over
    the prior's (a seed that never got there counts its budget)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    panels = sorted({(r["task"], r["episodes"]) for r in runs})
    fig, axes = plt.subplots(2, len(panels), figsize=(4.2 * len(panels), 6.6), squeeze=False)

    def median_steps(rs):
        trained = [r["rows"][-1]["env_steps"] for r in rs if r["rows"]]
        if len(trained) < len(rs):
            return None
        reached = [steps_to_success(r["rows"], 0.9) for r in rs]
        return float(np.median([s if s is not None else t for s, t in zip(reached, trained)]))
    lines = ["| task | budget | method | prior | language model | information (nats) | recall@3 | "
             "top-1 accuracy | seeds | final success | speed-up over vanilla |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for ax, low, (task, eps) in zip(axes[0], axes[1], panels):
        here = [r for r in runs if r["task"] == task and r["episodes"] == eps]
        van = [r for r in here if base_method(r["method"]) == "vanilla"]
        van_steps = median_steps(van) if van else None
        budget = f"{eps} episodes" if eps else f"{here[0]['budget']} steps" if here and here[0]["budget"] else "-"
        for m in PRIOR_METHODS:
            for prior in sorted({r["prior"] for r in here if base_method(r["method"]) == m and r["prior"]}):
                rs = [r for r in here if base_method(r["method"]) == m and r["prior"] == prior]
                acc = accuracy_fn(task, rs)
                acc = acc if isinstance(acc, dict) else {"top1_accuracy": acc}
                top1, info, r3 = (acc.get(k) for k in ("top1_accuracy", "information_gain_nats", "recall_at_3"))
                lm = bool(rs[0]["eval"].get("train_prior_is_language_model"))
                y = float(np.mean([r["eval"]["success_rate"] for r in rs]))
                fmt = lambda v: "-" if v is None else f"{v:.2f}"  # noqa: E731
                mine = median_steps(rs) if m == "llmxhrl" and van_steps else None
                lines.append(f"| {task} | {budget} | {_label(rs[0]['method'])} | {prior} | {'yes' if lm else 'no'} | "
                             f"{fmt(info)} | {fmt(r3)} | {fmt(top1)} | {len(rs)} | {y:.2f} | "
                             f"{fmt(van_steps / mine if mine else None)} |")
                if info is None:
                    continue
                ax.plot([info], [y], "o" if m == "llmxhrl" else "s", markersize=7, color=COLORS[m],
                        markerfacecolor=COLORS[m] if lm else "white")
                short = prior.split("(")[0]
                if "error_rate=" in prior:
                    short += prior[prior.index("("):].replace("error_rate=", "e=")
                if "+" in prior:  # the answer map
                    short += "+" + prior.split("+", 1)[1]
                ax.annotate(short, (info, y), textcoords="offset points", xytext=(4, 4 if m == "llmxhrl" else -9),
                            fontsize=6, rotation=20)
                if mine:
                    low.plot([info], [van_steps / mine], "o", markersize=7, color=COLORS[m],
                             markerfacecolor=COLORS[m] if lm else "white")
                    low.annotate(short, (info, van_steps / mine), textcoords="offset points", xytext=(4, 4),
                                 fontsize=6, rotation=20)
        van_runs = [r for r in here if base_method(r["method"]) == "vanilla"]
        van = [r["eval"]["success_rate"] for r in van_runs]
        if van:
            name = _label(van_runs[0]["method"])
            ax.axhline(np.mean(van), color=COLORS["vanilla"], linestyle="--", label=name)
            lines.append(f"| {task} | {budget} | {name} | (none) | - | - | - | - | {len(van)} | "
                         f"{np.mean(van):.2f} | 1.00 |")
        for m, marker in (("llmxhrl", "o"), ("saycan", "s")):
            if any(base_method(r["method"]) == m for r in here):
                ax.plot([], [], marker, color=COLORS[m], label=LABELS[m])
        ax.plot([], [], "o", color="gray", markerfacecolor="white", label="hollow: not a language model")
        ax.axvline(0.0, color="gray", linewidth=0.5)
        ax.set_ylim(-0.02, 1.05)
        low.axhline(1.0, color=COLORS["vanilla"], linestyle="--")
        low.axvline(0.0, color="gray", linewidth=0.5)
        low.set_xlabel("information: log p_CS(right) - log(1/K), nats", fontsize=8)
        low.set_ylabel("speed-up over vanilla (steps to 90%)", fontsize=8)
        if not van_steps:
            low.set_axis_off()
        ax.set_xlabel("information: log p_CS(right) - log(1/K), nats", fontsize=8)
        ax.set_ylabel("final success")
        ax.set_title(f"{task} ({budget})", fontsize=8)
        ax.legend(fontsize=6, loc="lower right")
    fig.suptitle("Where each prior stands: success against the information it gives the policy", fontsize=9)
    paths = _save(fig, out / "prior_accuracy")
    (out / "prior_accuracy.md").write_text(
        "Final success against the information the prior gives the policy along oracle trajectories "
        "(`llmhrl prior inspect`, seeds 500000+): the mean log-probability its `p_CS` gives the right "
        "skill over a uniform choice, in nats at lambda = 1 (0: no information; negative: it "
        "misleads), beside recall@3 and top-1 accuracy. \"language model\": the prior's answers come from a language model "
        "answering the question (simulated and minilm are stand-ins).\n\n" + "\n".join(lines) + "\n")
    return [*paths, out / "prior_accuracy.md"]


def make_figures(root, out: Path, accuracy_fn=None, tasks=None, runs=None) -> list[Path]:
    """All figures and tables of a sweep directory (or of several together) into ``out``;
    ``tasks``: only those; ``runs``: already loaded by :func:`load_runs`. ``accuracy_fn(task,
    runs)`` returns the prior's measured accuracy (or None) for the titles and tables."""
    runs = load_runs(root, tasks) if runs is None else runs
    if not runs:
        raise FileNotFoundError(f"no finished runs (eval.json) under {', '.join(map(str, as_dirs(root)))}"
                                + (f" of task {', '.join(tasks)}" if tasks else ""))
    out.mkdir(parents=True, exist_ok=True)
    with_prior = [r for r in runs if base_method(r["method"]) in PRIOR_METHODS]
    if with_prior and all(r["error_rate"] is not None for r in with_prior) and \
            len({r["error_rate"] for r in with_prior}) > 1:  # the simulated prior's error rates only
        return prior_quality_plot(runs, out)
    priors = sorted({r["prior"] for r in runs if r["prior"]})
    extra = prior_accuracy_plot(runs, out, accuracy_fn) if accuracy_fn and len(priors) > 1 else []
    if all(r["episodes"] is not None or not r["rows"] for r in runs) and any(r["episodes"] for r in runs):
        # episode-budgeted runs (the tabular uArm tasks): bars after each budget
        written = []
        for prior in priors or [None]:
            sub = out / _slug(prior) if len(priors) > 1 else out
            sub.mkdir(parents=True, exist_ok=True)
            group = [r for r in runs if r["prior"] in (prior, None)]
            accuracy = None
            if accuracy_fn and prior:
                accuracy = {}
                for task in sorted({r["task"] for r in group}):
                    a = accuracy_fn(task, [r for r in group if r["task"] == task])
                    accuracy[task] = a.get("top1_accuracy") if isinstance(a, dict) else a
            written += episode_bars(group, prior or "none", sub, accuracy)
        return written + extra
    written = extra
    if len(priors) > 1:
        for task in sorted({r["task"] for r in runs}):
            written += priors_plot(runs, task, out)
    for prior in priors or [None]:
        group = [r for r in runs if r["prior"] in (prior, None)]
        sub = out / _slug(prior) if len(priors) > 1 else out
        sub.mkdir(parents=True, exist_ok=True)
        # a prior's figures for the tasks it ran on (not vanilla alone, where it has no run)
        for task in sorted({r["task"] for r in group if prior is None or r["prior"] == prior}):
            rs = [r for r in group if r["task"] == task]
            label = prior or "none"
            accuracy = accuracy_fn(task, rs) if accuracy_fn and prior else None
            written += plot_task(rs, task, label, accuracy, sub)
            table = sub / f"{task}.md"
            table.write_text(f"## {task}\n\n" + task_table(rs, label, accuracy))
            written.append(table)
    return written


def _slug(text: str | None) -> str:
    return "none" if not text else "".join(c if c.isalnum() or c in "._-" else "_" for c in text).strip("_")
