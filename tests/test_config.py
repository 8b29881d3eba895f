"""Every config group option composes; bad overrides fail before anything is built."""

import pytest

from llmhrl.cli import config_groups
from llmhrl.runner import build
from tests.conftest import make_cfg, run_cli


@pytest.mark.parametrize(
    "group,option", [(g, o) for g, opts in config_groups().items() for o in opts]
)
def test_every_option_composes(group, option):
    cfg = make_cfg(f"{group}={option}")
    if group == "experiment":  # presets are global (sweeps over tasks, methods, seeds)
        assert cfg.task.name and cfg.method.name
    else:
        assert cfg[group].name == option



def test_typo_in_override_fails_with_hydra_message():
    r = run_cli("train", "taks=unlock_reach")
    assert r.returncode != 0
    assert "taks" in r.stderr


def test_unknown_option_fails_listing_choices():
    r = run_cli("train", "task=unlock_rech")
    assert r.returncode != 0
    assert "unlock_reach" in r.stderr  # Hydra lists the available options


def test_a_users_error_in_the_other_commands_is_its_message_not_a_traceback():
    for args, says in ((("prior", "inspect", "task=unlock_rech"), "Could not find 'task/unlock_rech'"),
                       (("plot", "/nonexistent/sweep"), "no finished runs (eval.json) under /nonexistent"),
                       (("skills", "eval", "env=crafterr"), "Could not find 'env/crafterr'"),
                       # one line like the others, not Click's boxed usage panel
                       (("summary", "/nonexistent/sweep"), "/nonexistent/sweep is not a directory"),
                       # a count of zero: refused before any work, not a crash after it
                       (("eval", "--episodes", "0", "/nonexistent/run"), "--episodes must be at least 1, got 0"),
                       (("bench", "--steps", "0"), "--steps must be at least 1, got 0"),
                       (("bench", "--task", "unlock_rech"), "unknown task 'unlock_rech'; known tasks: battle,"),
                       # the file, not the temporary file written first, and why
                       (("prior", "export", "/nonexistent/dir/answers.jsonl"),
                        "cannot write /nonexistent/dir/answers.jsonl: its directory /nonexistent/dir does not exist")):
        r = run_cli(*args)
        assert r.returncode == 2 and r.stderr.startswith("Error: ") and says in r.stderr, r.stderr
        assert "Traceback" not in r.stderr and "\u2500" not in r.stderr  # no Rich box either


def test_a_bad_setting_of_train_is_its_message_not_a_traceback(tmp_path):
    r = run_cli("train", "env=crafter", "task=unlock_reach", f"hydra.run.dir={tmp_path}")
    assert r.returncode != 0 and "Traceback" not in r.stderr, r.stderr
    assert "Error: task=unlock_reach belongs to env=minigrid, not env=crafter" in r.stderr
    assert not (tmp_path / "checkpoint.pt").exists() and not (tmp_path / "config.yaml").exists()


def test_a_task_of_another_env_is_refused_by_the_prior_commands_too():
    # task=make_stone_pickaxe alone keeps env=minigrid: inspect once paired Crafter's task with
    # MiniGrid's skills and crashed on an oracle sub-task the library does not have
    r = run_cli("prior", "inspect", "task=make_stone_pickaxe", "prior=simulated", "--episodes", "1")
    assert r.returncode == 2 and "Traceback" not in r.stderr, r.stderr
    # the same one line as train's, not Click's boxed "Invalid value" usage panel
    assert "Error: task=make_stone_pickaxe belongs to env=crafter, not env=minigrid; run with " \
        "env=crafter\n" in r.stderr, r.stderr
    assert "Invalid value" not in r.stderr and "Usage:" not in r.stderr, r.stderr
    r = run_cli("prior", "inspect", "prior=none")
    assert r.returncode == 2 and "Error: choose a prior, e.g. prior=smollm" in r.stderr, r.stderr


