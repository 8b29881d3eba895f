"""The ``llmhrl`` command line: a Typer app over the Hydra config groups in ``conf/``.

``llmhrl train [-m] key=value ...`` hands its arguments to Hydra unchanged, so overrides,
``-m/--multirun`` sweeps, launchers and Hydra's run/sweep directories all work as in any Hydra
app. ``llmhrl train --help`` is Hydra's help, which lists every config group and option.
"""

from __future__ import annotations

import json
import shlex
import sys
from pathlib import Path

import typer

from llmhrl.errors import RunRefused, UserError
from llmhrl.runner import conf

CONF_DIR = Path(conf.CONF_DIR)


def config_groups() -> dict[str, list[str]]:
    """group -> options, read from conf/ (the same files Hydra composes)."""
    return {
        d.name: sorted(p.stem for p in d.glob("[!_]*.yaml"))
        for d in sorted(CONF_DIR.iterdir())
        if d.is_dir() and not d.name.startswith((".", "_")) and any(d.glob("[!_]*.yaml"))
    }


def _groups_help() -> str:
    lines = [f"{g}: {', '.join(opts)}" for g, opts in config_groups().items()]
    return "Config groups (override with group=option):\n\n" + "\n\n".join(lines)


def _user_error(e: BaseException) -> bool:
    """An error in what the user asked for (a config that does not compose, a missing directory,
    an unreachable prior), not in llmhrl: its message is the whole report."""
    from llmhrl.errors import RunRefused, UserError

    from_hydra = type(e).__module__.split(".")[0] in ("hydra", "omegaconf")
    return from_hydra or isinstance(e, (UserError, FileNotFoundError, NotADirectoryError))


class _App(typer.Typer):
    """The Typer app; a user's error ends with its message and exit status 2 instead of a
    traceback (``LLMHRL_TRACEBACK=1`` shows the traceback)."""

    def __call__(self, *args, **kwargs):
        import os

        try:
            return super().__call__(*args, **kwargs)
        except Exception as e:
            if not _user_error(e) or os.environ.get("LLMHRL_TRACEBACK"):
                raise
            typer.echo(f"Error: {e}", err=True)
            raise SystemExit(2) from None


app = _App(
    help="LLM-augmented hierarchical agents: train, evaluate and inspect LLMxHRL runs.\n\n"
    + _groups_help(),
    no_args_is_help=True,
    add_completion=False,
    rich_markup_mode="markdown",  # a docstring's lines join into paragraphs, as they read in the code
)


def _version(value: bool) -> None:
    if value:
        from llmhrl import __version__
        from llmhrl.provenance import code_version

        code = code_version()
        typer.echo(f"llmhrl {__version__}" + ("" if code.startswith("llmhrl") else f" (code {code})"))
        raise typer.Exit()


@app.callback()
def _main(version: bool = typer.Option(False, "--version", callback=_version, is_eager=True,
                                       help="The installed version (and the checkout's commit) and exit.")) -> None:
    """LLM-augmented hierarchical agents: train, evaluate and inspect LLMxHRL runs."""


@app.command(
    context_settings={"allow_extra_args": True, "ignore_unknown_options": True,
                      "help_option_names": []},
    add_help_option=False,
)
def train(ctx: typer.Context) -> None:
    """Train one run, or a sweep with -m. All arguments are Hydra overrides; --help lists groups.

    Examples: llmhrl train env=minigrid task=key_corridor_v1 method=llmxhrl;
    llmhrl train -m seed=0,1,2 method=llmxhrl,vanilla
    """
    from llmhrl.runner.entry import main

    _check_launcher_args(ctx.args)
    _sigterm_is_ctrl_c()
    sys.argv = ["llmhrl train", *ctx.args]
    try:
        main()
    except SystemExit as e:
        if isinstance(e, RunRefused):  # its message names the problem and the fix
            typer.echo(e.code, err=True)
            raise SystemExit(2) from None
        if e.code not in (0, None):  # Hydra's own failure: perhaps a mistyped setting
            hint = unknown_setting_hint(ctx.args)
            if hint:
                typer.echo(hint, err=True)
        raise


def _check_launcher_args(args: list[str]) -> None:
    """A sweep's job count that joblib would refuse with a traceback after the sweep has started."""
    for a in args:
        key, _, value = a.lstrip("+").partition("=")
        if key == "hydra.launcher.n_jobs" and value.strip() == "0":
            raise UserError(f"{a} runs no job: give the number of jobs to run side by side "
                            f"(hydra.launcher.n_jobs=2), or -1 for one per core")


