"""Where the Hydra config groups live (``llmhrl/conf/``, in the wheel too; ``conf/`` at the top of
a checkout links to it), and the settings that
one task gets on one skill library (``conf/_task_skills/<task>_<skills>.yaml``)."""

from __future__ import annotations

from pathlib import Path

CONF_DIR = str(Path(__file__).resolve().parents[1] / "conf")


def leaves(tree: dict, prefix: str = "") -> dict:
    """``{"a.b": value}`` for every leaf of a nested mapping (a config as a plain container)."""
    out = {}
    for k, v in tree.items():
        if isinstance(v, dict):
            out.update(leaves(v, f"{prefix}{k}."))
        else:
            out[f"{prefix}{k}"] = v
    return out


def task_skills_settings(cfg) -> tuple[str, dict] | None:
    """(file, {dotted key: value in ``cfg``}) of the specialized config that Hydra merged for this
    run's task and skills (``optional _task_skills: ${task}_${skills}`` in ``conf/config.yaml``),
    or None where there is none. The values are the run's own, so a command-line override shows."""
    import yaml
    from omegaconf import OmegaConf

    skills = OmegaConf.select(cfg, "skills.name", default="planner")
    path = Path(CONF_DIR) / "_task_skills" / f"{cfg.task.name}_{skills}.yaml"
    if not path.exists():
        return None

    return (f"conf/_task_skills/{path.name}",
            {k: OmegaConf.select(cfg, k) for k in leaves(yaml.safe_load(path.read_text()) or {})})


def _register_schemas() -> None:
    """The typed configs (:mod:`llmhrl.schema`) in Hydra's ConfigStore, before anything composes."""
    from llmhrl import schema

    schema.register()


_register_schemas()