def test_a_mistyped_setting_is_answered_with_the_settings_it_may_mean(tmp_path):
    r = run_cli("train", "env=crafter", "task=make_stone_pickaxe", "eval.evry=5", "skills.scape=2",
                f"hydra.run.dir={tmp_path}")
    assert r.returncode != 0 and "Traceback" not in r.stderr, r.stderr
    assert "Error: eval.evry is not a setting; did you mean eval.every" in r.stderr, r.stderr
    # a setting of another option of the group is named with that option
    assert "skills.scape is not a setting; did you mean skills.escape (with skills=learned)" in r.stderr
    assert not (tmp_path / "config.yaml").exists()


def test_a_run_refused_for_its_prior_says_why_once_and_exits_2(tmp_path):
    """A setting that exists but has no value in its config (``prior.model: ???``) is a setting,
    and a run refused for what it was given (here a server that is not there) says that alone:
    it once also claimed ``prior.model is not a setting; did you mean prior.model``."""
    from llmhrl.cli import unknown_setting_hint

    assert unknown_setting_hint(["prior=local", "prior.model=m"]) is None
    assert "prior.modl is not a setting" in unknown_setting_hint(["prior=local", "prior.modl=m"])
    from llmhrl.cli import _check_launcher_args
    from llmhrl.errors import UserError

    with pytest.raises(UserError, match=r"hydra.launcher.n_jobs=0 runs no job"):
        _check_launcher_args(["-m", "seed=0,1", "hydra.launcher.n_jobs=0"])
    _check_launcher_args(["-m", "hydra.launcher.n_jobs=-1"])  # joblib's one job per core
    # a mistyped launcher is Hydra's error alone (it lists the launchers), not "not a setting"
    assert unknown_setting_hint(["-m", "seed=0,1", "hydra/launcher=nope"]) is None
    r = run_cli("train", "prior=local", "prior.api_base=http://127.0.0.1:9/v1", "prior.model=m",
                f"hydra.run.dir={tmp_path}")
    assert r.returncode == 2 and r.stderr.startswith("Error: prior=local cannot reach "), r.stderr
    assert "not a setting" not in r.stderr and "Traceback" not in r.stderr, r.stderr
    assert not (tmp_path / "config.yaml").exists()


def test_a_mistyped_option_is_answered_with_the_option_it_may_mean(tmp_path):
    r = run_cli("train", "task=unlok_reach", f"hydra.run.dir={tmp_path}")
    assert r.returncode != 0 and "Traceback" not in r.stderr, r.stderr
    assert "Error: task=unlok_reach is not an option of task; did you mean task=unlock_reach?" in r.stderr
    r = run_cli("train", "-m", "method=llmxhrl,vanila", f"hydra.sweep.dir={tmp_path}")  # a sweep's list
    assert "Error: method=vanila is not an option of method; did you mean method=vanilla?" in r.stderr
    assert "method=llmxhrl is not" not in r.stderr
    assert not [p for p in tmp_path.iterdir() if p.is_dir()]  # no job started