def unknown_setting_hint(args: list[str]) -> str | None:
    """For overrides whose key no config has (``eval.evry=5``), the settings of that name that
    do exist. Hydra's own message suggests ``+eval.evry=5``, which would add an unused key and
    train the defaults."""
    import difflib

    from hydra import compose, initialize_config_dir
    from omegaconf import OmegaConf

    groups = config_groups()
    pairs = [a.split("=", 1) for a in args if "=" in a and not a.startswith(("+", "~", "-"))]
    wrong = [_unknown_option_line(k, c, groups[k]) for k, v in pairs if k in groups and "(" not in v
             for c in v.split(",") if c not in groups[k] and c != "null"]
    if wrong:  # Hydra's message lists the options; this names the one that was probably meant
        return "\n".join(wrong)
    chosen = [f"{k}={v.split(',')[0]}" for k, v in pairs if k in groups]
    try:
        with initialize_config_dir(str(CONF_DIR), version_base="1.3"):
            cfg = compose("config", overrides=chosen)
    except Exception:  # the group choices themselves do not compose: Hydra's message says why
        return None
    keys = {k: "" for k in conf.leaves(OmegaConf.to_container(cfg, resolve=False))}
    for group, options in groups.items():  # the settings of the group's other options, named by option
        for option in options:
            tree = OmegaConf.to_container(OmegaConf.load(CONF_DIR / group / f"{option}.yaml"))
            tree = {k: v for k, v in tree.items() if k != "defaults"} if isinstance(tree, dict) else {}
            for k in conf.leaves(tree, f"{group}."):
                keys.setdefault(k, f" (with {group}={option})")
    lines = []
    for k, _ in pairs:
        # a setting of the composed config (one whose value is still ??? too: select reads it as absent)
        # hydra/launcher=...: a group of Hydra's own, whose message lists its options
        if (k in groups or k.startswith(("hydra.", "hydra/")) or keys.get(k) == ""
                or OmegaConf.select(cfg, k, default=_NONE) is not _NONE):
            continue
        near = [m + keys[m] for m in difflib.get_close_matches(k, list(keys), n=3, cutoff=0.6)]
        lines.append(f"Error: {k} is not a setting" + (f"; did you mean {' or '.join(near)}?" if near else "")
                     + " (`llmhrl train --help` lists the groups; docs/reference/config.md every setting)")
    return "\n".join(lines) or None


def _unknown_option_line(group: str, choice: str, options: list[str]) -> str:
    import difflib

    near = difflib.get_close_matches(choice, options, n=2, cutoff=0.6)
    return (f"Error: {group}={choice} is not an option of {group}"
            + (f"; did you mean {' or '.join(f'{group}={n}' for n in near)}?" if near else "")
            + f" (its options: {', '.join(options)})")


_NONE = object()


def _at_least_one(option: str, value: int | None) -> None:
    """A count option of a command (episodes, steps): an error before any work, not a crash after it."""
    if value is not None and value < 1:
        raise UserError(f"{option} must be at least 1, got {value}")


def _sigterm_is_ctrl_c() -> None:
    """SIGTERM (``kill``, a scheduler ending the job) stops a run or a sweep as Ctrl-C does: a
    sweep's launcher then stops its worker processes instead of leaving them training orphaned,
    and a run keeps its last checkpoint (rerun to resume)."""
    import signal

    def _raise(signum, frame):
        raise KeyboardInterrupt(f"signal {signum}")

    if signal.getsignal(signal.SIGTERM) in (signal.SIG_DFL, None):
        signal.signal(signal.SIGTERM, _raise)


@app.command("eval")
def eval_cmd(
    run_dir: Path = typer.Argument(..., help="a run directory holding config.yaml and checkpoint.pt"),
    episodes: int = typer.Option(None, help="evaluation episodes on fresh seeded layouts "
                                 "(default: the run's eval.episodes)"),
    greedy: bool = typer.Option(None, "--greedy/--sample", help="argmax actions, or sample from pi "
                                "(default: the run's eval.greedy, false: sample)"),
    seed: int = typer.Option(None, help="evaluation seed (default: the run's seed)"),
    write: bool = typer.Option(False, help="overwrite eval.json in the run directory"),
) -> None:
    """Evaluate a saved checkpoint with lambda = 0 (no prior is built or queried). By default as
    the run's own final evaluation did (its episodes, sampling, seed), so it reproduces the run's
    eval.json; --greedy, --episodes and --seed evaluate otherwise."""
    from llmhrl.runner.eval_run import evaluate_run

    _at_least_one("--episodes", episodes)
    result = evaluate_run(run_dir, episodes=episodes, greedy=greedy, seed=seed, write=write)
    typer.echo(json.dumps(result, indent=2))


