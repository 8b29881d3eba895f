"""The ``llmhrl`` command line: a Typer app over the Hydra config groups in ``conf/``.

``llmhrl train [-m] key=value ...`` hands its arguments to Hydra unchanged, so overrides,
``-m/--multirun`` sweeps, launchers and Hydra's run/sweep directories all work as in any Hydra
app. ``llmhrl train --help`` is Hydra's help, which lists every config group and option.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import typer

CONF_DIR = Path(__file__).resolve().parents[1] / "conf"


def config_groups() -> dict[str, list[str]]:
    """group -> options, read from conf/ (the same files Hydra composes)."""
    return {
        d.name: sorted(p.stem for p in d.glob("*.yaml"))
        for d in sorted(CONF_DIR.iterdir())
        if d.is_dir() and not d.name.startswith((".", "_")) and any(d.glob("*.yaml"))
    }


def _groups_help() -> str:
    lines = [f"{g}: {', '.join(opts)}" for g, opts in config_groups().items()]
    return "Config groups (override with group=option):\n\n" + "\n\n".join(lines)


app = typer.Typer(
    help="LLM-augmented hierarchical agents: train, evaluate and inspect LLMxHRL runs.\n\n"
    + _groups_help(),
    no_args_is_help=True,
    add_completion=False,
)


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
    from llmhrl.runner.train import main

    sys.argv = ["llmhrl train", *ctx.args]
    main()


@app.command("eval")
def eval_cmd(
    run_dir: Path = typer.Argument(..., help="a run directory holding config.yaml and checkpoint.pt"),
    episodes: int = typer.Option(100, help="evaluation episodes on fresh seeded layouts"),
    greedy: bool = typer.Option(True, help="argmax actions (else sample from pi)"),
    seed: int = typer.Option(0, help="evaluation seed"),
    write: bool = typer.Option(False, help="overwrite eval.json in the run directory"),
) -> None:
    """Evaluate a saved checkpoint with lambda = 0 (no prior is built or queried)."""
    from llmhrl.runner.eval_run import evaluate_run

    result = evaluate_run(run_dir, episodes=episodes, greedy=greedy, seed=seed, write=write)
    typer.echo(json.dumps(result, indent=2))


@app.command()
def groups() -> None:
    """List the config groups and their options."""
    for g, opts in config_groups().items():
        typer.echo(f"{g}: {', '.join(opts)}")


@app.command()
def summary(
    root: Path = typer.Argument(..., help="a run directory, or a sweep directory holding runs"),
) -> None:
    """Table of runs: prior, eval success, primitive steps to 90% training success, wall time."""
    from llmhrl.analysis.summary import find_runs, summarize

    typer.echo("| task | method | prior | seed | eval success | steps to 90% | train steps | wall s |")
    typer.echo("|---|---|---|---|---|---|---|---|")
    for run in find_runs(root):
        r = summarize(run)
        wall = f"{r['wall_s']:.0f}" if r["wall_s"] else "-"
        typer.echo(f"| {r['task']} | {r['method']} | {r['prior']} | {r['seed']} | {r['eval_success']} "
                   f"| {r['steps_to_90']} | {r['train_env_steps']} | {wall} |")


@app.command("prior-accuracy")
def prior_accuracy(
    task: str = typer.Option("unlock_reach", help="task name"),
    prior: str = typer.Option("minilm", help="prior provider: minilm or simulated"),
    seeds: int = typer.Option(50, help="oracle episodes to score"),
    error_rate: float = typer.Option(0.1, help="simulated prior's error rate"),
) -> None:
    """Score a prior against the task's oracle along oracle trajectories."""
    from llmhrl.runner.prior_accuracy import measure

    typer.echo(json.dumps(measure(task, prior, seeds, {"error_rate": error_rate}), indent=2))


@app.command()
def bench(
    task: str = typer.Option("unlock_reach", help="task name"),
    steps: int = typer.Option(20000, help="primitive steps per measurement"),
) -> None:
    """Primitive steps/s of the option env under random skills vs bare MiniGrid random steps."""
    from llmhrl.runner.bench import bench_option_env

    typer.echo(json.dumps(bench_option_env(task, steps), indent=2))


if __name__ == "__main__":  # pragma: no cover
    app()