def test_semantic_checks_name_the_fix():
    with pytest.raises(build.ConfigError, match="prior=minilm"):
        build.check(make_cfg("method=llmxhrl", "prior=none"))
    with pytest.raises(build.ConfigError, match="env_steps"):
        build.check(make_cfg("train.env_steps=0"))
    # a value of the wrong type: Hydra's own error when it composes (the typed schemas of
    # llmhrl/schema.py), naming the key, not a traceback from deep in torch or numpy
    from hydra.errors import ConfigCompositionException

    for override, key, says in (("seed=abc", "seed", "could not be converted to Integer"),
                                ("seed=1.5", "seed", "could not be converted to Integer"),
                                ("train.env_steps=10k", "train.env_steps", "could not be converted to Integer"),
                                ("eval.episodes=true", "eval.episodes", "could not be converted to Integer"),
                                ("learner.skill_head=maybe", "learner.skill_head", "is not a valid bool"),
                                ("learner.lr=abc", "learner.lr", "could not be converted to Float"),
                                ("eval.greedy=maybe", "eval.greedy", "is not a valid bool"),
                                ("train.progress=maybe", "train.progress", "is not a valid bool"),
                                ("method.lambda_schedule=cosine", "method.lambda_schedule", "LambdaSchedule"),
                                ("method.lambda_schedule.start=high", "method.lambda_schedule.start", "Float"),
                                ("method.shaping_reward=abc", "method.shaping_reward", "Float"),
                                ("prior.yes_margin=abc", "prior.yes_margin", "Float"),
                                ("prior=simulated prior.error_rate=x", "prior.error_rate", "Float"),
                                ("env.time_obs=maybe", "env.time_obs", "is not a valid bool"),
                                ("prior=local prior.timeout=soon", "prior.timeout", "Float"),
                                ("prior=smollm prior.batch_size=all", "prior.batch_size", "Integer")):
        with pytest.raises(ConfigCompositionException) as e:
            make_cfg(*override.split())
        cause = str(e.value.__cause__)
        assert says in cause and f"full_key: {key}" in cause, (override, cause)
    # what a type cannot say: a range, a set of values, a key that the schema lacks
    for override, says in (("seed=-1", "seed must be a whole number >= 0, got -1"),
                           ("train.env_steps=0", "train.env_steps must be a whole number >= 1, got 0"),
                           # no final evaluation to write eval.json from: it crashed after training
                           ("eval.episodes=0", "eval.episodes must be a whole number >= 1, got 0"),
                           ("eval.batch=0", "eval.batch must be a whole number >= 1"),
                           # a learner's settings (a ZeroDivisionError, an IndexError or torch's
                           # own ValueError before)
                           ("learner.num_envs=0", r"learner.num_envs must be a whole number >= 1, got 0 \(conf/learner/ppo.yaml\)"),
                           ("learner.lr=-1", r"learner.lr must be a number > 0, got -1.0 \(conf/learner/ppo.yaml\)"),
                           ("learner.gamma=1.5", r"learner.gamma must be a number in \(0, 1\]"),
                           ("learner=impala learner.rho_thresh=0", r"learner.rho_thresh must be a number > 0.*impala.yaml"),
                           ("learner.discount=gamma", r"learner.discount must be one of smdp, decision, got 'gamma' \(smdp"),
                           # a key that no learner reads: it was dropped, and the run trained the default
                           ("+learner.gae_lamda=0.9", r"learner.gae_lamda is not a setting of learner; did you mean learner.gae_lambda"),
                           # the method's schedule (a TypeError or ValueError traceback at the first
                           # decision before)
                           ("method.lambda_schedule.kind=cosin",
                            r"method.lambda_schedule.kind must be one of linear, cosine, exponential, constant, got 'cosin'"),
                           ("method.lambda_schedule.end_frac=2", r"end_frac must be a number in \[0, 1\]"),
                           ("+method.lambda_schedule.stop=0", "method.lambda_schedule.stop is not a setting of method.lambda_schedule"),
                           ("method.policy=greedy", "method.policy must be one of learned, oracle, saycan"),
                           # the run's other settings: episodes that end at once, a crash at the
                           # first checkpoint
                           ("env.skill_budget=0", "env.skill_budget must be a whole number >= 1, got 0"),
                           ("env.max_decisions=0", "env.max_decisions must be a whole number >= 1"),
                           ("train.checkpoint_every=0", "train.checkpoint_every must be a whole number >= 1"),
                           ("train.checkpoint_interval_s=-1", "train.checkpoint_interval_s must be a number >= 0"),
                           ("prior.yes_margin=-1", r"prior.yes_margin must be a number >= 0.*conf/prior/minilm.yaml"),
                           ("logger=wandb logger.mode=foo", "logger.mode must be one of auto, offline, online, disabled"),
                           # what Hydra's message suggests for a mistyped key: an unused key, the
                           # defaults trained
                           ("+eval.evry=5", r"eval.evry is not a setting of eval; did you mean eval.every\?"),
                           ("+train.env_step=5", "did you mean train.env_steps"),
                           # a misspelt key in a prior's settings (+, or a user's prior file)
                           ("prior=simulated +prior.eror_rate=0.2", "prior.eror_rate is not a setting of prior; did you mean prior.error_rate"),
                           ("prior=openai +prior.modle=gpt-4o", "prior.modle is not a setting of prior; did you mean prior.mode or prior.model"),
                           ("+task.env_step=5", "task.env_step is not a setting of task; did you mean task.env_steps"),
                           ("prior=local prior.model=m prior.preflight=false prior.retries=-1", "prior.retries must be a whole number >= 0")):
        with pytest.raises(build.ConfigError, match=says):
            build.check(make_cfg(*override.split()))
    with pytest.raises(build.ConfigError, match=r"prior.mode must be one of per_skill, batched, got 'foo'"):
        build.check(make_cfg("prior=local", "prior.model=m", "prior.preflight=false", "prior.mode=foo"))
    with pytest.raises(build.ConfigError, match=r"skills.escape must be a whole number >= 1, got -1"):
        build.check(make_cfg("skills=learned", "skills.escape=-1"))
    build.check(make_cfg("skills=learned", "skills.escape=null"))  # off
    with pytest.raises(build.ConfigError, match=r"prior.error_rate must be a number in \[0, 1\].*got 1.5"):
        build.check(make_cfg("prior=simulated", "prior.error_rate=1.5"))
    build.check(make_cfg("method.lambda_schedule.kind=cosine"))  # every method's own schedule passes
    for method in ("vanilla", "shaped", "oracle", "saycan"):
        build.check(make_cfg(f"method={method}"))