@app.command()
def groups(
    group: str = typer.Argument(None, help="one group only (e.g. prior); default: every group"),
) -> None:
    """List the config groups and their options."""
    found = config_groups()
    if group is not None and group not in found:
        raise UserError(f"no config group {group!r}; the groups are {', '.join(found)}")
    for g, opts in found.items():
        if group in (None, g):
            typer.echo(f"{g}: {', '.join(opts)}")


@app.command()
def summary(
    roots: list[Path] = typer.Argument(..., help="run directories, or sweep directories holding runs"),
) -> None:
    """Table of runs: prior, eval success, primitive steps to 90% training success, wall time."""
    from llmhrl.analysis.summary import find_runs, progress, summarize

    runs = []
    for root in roots:
        if not root.is_dir():
            raise UserError(f"{root} is not a directory (a run directory or a sweep's)")
        found = find_runs(root)
        if not found:
            raise UserError(f"no runs under {root}: a run directory holds metrics.jsonl or "
                                     f"eval.json (single runs: runs/<task>/<method>/<prior>/seed<seed>)")
        runs += found
    typer.echo("| task | method | prior | seed | eval success | steps to 90% | train steps | wall s |")
    typer.echo("|---|---|---|---|---|---|---|---|")
    for run in runs:
        r = summarize(run)
        wall = f"{r['wall_s']:.0f}" if r["wall_s"] else "-"
        ev = r["eval_success"]
        ev = f"{ev:.2f}" if isinstance(ev, (int, float)) else ev  # 1.00 beside 0.94, not 1.0
        if not r["finished"]:  # training, or stopped before its evaluation (it resumes)
            ev = progress(r)
        s90 = "-" if r["steps_to_90"] is None else r["steps_to_90"]  # as the results pages write them
        typer.echo(f"| {r['task']} | {r['method']} | {r['prior'] or 'none'} | {r['seed']} | {ev} "
                   f"| {s90} | {r['train_env_steps']} | {wall} |")


prior_app = typer.Typer(help="Language-model priors: warm the cache, export/import answers, "
                        "inspect a prior. Arguments are Hydra overrides, as for train "
                        "(e.g. task=unlock_reach prior=local prior.model=NAME).",
                        no_args_is_help=True)
app.add_typer(prior_app, name="prior")
_OVERRIDES = typer.Argument(None, help="Hydra overrides: task=... prior=... prior.FIELD=...")


def _cfg(overrides):
    from llmhrl.runner.build import ConfigError
    from llmhrl.runner.prior_tools import compose_cfg

    cfg = compose_cfg(overrides or [])
    if cfg.prior.name == "none":
        raise ConfigError("choose a prior, e.g. prior=smollm, or prior=local prior.model=NAME")
    return cfg, ConfigError


def _cache(overrides):
    """The shared response cache that these overrides (prior.cache_dir) point at."""
    from llmhrl.priors.cache import ResponseCache, default_dir

    cfg, _ = _cfg(overrides)
    return ResponseCache(default_dir(cfg.prior.get("cache_dir")), cfg.prior.get("cache_size_gb", 2))


