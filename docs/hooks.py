"""mkdocs hook: the CLI and config references are generated at build time, so neither drifts.

``{{ cli_reference }}`` becomes every command of the Typer app (``llmhrl.cli:app``) with its help,
arguments and options; ``{{ config_reference }}`` becomes every option file of every config group
in ``conf/``, with its comments (the files Hydra composes are the documentation).
"""

from __future__ import annotations

import inspect
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _commands(cmd, path: list[str]):
    yield path, cmd
    if hasattr(cmd, "commands"):  # a group (typer's click or click's)
        for name in sorted(cmd.commands):
            yield from _commands(cmd.commands[name], [*path, name])


def _type_name(p) -> str:
    desc = getattr(p, "type_descriptor", None)  # typer's parameters
    ann = getattr(desc, "annotation", None)
    if ann is not None:
        return "flag" if ann is bool else getattr(ann, "__name__", str(ann))
    t = getattr(p, "type", None)  # click's
    return getattr(t, "name", "") if t is not None else ""


def cli_reference() -> str:
    import typer

    from llmhrl.cli import app

    root = typer.main.get_command(app)
    out = []
    for path, cmd in _commands(root, ["llmhrl"]):
        if hasattr(cmd, "commands") and len(path) > 1:
            out += [f"## `{' '.join(path)}`", "", inspect.cleandoc(cmd.help or ""), ""]
            continue
        if len(path) == 1:
            continue
        out += [f"### `{' '.join(path)}`", "", inspect.cleandoc(cmd.help or ""), ""]
        rows = []
        for p in cmd.params:
            if p.param_type_name == "argument":
                rows.append((f"`{p.name.upper()}`", "argument", "", getattr(p, "help", "") or ""))
            elif p.param_type_name == "option" and not p.hidden and p.name != "help":
                names = " / ".join(f"`{o}`" for o in [*p.opts, *p.secondary_opts])
                default = "" if p.default is None or callable(p.default) else f"`{p.default}`"
                rows.append((names, _type_name(p), default, p.help or ""))
        if rows:
            out += ["| name | type | default | help |", "|---|---|---|---|"]
            out += [f"| {n} | {t} | {d} | {h.replace('|', '/')} |" for n, t, d, h in rows]
            out.append("")
        if cmd.context_settings.get("ignore_unknown_options"):
            out += ["Further arguments are Hydra overrides (`key=value`), as for `llmhrl train`.", ""]
    return "\n".join(out)


def config_reference() -> str:
    conf = ROOT / "conf"
    out = ["## `conf/config.yaml`", "", "```yaml", (conf / "config.yaml").read_text().rstrip(), "```", ""]
    for group in sorted(p for p in conf.iterdir() if p.is_dir()):
        files = sorted(group.rglob("*.yaml"))
        if not files:
            continue
        out += [f"## `{group.name}`", ""]
        for f in files:
            rel = f.relative_to(conf)
            out += [f"### `{rel}`", "", "```yaml", f.read_text().rstrip(), "```", ""]
    return "\n".join(out)


def generated_results() -> str:
    """The generated results pages, each made from the records committed under experiments/sweeps/."""
    pages = sorted((ROOT / "docs" / "results").glob("*.md"))
    if not pages:
        return "none."
    return ", ".join(f"[{p.stem}](results/{p.name})" for p in pages) + "."


def on_page_markdown(markdown: str, page, config, files) -> str:
    if "{{ generated_results }}" in markdown:
        markdown = markdown.replace("{{ generated_results }}", generated_results())
    if "{{ cli_reference }}" in markdown:
        markdown = markdown.replace("{{ cli_reference }}", cli_reference())
    if "{{ config_reference }}" in markdown:
        markdown = markdown.replace("{{ config_reference }}", config_reference())
    return markdown