def test_help_lists_groups():
    out = run_cli("--help").stdout
    for g in ("env", "task", "method", "prior", "learner", "logger"):
        assert f"{g}:" in out
    hydra_help = run_cli("train", "--help").stdout
    assert "key_corridor_v1" in hydra_help and "llmxhrl" in hydra_help


def test_groups_lists_one_group_or_names_the_groups():
    from typer.testing import CliRunner

    from llmhrl.cli import app
    from llmhrl.errors import UserError

    r = CliRunner().invoke(app, ["groups", "prior"])
    assert r.exit_code == 0 and r.output.startswith("prior: ") and len(r.output.splitlines()) == 1
    assert "smollm" in r.output and "minilm" in r.output
    r = CliRunner().invoke(app, ["groups", "priors"])  # CliRunner bypasses the one-line printer
    assert isinstance(r.exception, UserError) and "no config group 'priors'; the groups are env" in str(r.exception)
    assert len(CliRunner().invoke(app, ["groups"]).output.splitlines()) == len(config_groups())


def test_help_joins_a_docstrings_lines_and_keeps_its_words():
    """A command's docstring reads as one paragraph in ``--help`` (Rich's default mode broke it
    where the source line ended), and markdown mode drops no word of it."""
    import os
    import subprocess
    import sys

    def wide(*args):
        return subprocess.run([sys.executable, "-m", "llmhrl.cli", *args], capture_output=True, text=True,
                              timeout=300, env={**os.environ, "COLUMNS": "250"}).stdout

    assert "95% bootstrap band; oracle and saycan as lines) and a markdown table per task" in wide("--help")
    assert "Hydra overrides: task=... prior=... prior.FIELD=..." in wide("prior", "inspect", "--help")


def test_help_keeps_the_brackets_of_list_overrides():
    """Rich reads ``[goto]`` as markup and drops it unless escaped: the help shows the override whole."""
    assert "skills.pretrain.types=[goto]" in run_cli("skills", "pretrain", "--help").stdout.replace("\n", " ")
    assert "skills.pretrain.types=[..]" in run_cli("skills", "eval", "--help").stdout