@prior_app.command("warm")
def prior_warm(
    overrides: list[str] = _OVERRIDES,
    dry_run: bool = typer.Option(False, "--dry-run", help="print the plan and stop"),
    scope: str = typer.Option("all", help="trajectories over all skills, or 'relevant' ones"),
    max_goals: int = typer.Option(0, help="only the first N goals of the task (0: all)"),
) -> None:
    """Ask every (goal, trajectory) the task can produce once, filling the shared cache.
    Prints the number of requests, tokens and dollars first."""
    from llmhrl.runner import prior_tools

    cfg, ConfigError = _cfg(overrides)
    try:
        info = prior_tools.plan(cfg, scope, max_goals or None)
    except ConfigError:
        raise  # a config error reads as train's: "Error: ...", exit status 2
    except ValueError as e:  # what this prior or task cannot warm: the same one line
        raise ConfigError(str(e)) from None
    provider = info.pop("provider")
    cost = "unknown (no price for this model)" if info["cost_usd_est"] is None else f"${info['cost_usd_est']:.2f}"
    cached = "not counted" if info["already_cached"] is None else info["already_cached"]
    up_to = "up to " if info["already_cached"] is None else ""
    if info["mode"] == "local model":
        typer.echo(f"{info['prior']} (a local model, scope={scope}): {info['contexts']} (goal, trajectory) "
                   f"contexts, already answered (disk cache or shipped answers): {cached}; to score: "
                   f"{up_to}{info['to_send']} decisions, one model pass each (about a second each on two CPU "
                   f"cores: docs/priors.md), no cost")
    else:
        typer.echo(f"{info['prior']} ({info['mode']}, scope={scope}): {info['contexts']} (goal, trajectory) "
                   f"contexts, {info['requests']} requests, already cached: {cached}; to send: "
                   f"{up_to}{info['to_send']} requests, ~{info['prompt_tokens_est']} prompt + "
                   f"~{info['completion_tokens_est']} completion tokens, estimated cost {cost}")
    if provider.cache is not None:
        typer.echo(f"cache: {provider.cache.directory}")
    if dry_run:
        return
    result = prior_tools.warm(cfg, scope, max_goals or None)
    typer.echo(json.dumps(result, indent=2))


@prior_app.command("export")
def prior_export(
    file: Path = typer.Argument(..., help="JSONL file to write (gzipped where it ends in .gz), or a "
                                "directory of shards: the answers none of its files holds go to its next one"),
    overrides: list[str] = _OVERRIDES,
    provider: str = typer.Option(None, help="only this provider's answers (e.g. smollm)"),
    model: str = typer.Option(None, help="only this model's answers (the identity's model field)"),
    merge: bool = typer.Option(False, help="keep the answers already in FILE"),
) -> None:
    """Write every cached answer to a JSONL file that prior=replay prior.file=FILE reads."""
    if not file.is_dir() and not file.parent.is_dir():
        raise UserError(f"cannot write {file}: its directory {file.parent} does not exist (create it, "
                        f"or name a file in an existing directory)")
    cache = _cache(overrides)
    held = cache.identities()
    if not any((provider is None or p == provider) and (model is None or m == model) for p, m in held):
        # an empty file would replay as a prior that knows nothing
        if not held:
            raise UserError(f"the answer cache {cache.directory} is empty: a run or `llmhrl prior warm` "
                            f"with a language-model prior fills it (LLMHRL_CACHE_DIR or prior.cache_dir "
                            f"name another cache)")
        asked = " ".join(f"--{k} {v}" for k, v in (("provider", provider), ("model", model)) if v is not None)
        have = ", ".join(f"--provider {p} --model {m} ({n})" for (p, m), n in sorted(held.items(), key=str))
        raise UserError(f"no answer of {cache.directory} matches {asked}; it holds {have}")
    if file.is_dir():  # a directory of shards: the new answers go to its next file
        from llmhrl.priors.cache import next_shard

        shard = next_shard(file)
        n = cache.export(file, provider=provider, model=model)
        typer.echo(f"exported {n} new answers from {cache.directory} to {shard}" if n else
                   f"nothing new: every answer of {cache.directory} is already in {file}")
        return
    n = cache.export(file, provider=provider, model=model, merge=merge)
    typer.echo(f"exported {n} answers from {cache.directory} to {file}")


@prior_app.command("import")
def prior_import(
    file: Path = typer.Argument(..., help="JSONL file written by `llmhrl prior export` (or a directory of them)"),
    overrides: list[str] = _OVERRIDES,
) -> None:
    """Add the answers of an exported file to the shared cache."""
    cache = _cache(overrides)
    n = cache.import_(file)
    typer.echo(f"imported {n} new answers into {cache.directory} ({len(cache)} in all)")


@prior_app.command("inspect")
def prior_inspect(
    overrides: list[str] = _OVERRIDES,
    episodes: int = typer.Option(20, help="oracle episodes to score"),
    seed: int = typer.Option(500_000, help="the first episode's layout seed (episode k: seed + k); "
                                           "keep it apart from training and evaluation seeds"),
    show: bool = typer.Option(True, help="print the prior table of the first episode"),
) -> None:
    """The prior's answers along oracle trajectories: the log-probability its p_CS adds to the
    right next skill over uniform (nats), recall@1/3/5, top-1 accuracy of its choice, and the
    precision, recall and size of its "Yes" set against the right next skill."""
    from llmhrl.runner import prior_tools

    _at_least_one("--episodes", episodes)
    cfg, _ = _cfg(overrides)
    result = prior_tools.inspect(cfg, episodes, seed=seed)
    table = result.pop("table")
    if show:
        typer.echo("| so far | right next skill | F(right) | answered Yes |")
        typer.echo("|---|---|---|---|")
        for r in table:
            typer.echo(f"| {r['so_far'] or '-'} | {r['oracle']} | {r['F_oracle']:.2f} | "
                       f"{', '.join(r['yes']) or '-'} |")
        if table:
            typer.echo(f"goal: {table[0]['goal']}")
    typer.echo(json.dumps(result, indent=2))


def _accuracy_fn(out: Path, episodes: int):
    """``(task, runs) -> prior inspect`` of the runs' prior (cached as a JSON file in ``out``)."""

    def measured(task, runs):
        from llmhrl.analysis.figures import PRIOR_METHODS, base_method
        from llmhrl.analysis.summary import run_config
        from llmhrl.runner.prior_tools import compose_cfg, inspect

        cfgs = [c for c in (run_config(r["dir"]) for r in runs
                            if base_method(r["method"]) in PRIOR_METHODS) if c]
        if not cfgs:
            return None
        prior = cfgs[0]["prior"]
        skills = (cfgs[0].get("skills") or {}).get("name")
        overrides = [f"env={cfgs[0].get('env', {}).get('name', 'minigrid')}", f"task={task}", f"prior={prior['name']}",
                     *([f"skills={skills}"] if skills else [])] + [
            f"prior.{k}={v}" for k, v in prior.items()
            if k != "name" and not isinstance(v, (dict, list)) and v is not None]
        answers = prior.get("answers") if prior.get("answers") not in (None, "soft") else None
        tag = "_".join(str(x).replace(":", "") for x in (prior["name"], prior.get("model"), prior.get("error_rate"),
                                                         answers) if x is not None)
        cache = out / f"prior_accuracy_{tag}_{task}.json"
        if cache.exists():
            known = json.loads(cache.read_text())
            if "information_gain_nats" in known:  # measured before the measure: measure again
                return known
        try:
            cfg = compose_cfg(overrides)
        except Exception as e:  # a part of the user's own (--config-dir): the run's recorded config
            from hydra.errors import HydraException
            from omegaconf import OmegaConf

            if not isinstance(e, HydraException):
                raise
            cfg = OmegaConf.create(cfgs[0])
        if "answers" in cfg.prior and "answers" not in prior:
            cfg.prior.answers = "soft"  # a run from before the answer maps: its F was P(yes)
        result = inspect(cfg, episodes)
        result.pop("table")
        out.mkdir(parents=True, exist_ok=True)
        cache.write_text(json.dumps(result, indent=2))
        return result

    return measured


@app.command()
def plot(
    sweep_dirs: list[Path] = typer.Argument(..., help="a sweep directory (or any directory holding "
                                            "runs); several are drawn together"),
    out: Path = typer.Option(None, help="output directory (default: figures/<sweep dir name>)"),
    task: list[str] = typer.Option(None, help="only this task's runs (repeatable)"),
    accuracy: bool = typer.Option(True, help="measure each task's prior with `prior inspect` for the titles"),
    episodes: int = typer.Option(20, help="oracle episodes for the prior's measured accuracy"),
) -> None:
    """Success against primitive steps (IQM over seeds, rliable's 95% bootstrap band; oracle and saycan as
    lines) and a markdown table per task: final success, IQM with CI, steps to 50% / 90%. Where
    the sweep holds several priors, also success against each prior's measured top-1 accuracy."""
    from llmhrl.analysis.figures import make_figures

    _at_least_one("--episodes", episodes)
    if out is None and len(sweep_dirs) > 1:
        raise UserError("several sweep directories go into one figure set: name it with --out")
    out = out or Path("figures") / sweep_dirs[0].name
    for p in make_figures(sweep_dirs, out, _accuracy_fn(out, episodes) if accuracy else None, task or None):
        typer.echo(str(p))
    _say_unfinished(sweep_dirs, task)