def test_the_learned_crafter_settings_come_with_the_task_on_those_skills():
    """conf/_task_skills/make_stone_pickaxe_learned.yaml: the settings under which the high level
    learned MakeStonePickaxe on the learned skills (docs/skills.md) are what the plain command gets,
    and only there; the preset's sweep gets them too, and a command-line override still wins."""
    learned = make_cfg("env=crafter", "task=make_stone_pickaxe", "skills=learned")
    assert (learned.learner.gamma, learned.learner.bootstrap_truncated, learned.train.env_steps) == \
        (0.997, False, 500000)
    planner = make_cfg("env=crafter", "task=make_stone_pickaxe")
    assert (planner.learner.gamma, planner.learner.bootstrap_truncated, planner.train.env_steps) == \
        (0.99, True, 300000)
    other = make_cfg("env=crafter", "task=make_wood_pickaxe", "skills=learned")
    assert other.learner.gamma == 0.99 and other.learner.bootstrap_truncated
    preset = make_cfg("experiment=learned_crafter", "task=make_stone_pickaxe", "method=vanilla")
    assert (preset.learner.gamma, preset.learner.bootstrap_truncated, preset.train.env_steps) == \
        (0.997, False, 500000)
    mine = make_cfg("env=crafter", "task=make_stone_pickaxe", "skills=learned", "learner.gamma=0.99",
                    "task.env_steps=300000")
    assert (mine.learner.gamma, mine.train.env_steps) == (0.99, 300000)
    from llmhrl.runner.conf import task_skills_settings  # what the run's log names: its own values

    assert task_skills_settings(mine) == ("conf/_task_skills/make_stone_pickaxe_learned.yaml", {
        "task.env_steps": 300000, "learner.gamma": 0.99, "learner.bootstrap_truncated": False})
    assert task_skills_settings(planner) is None and task_skills_settings(other) is None


def test_a_configs_error_comes_before_torch_is_imported(tmp_path):
    """`llmhrl train` checks the config (here a missing API key and a task of another env)
    before it imports torch, TensorDict and TorchRL: the error comes in about a second."""
    import os
    import subprocess
    import sys

    code = ("import sys; sys.argv = ['llmhrl train', *sys.argv[1:]]\n"
            "from llmhrl.runner.entry import main\n"
            "try:\n    main()\n"
            "except SystemExit as e:\n    print(sorted(m for m in ('torch', 'tensordict', 'torchrl') if m in sys.modules), e)\n")
    env = {k: v for k, v in os.environ.items() if k != "OPENAI_API_KEY"}
    for args, error in ((["prior=openai"], "export OPENAI_API_KEY"),
                        (["task=make_stone_pickaxe"], "run with env=crafter")):
        r = subprocess.run([sys.executable, "-c", code, *args, f"hydra.run.dir={tmp_path}"], capture_output=True,
                           text=True, env=env, timeout=120)
        assert r.stdout.startswith("[] Error: ") and error in r.stdout, (r.stdout, r.stderr[-2000:])


def test_eval_of_a_wrong_directory_is_its_error_before_torch_is_imported(tmp_path):
    """`llmhrl eval` names a directory without a run before it imports torch (2.3 s before)."""
    import subprocess
    import sys

    code = ("import sys\nfrom llmhrl.runner.eval_run import evaluate_run\n"
            "try:\n    evaluate_run(sys.argv[1])\n"
            "except FileNotFoundError as e:\n    print(sorted(m for m in ('torch', 'tensordict', 'torchrl') if m in sys.modules), e)\n")
    r = subprocess.run([sys.executable, "-c", code, str(tmp_path / "nowhere")], capture_output=True, text=True,
                       timeout=120)
    assert r.stdout.startswith("[] ") and "a finished llmhrl run directory" in r.stdout, \
        (r.stdout, r.stderr[-2000:])