@app.command()
def results(
    sweep_dirs: list[Path] = typer.Argument(..., help="sweep directories (or any directories holding runs)"),
    out: Path = typer.Option(Path("docs/results"), help="where the pages and their figures go"),
    made_by: str = typer.Option(None, help="the command that ran the sweep, recorded on the page"),
    accuracy: bool = typer.Option(True, help="measure each prior with `prior inspect` (titles, and "
                                             "success against top-1 where a sweep holds several priors)"),
    episodes: int = typer.Option(20, help="oracle episodes for the prior's measured accuracy"),
    page: str = typer.Option(None, help="one page of this name over all the directories' runs "
                                        "(default: a page per directory)"),
    task: list[str] = typer.Option(None, help="only this task's runs (repeatable)"),
    by: str = typer.Option(None, help="a config setting the sweep varies (learner.discount): a page "
                                      "comparing its values per task, method and prior, with "
                                      "rliable's IQM, bootstrap CIs and probability of improvement"),
    against: str = typer.Option(None, help="a baseline method (vanilla): a page holding every method and "
                                           "prior against it per task and per environment, with rliable's "
                                           "IQM, bootstrap CIs and probability of improvement"),
    readme: Path = typer.Option(None, help="with --against: also write the front page's table between "
                                           "this file's results markers"),
    figures: bool = typer.Option(True, "--figures/--no-figures",
                                 help="write the figure files; --no-figures writes the same pages and "
                                      "tables only (what the regeneration test compares)"),
) -> None:
    """Results pages for the docs, generated from runs: per sweep a markdown page with the
    figures and tables of `llmhrl plot` and every run's eval.json numbers, naming the command
    and the code version that produced them."""
    from llmhrl.analysis.figures import figure_files

    _at_least_one("--episodes", episodes)
    with figure_files(figures):
        _results(sweep_dirs, out, made_by, accuracy, episodes, page, task, by, against, readme)


def _results(sweep_dirs, out, made_by, accuracy, episodes, page, task, by, against, readme) -> None:
    from llmhrl.analysis.results import results_page

    out.mkdir(parents=True, exist_ok=True)
    if readme is not None and not against:
        raise UserError("--readme writes the table of an --against page: give --against vanilla too")
    if by and against:
        raise UserError("--by and --against make different pages: give one of them")
    if against:
        from llmhrl.analysis.versus import versus_page

        tasks = "".join(f" --task {t}" for t in task or [])
        command = (f"llmhrl results {' '.join(map(str, sweep_dirs))} --against {shlex.quote(against)}"
                   f"{f' --page {page}' if page else ''}{tasks} --out {out}"
                   f"{f' --readme {readme}' if readme else ''}")
        name = page or (sweep_dirs[0].name if len(sweep_dirs) == 1 else None)
        fn = _accuracy_fn(out / name, episodes) if accuracy and name else None
        typer.echo(str(versus_page(sweep_dirs, out, against, command=command, name=page, tasks=task or None,
                                   readme=readme, accuracy_fn=fn)))
        _say_unfinished(sweep_dirs, task)
        return
    if by:
        from llmhrl.analysis.compare import comparison_page

        names = [page] if page else [None] * len(sweep_dirs)
        groups = [sweep_dirs] if page else [[d] for d in sweep_dirs]
        for dirs, name in zip(groups, names):
            tasks = "".join(f" --task {t}" for t in task or [])
            command = (f"llmhrl results {' '.join(map(str, dirs))} --by {by}"
                       f"{f' --page {page}' if page else ''}{tasks} --out {out}")
            typer.echo(str(comparison_page(dirs, out, by, command=command, name=name, tasks=task or None)))
            _say_unfinished(dirs, task)
        return
    if page:
        tasks = "".join(f" --task {t}" for t in task or [])
        command = f"llmhrl results {' '.join(map(str, sweep_dirs))} --page {page}{tasks} --out {out}"
        typer.echo(str(results_page(sweep_dirs, out, command=command, made_by=made_by, name=page,
                                    tasks=task or None,
                                    accuracy_fn=_accuracy_fn(out / page, episodes) if accuracy else None)))
        _say_unfinished(sweep_dirs, task)
        return
    for d in sweep_dirs:
        fn = _accuracy_fn(out / d.name, episodes) if accuracy else None
        typer.echo(str(results_page(d, out, command=f"llmhrl results {d} --out {out}", made_by=made_by,
                                    accuracy_fn=fn, tasks=task or None)))
        _say_unfinished([d], task)


@app.command()
def retrace(
    run: Path = typer.Argument(..., help="a finished run of the current code (its directory)"),
    other: Path = typer.Argument(..., help="the finished run of an older code version it trained again"),
    record: Path = typer.Option(None, help="a sweep directory: keep the retrace in its retraced.json, "
                                           "which its results page reads (only an identical retrace)"),
) -> None:
    """Compare two runs of the same settings row for row (metrics.jsonl and the final evaluation,
    timings and answer sources left out): identical records show that the older code version's
    runs stand for the current code's. Exits 1 where they differ."""
    from llmhrl.analysis.retrace import compare, record as keep, version_of

    result = compare(run, other)
    typer.echo(f"{run} ({version_of(run)}) against {other} ({version_of(other)}): {result.text()}")
    if record is not None:
        typer.echo(f"recorded in {keep(record, run, other, result)}")
    if not result.identical:
        raise typer.Exit(1)


def _say_unfinished(sweep_dirs, task) -> None:
    """On stderr: the runs that no figure or table counts because they have not finished."""
    from llmhrl.analysis.figures import unfinished_runs
    from llmhrl.analysis.summary import progress

    left = unfinished_runs(sweep_dirs, task or None)
    if left:
        typer.echo(f"left out: {len(left)} run(s) not finished (no eval.json; a stopped one resumes "
                   f"with the same train command):", err=True)
        for r in left:
            typer.echo(f"  {r['name']}: {progress(r)}", err=True)


@app.command()
def bench(
    task: str = typer.Option("unlock_reach", help="task name"),
    steps: int = typer.Option(20000, help="primitive steps per measurement"),
    learners: bool = typer.Option(False, help="compare the training steps/s of learner=ppo and "
                                              "learner=impala on the task instead"),
) -> None:
    """Primitive steps/s of the option env under random skills, as a ratio against the bare env
    (MiniGrid random steps; Crafter: stock crafter.Env with its rendering; SkillHack: bare
    MiniHack keystrokes), or with --learners the two learners' training throughput."""
    from llmhrl.runner.bench import bench as run_bench
    from llmhrl.runner.bench import bench_learners

    _at_least_one("--steps", steps)
    typer.echo(json.dumps(bench_learners(task, steps) if learners else run_bench(task, steps), indent=2))


skills_app = typer.Typer(help="Learned low-level skills: pretrain them with PPO, evaluate them beside the "
                         "planner skills. Arguments are Hydra overrides, as for train.",
                         no_args_is_help=True)
app.add_typer(skills_app, name="skills")


def _skills_cfg(overrides):
    from llmhrl.runner.pretrain import check
    from llmhrl.runner.prior_tools import compose_cfg

    cfg = compose_cfg(["skills=learned", *(overrides or [])])
    types = check(cfg)
    return cfg, types


@skills_app.command("pretrain", context_settings={"allow_extra_args": True, "ignore_unknown_options": True})
def skills_pretrain(
    overrides: list[str] = typer.Argument(None, help="Hydra overrides: env=minigrid skills.pretrain.types=\\[goto] "
                                          "skills.pretrain.out=DIR skills.pretrain.env_steps=N seed=S "
                                          "skills.pretrain.jobs=2 (types side by side)"),
    progress: bool = typer.Option(True, help="progress bar per skill type"),
    ship: Path = typer.Option(None, help="also copy the frozen weights into this directory (make "
                              "pretrain-skills ships them into the package)"),
) -> None:
    """Pretrain one PPO policy per skill type on sub-task episodes, freeze it and measure it.
    A finished type is skipped (train.force=true retrains); an interrupted one resumes."""
    from llmhrl.runner.pretrain import settings, pretrain_all
    from llmhrl.runner.pretrain import ship as ship_weights

    cfg, _ = _skills_cfg(overrides)
    metas = pretrain_all(cfg, progress=progress)
    typer.echo("| skill type | steps | wall s | learned success | planner success |")
    typer.echo("|---|---|---|---|---|")
    for t, m in metas.items():
        typer.echo(f"| {t} | {m['train_env_steps']} | {m['pretrain_wall_s']:.0f} | {m['learned_success']:.3f} "
                   f"| {m['planner_success']:.3f} |")
    if ship is not None:
        for f in ship_weights(Path(settings(cfg).out), ship):
            typer.echo(f"shipped {f}")


@skills_app.command("eval", context_settings={"allow_extra_args": True, "ignore_unknown_options": True})
def skills_eval(
    overrides: list[str] = typer.Argument(None, help="Hydra overrides: skills.weights=DIR (default: the "
                                          "shipped weights) skills.sample=false skills.pretrain.types=\\[..]"),
    episodes: int = typer.Option(500, help="fresh seeded sub-task episodes per skill type"),
    seed: int = typer.Option(0, help="evaluation seed"),
    write: bool = typer.Option(False, help="also write the measurements into the weights' .json files "
                               "(after a change to how skills run; the weights stay as they are)"),
) -> None:
    """Each learned skill's success rate and mean length on fresh sub-task episodes, beside the
    planner skill's on the same episodes."""
    from llmhrl.runner.pretrain import evaluate_type, record_eval
    from llmhrl.skills.learned import load_policies

    _at_least_one("--episodes", episodes)
    cfg, types = _skills_cfg(overrides)
    try:
        policies = load_policies(cfg.skills.weights, env=cfg.env.name)
    except FileNotFoundError as e:
        raise UserError(str(e)) from None
    typer.echo("| skill type | learned success | learned mean length | planner success | planner mean length |")
    typer.echo("|---|---|---|---|---|")
    for t in types:
        r = evaluate_type(cfg, t, policies[t], episodes, seed)
        fmt = lambda v: "-" if v is None else f"{v:.1f}"  # noqa: E731
        typer.echo(f"| {t} | {r['learned_success']:.3f} | {fmt(r['learned_mean_length'])} | "
                   f"{r['planner_success']:.3f} | {fmt(r['planner_mean_length'])} |")
        if write and policies[t].path is not None:
            record_eval(cfg, policies[t].path.with_suffix(".json"), r, episodes, seed)


robot_app = typer.Typer(help="Run a trained uArm policy on the real arm.", no_args_is_help=True)
app.add_typer(robot_app, name="robot")


@robot_app.command("run")
def robot_run(
    run_dir: Path = typer.Argument(..., help="a finished uArm run (learner=qlearning) directory"),
    port: str = typer.Option(..., help="the arm's serial port, e.g. /dev/ttyACM0 (or a pyserial URL)"),
    estimator: str = typer.Option("manual", help="manual (type where the blocks are) or clip"),
    clip_weights: Path = typer.Option(None, help="local CLIP checkpoint directory (estimator=clip)"),
    confirm: bool = typer.Option(True, help="ask before every skill"),
) -> None:
    """Execute the run's greedy Q-table policy on a uArm Swift Pro, skill by skill. Zone
    coordinates, heights and the safe workspace come from the run's config (env.robot)."""
    import numpy as np
    import torch
    from omegaconf import OmegaConf

    from llmhrl.envs import make_task
    from llmhrl.robot.estimators import ManualEstimator
    from llmhrl.robot.run import RealBlockWorld, run_policy
    from llmhrl.robot.uarm import ArmConfig, ArmError, UArmDriver
    from llmhrl.runner import build
    from llmhrl.runner.tabular import make_learner

    cfg_path, ckpt = run_dir / "config.yaml", run_dir / "checkpoint.pt"
    if not cfg_path.exists() or not ckpt.exists():
        raise UserError(f"{run_dir} is not a finished llmhrl run directory (config.yaml and "
                                 f"checkpoint.pt)")
    cfg = OmegaConf.load(cfg_path)
    if cfg.learner.name != "qlearning" or cfg.env.name != "uarm":
        raise UserError(f"{run_dir} is a {cfg.env.name}/{cfg.learner.name} run; robot run "
                                 f"needs env=uarm learner=qlearning")
    if estimator == "clip":
        raise UserError("estimator=clip needs a camera callable and patch boxes; use it from "
                                 "Python (llmhrl.robot.estimators.ClipEstimator) or estimator=manual")
    library = build.skill_library(cfg)
    learner = make_learner(cfg, len(library))
    learner.load_state_dict(torch.load(ckpt, weights_only=False)["learner"])
    robot = OmegaConf.to_container(cfg.env.get("robot") or {}, resolve=True)
    arm = ArmConfig(**{k: (tuple(map(tuple, v)) if k == "zones" else tuple(v) if k == "park" else v)
                       for k, v in robot.items()})
    rng = np.random.default_rng(0)
    task = make_task(cfg.task.name, **OmegaConf.to_container(cfg.env.game, resolve=True)).unwrapped
    try:  # the episode starts from the table as the estimator reads it
        driver = UArmDriver(port, arm)
        world = RealBlockWorld(driver, ManualEstimator(), task)
        ok = run_policy(world, library, lambda obs: learner.greedy(obs, rng),
                        (lambda q: typer.confirm(q, default=True)) if confirm else (lambda q: True),
                        int(cfg.env.max_decisions), echo=typer.echo)
    except ArmError as e:
        typer.echo(f"error: {e}", err=True)
        raise typer.Exit(1) from None
    typer.echo("task solved" if ok else "task not solved")


if __name__ == "__main__":  # pragma: no cover
    app()
