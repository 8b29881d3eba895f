"""Language-model priors end to end against a real OpenAI-protocol HTTP server on loopback:
prompts, parsing, per-skill / batched / soft modes, retries, failures, the shared cache,
replay, key hygiene."""

import json
import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from llmhrl.priors.answers import parse_batched, parse_yes_no, soft_yes
from llmhrl.priors.base import PriorQuery
from llmhrl.priors.cache import CacheError, ResponseCache, read_records
from llmhrl.priors.llm import PriorUnavailable
from llmhrl.priors.prompts import PromptSet
from llmhrl.runner import build
from llmhrl.runner.build import ConfigError
from llmhrl.runner.train import train
from tests.conftest import TINY, make_cfg, run_cli
from tests.llm_server import FakeLLMServer, rule_answer

GOAL = "open the locked green door and go to the blue box"


@pytest.fixture
def server():
    with FakeLLMServer() as s:
        yield s


@pytest.fixture
def cache_dir(tmp_path, monkeypatch):
    d = tmp_path / "cache"
    monkeypatch.setenv("LLMHRL_CACHE_DIR", str(d))
    return d


def local(server, *overrides):
    return make_cfg("prior=local", f"prior.api_base={server.url}", "prior.model=rule-model",
                    "prior.backoff=0.01", *overrides)


def skills_of(cfg):
    return tuple(build.option_env(cfg).library.descriptions)


def expected_F(goal, traj, skills):
    return np.array([rule_answer(goal, traj, s) for s in skills], dtype=np.float32)


# -- prompts and parsing -----------------------------------------------------------------
def test_rendered_prompt_is_pinned_to_the_appendix_format():
    cfg = make_cfg()
    prompts = PromptSet.from_config(cfg.env.prompt)
    skills = ["pick:red:ball", "pick:red:key", "pick:green:ball", "pick:green:key",
              "pick:blue:ball", "pick:blue:key"]
    text = prompts.render(GOAL, "pick:green:key, unlock:green:door", "goto:blue:box", skills)
    assert text.startswith(
        'You are a 2D maze-solving agent with access to a variety of low-level skills such as '
        '"pick:red:ball", "pick:red:key", "pick:green:ball", "pick:green:key", "pick:blue:ball"'
        '... Answer each question with one word: Yes or No.\n\n'
        f"Goal: {GOAL}\nSo far: \nQuestion: Should I pick:red:ball?\nAnswer: No\n\n")
    assert text.endswith(
        f"Goal: {GOAL}\nSo far: pick:green:key, unlock:green:door\nQuestion: Should I goto:blue:box?\n"
        "Answer: Yes\n\n"
        f"Goal: {GOAL}\nSo far: pick:green:key, unlock:green:door\nQuestion: Should I goto:blue:box?\n"
        "Answer:")
    assert text.count("Answer:") == len(cfg.env.prompt.examples) + 1


@pytest.mark.parametrize("text,value", [("Yes", True), (" yes.", True), ("YES, because it is", True),
                                        ("No", False), ("no!", False), ('"No"', False),
                                        ("Maybe", None), ("", None), ("Yesterday", None),
                                        ("I think yes", None)])
def test_yes_no_parsing(text, value):
    assert parse_yes_no(text) is value


def test_batched_parsing_needs_every_answer_once():
    assert parse_batched("1. Yes\n2. no\n3) YES, since", 3) == [True, False, True]
    assert parse_batched("1. Yes\n3. No", 3) is None  # a gap
    assert parse_batched("1. Yes\n1. No\n2. No", 2) is None  # a repeat
    assert parse_batched("Sure! Here you go.", 2) is None


def test_soft_yes_from_logprobs():
    top = [{"token": "Yes", "logprob": np.log(0.6)}, {"token": " no", "logprob": np.log(0.2)},
           {"token": "Maybe", "logprob": np.log(0.2)}]
    assert soft_yes(top) == pytest.approx(0.75)
    assert soft_yes(None) is None and soft_yes([{"token": "x", "logprob": 0.0}]) is None


# -- providers against the server ---------------------------------------------------------
def test_per_skill_mode_asks_each_skill_and_caches(server, cache_dir):
    cfg = local(server)
    skills = skills_of(cfg)
    p = build.prior_provider(cfg)
    F = p.answer(PriorQuery(GOAL, "pick:green:key", skills))
    assert np.array_equal(F, expected_F(GOAL, "pick:green:key", skills))
    assert p.stats.calls == p.stats.live_calls == len(skills) == len(server.counts)
    assert p.stats.prompt_tokens > 0 and p.stats.cost_usd == 0.0
    # A new provider (another run or process) answers from the disk cache: no request sent.
    q = build.prior_provider(cfg)
    assert np.array_equal(q.answer(PriorQuery(GOAL, "pick:green:key", skills)), F)
    assert (q.stats.live_calls, q.stats.cache_hits) == (0, len(skills))
    assert sum(server.counts.values()) == len(skills)
    assert p.name == "local(rule-model)" and p.is_language_model


def test_batched_mode_one_request_same_answers(server, cache_dir):
    cfg = local(server, "prior.mode=batched")
    skills = skills_of(cfg)
    p = build.prior_provider(cfg)
    F = p.answer(PriorQuery(GOAL, "", skills))
    assert np.array_equal(F, expected_F(GOAL, "", skills))
    assert p.stats.live_calls == 1 and p.stats.batched_fallbacks == 0


def test_batched_garbage_falls_back_to_per_skill_and_maps_unparsed(server, cache_dir):
    server.garbage = True
    cfg = local(server, "prior.mode=batched", "prior.unparsed_value=0.25")
    skills = skills_of(cfg)
    p = build.prior_provider(cfg)
    F = p.answer(PriorQuery(GOAL, "", skills))
    assert p.stats.batched_fallbacks == 1
    assert p.stats.live_calls == 1 + len(skills)
    assert p.stats.unparsed == len(skills) and np.all(F == 0.25)


def test_soft_mode_uses_logprobs_and_says_when_missing(server, cache_dir, caplog):
    cfg = local(server, "prior.soft=true")
    skills = skills_of(cfg)
    F = build.prior_provider(cfg).answer(PriorQuery(GOAL, "", skills))
    hard = expected_F(GOAL, "", skills)
    assert np.allclose(F, np.where(hard > 0, 0.8, 0.3))
    server.logprobs = False
    p = build.prior_provider(cfg)
    F2 = p.answer(PriorQuery(GOAL, "pick:green:key", skills))
    assert np.array_equal(F2, expected_F(GOAL, "pick:green:key", skills))
    assert p.stats.soft_missing == len(skills)
    assert "no usable log-probabilities" in caplog.text


def test_429_and_500_are_retried(server, cache_dir):
    server.fail_next = [429, 500, 503]
    cfg = local(server, "prior.mode=batched")
    p = build.prior_provider(cfg)
    F = p.answer(PriorQuery(GOAL, "", skills_of(cfg)))
    assert F.sum() > 0 and p.stats.retries == 3 and p.stats.live_calls == 1


def test_timeout_exhausts_retries_then_stops_or_skips(server, cache_dir):
    server.delay = 1.5
    cfg = local(server, "prior.mode=batched", "prior.timeout=0.3", "prior.retries=1")
    skills = skills_of(cfg)
    with pytest.raises(PriorUnavailable, match="failed 2 times"):
        build.prior_provider(cfg).answer(PriorQuery(GOAL, "", skills))
    p = build.prior_provider(local(server, "prior.mode=batched", "prior.timeout=0.3",
                                   "prior.retries=0", "prior.on_failure=skip"))
    F = p.answer(PriorQuery(GOAL, "", skills))
    assert p.stats.skipped == 1 and np.all(F == F[0])  # constant F: p_CS adds nothing


def test_refused_connection_is_a_clear_error(cache_dir):
    cfg = make_cfg("prior=local", "prior.api_base=http://127.0.0.1:9/v1", "prior.model=m")
    with pytest.raises(ConfigError, match="cannot reach http://127.0.0.1:9/v1"):
        build.check(cfg)
    cfg = make_cfg("prior=local", "prior.api_base=http://127.0.0.1:9/v1", "prior.model=m",
                   "prior.preflight=false", "prior.retries=1", "prior.backoff=0.01", "prior.mode=batched")
    with pytest.raises(PriorUnavailable, match="127.0.0.1:9"):
        build.prior_provider(cfg).answer(PriorQuery(GOAL, "", ("pick:green:key",)))


def test_missing_api_key_names_the_variable(monkeypatch):
    monkeypatch.delenv("OPENAI_API_KEY", raising=False)
    with pytest.raises(ConfigError, match="export OPENAI_API_KEY"):
        build.check(make_cfg("prior=openai"))
    with pytest.raises(ConfigError, match="prior.model"):
        build.check(make_cfg("prior=litellm"))


def test_importing_llmhrl_touches_no_network():
    code = textwrap.dedent("""
        import socket
        def refuse(*a, **k):
            raise AssertionError("network access at import")
        socket.socket.connect = refuse
        socket.create_connection = refuse
        import llmhrl, llmhrl.cli, llmhrl.runner.build, llmhrl.priors.llm, llmhrl.runner.train
        from llmhrl.priors.llm import _litellm
        _litellm()
        print("ok")
    """)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0 and "ok" in out.stdout, out.stderr[-2000:]


# -- the cache ----------------------------------------------------------------------------
WRITER = textwrap.dedent("""
    import sys
    from llmhrl.priors.cache import ResponseCache
    c = ResponseCache(sys.argv[1])
    w, n = int(sys.argv[2]), int(sys.argv[3])
    for i in range(n):
        c.set(f"w{w}-{i}", {"key": f"w{w}-{i}", "prompt": "p", "identity": {}, "response": {"i": i}})
        c.set(f"shared-{i}", {"key": f"shared-{i}", "prompt": "p", "identity": {}, "response": {"i": i}})
""")


def test_concurrent_writers_lose_nothing(tmp_path):
    d = tmp_path / "c"
    procs = [subprocess.Popen([sys.executable, "-c", WRITER, str(d), str(w), "300"]) for w in range(4)]
    assert all(p.wait(timeout=180) == 0 for p in procs)
    c = ResponseCache(d)
    assert all(c.get(f"w{w}-{i}")["response"]["i"] == i for w in range(4) for i in range(300))
    assert all(f"shared-{i}" in c for i in range(300))
    assert len(c) == 4 * 300 + 300


def test_killed_writer_leaves_a_readable_cache(tmp_path):
    d = tmp_path / "c"
    p = subprocess.Popen([sys.executable, "-c", WRITER, str(d), "0", "1000000"])
    import time

    # killed while writing: once it has written some (a fixed sleep let a busy machine kill it
    # before its imports were done)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and not (d / "cache.db").exists():
        time.sleep(0.2)
    seen = ResponseCache(d)
    while time.monotonic() < deadline and len(seen) <= 50:
        time.sleep(0.2)
    p.kill()
    p.wait()
    c = ResponseCache(d)
    n = sum(1 for _ in c.records())
    assert n > 10
    assert all(c.get(f"w0-{i}")["response"]["i"] == i for i in range(n // 2 - 5))


def test_corrupt_cache_is_a_clear_error(tmp_path):
    d = tmp_path / "c"
    d.mkdir()
    (d / "cache.db").write_bytes(b"this is not a database" * 100)
    with pytest.raises(Exception, match="unreadable.*fresh directory"):
        ResponseCache(d)


# -- runs ---------------------------------------------------------------------------------
def _rows(d):
    return [json.loads(line) for line in (d / "metrics.jsonl").read_text().splitlines()]


def _learning(rows):
    return [{k: v for k, v in r.items() if not k.startswith("prior") and k != "steps_per_s"} for r in rows]


def test_replay_reproduces_the_recorded_run(server, cache_dir, tmp_path):
    rec = tmp_path / "rec"
    cfg = local(server, *TINY, "prior.mode=batched", "seed=3")
    train(cfg, rec)
    out = tmp_path / "answers.jsonl"
    r = run_cli("prior", "export", str(out), "prior=local")
    assert r.returncode == 0, r.stderr
    assert f"exported {len(server.counts)} answers" in r.stdout
    server.stop()  # the replay must not need the server
    rep = tmp_path / "rep"
    rcfg = make_cfg(*TINY, "prior=replay", f"prior.file={out}", "prior.mode=batched", "seed=3")
    train(rcfg, rep)
    a, b = _rows(rec), _rows(rep)
    assert _learning(a) == _learning(b)
    assert b[-1]["prior"] == "replay(local:rule-model)" and b[-1]["prior_live_calls"] == 0
    assert b[-1]["prior_cache_hits"] == a[-1]["prior_calls"]
    assert json.loads((rec / "eval.json").read_text())["success_rate"] == \
        json.loads((rep / "eval.json").read_text())["success_rate"]
    # eval of the trained llmxhrl checkpoint asks the (now absent) prior nothing
    r = run_cli("eval", str(rec), "--episodes", "3")
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["prior_queries"] == 0
    # a prompt the file lacks stops a replay with a message that says what to do
    with pytest.raises(PriorUnavailable, match="llmhrl prior warm"):
        build.prior_provider(rcfg).answer(PriorQuery("go to the red ball", "", ("drop",)))


def test_server_going_away_stops_the_run_with_checkpoint_then_resumes(cache_dir, tmp_path):
    out = tmp_path / "run"
    with FakeLLMServer() as s1:
        cfg = local(s1, *TINY, "prior.mode=batched", "prior.retries=1", "train.checkpoint_every=1",
                    "train.env_steps=3000", "env.max_decisions=6")
        sent = {"n": 0}
        orig = s1.reply

        def dying(body, prompt):  # answers 40 requests, then the server is gone
            sent["n"] += 1
            if sent["n"] == 40:
                import threading

                threading.Thread(target=s1.stop).start()
            return orig(body, prompt)

        s1.reply = dying
        with pytest.raises(PriorUnavailable, match=r"last checkpoint \(iteration \d+\) is intact"):
            train(cfg, out)
    assert (out / "checkpoint.pt").exists() and not (out / "eval.json").exists()
    stopped_at = len(_rows(out))
    with FakeLLMServer() as s2:  # a new server on another port: cached answers still apply
        result = train(local(s2, *TINY, "prior.mode=batched", "train.checkpoint_every=1",
                             "train.env_steps=3000", "env.max_decisions=6"), out)
    assert result["episodes"] == 3 and len(_rows(out)) > stopped_at


def test_api_key_never_written(server, cache_dir, tmp_path, monkeypatch):
    planted = "sk-planted-0123456789abcdef"
    monkeypatch.setenv("OPENAI_API_KEY", planted)
    monkeypatch.setenv("WANDB_MODE", "offline")
    out = tmp_path / "run"
    cfg = make_cfg(*TINY, "prior=openai", f"prior.api_base={server.url}", "prior.model=rule-model",
                   "prior.mode=batched", "logger=wandb", "logger.mode=offline", "train.env_steps=600")
    train(cfg, out)
    exported = tmp_path / "a.jsonl"
    ResponseCache(cache_dir).export(exported)
    leaks = []
    for root in (out, cache_dir, exported):
        files = [root] if root.is_file() else [p for p in root.rglob("*") if p.is_file()]
        for f in files:
            if planted.encode() in f.read_bytes():
                leaks.append(str(f))
    assert not leaks
    assert any(out.rglob("*.wandb")) or any(out.rglob("wandb"))


def test_multirun_asks_each_distinct_query_once(server, cache_dir, tmp_path):
    args = ["train", "-m", "hydra/launcher=joblib", "hydra.launcher.n_jobs=2", "seed=0,1",
            "prior=local", f"prior.api_base={server.url}", "prior.model=rule-model",
            "prior.mode=batched", "train.progress=false", *TINY, "train.env_steps=800"]
    env = {**os.environ, "LLMHRL_CACHE_DIR": str(cache_dir)}
    r = subprocess.run([sys.executable, "-m", "llmhrl.cli", *args, f"hydra.sweep.dir={tmp_path}/a"],
                       capture_output=True, text=True, timeout=600, env=env)
    assert r.returncode == 0, r.stderr[-3000:]
    assert max(server.counts.values()) == 1  # parallel jobs never sent the same request twice
    live = [_rows(d)[-1]["prior_live_calls"] for d in sorted((tmp_path / "a").glob("*_seed*"))]
    assert sum(live) == len(server.counts) and len(live) == 2
    sent = sum(server.counts.values())
    # the same sweep again, its jobs in-process (n_jobs=1): the answers come from the shared cache
    r = subprocess.run([sys.executable, "-m", "llmhrl.cli", *args, "hydra.launcher.n_jobs=1",
                        f"hydra.sweep.dir={tmp_path}/b"],
                       capture_output=True, text=True, timeout=600, env=env)
    assert r.returncode == 0, r.stderr[-3000:]
    rows = [_rows(d)[-1] for d in sorted((tmp_path / "b").glob("*_seed*"))]
    assert [x["prior_live_calls"] for x in rows] == [0, 0] and all(x["prior_cache_hits"] > 0 for x in rows)
    assert sum(server.counts.values()) == sent


def test_prior_cli_warm_dry_run_then_warm_then_inspect(server, cache_dir):
    base = ["prior=local", f"prior.api_base={server.url}", "prior.model=rule-model", "prior.mode=batched",
            "task=unlock_reach"]
    r = run_cli("prior", "warm", *base, "--scope", "relevant", "--max-goals", "2", "--dry-run")
    assert r.returncode == 0, r.stderr
    assert "to send: " in r.stdout and len(server.counts) == 0
    n_ctx = int(r.stdout.split(" contexts")[0].split()[-3])
    r = run_cli("prior", "warm", *base, "--scope", "relevant", "--max-goals", "2")
    assert r.returncode == 0, r.stderr
    assert len(server.counts) == n_ctx
    r = run_cli("prior", "warm", *base, "--scope", "relevant", "--max-goals", "2", "--dry-run")
    assert f"already cached: {n_ctx}; to send: 0 requests" in r.stdout
    r = run_cli("prior", "inspect", *base, "--episodes", "3")
    assert r.returncode == 0, r.stderr
    result = json.loads(r.stdout[r.stdout.index("{"):])
    for k in ("top1_accuracy", "yes_precision", "yes_recall"):
        assert 0.0 <= result[k] <= 1.0
    assert result["prior"] == "local(rule-model)" and "| so far |" in r.stdout


def test_export_import_round_trip(server, cache_dir, tmp_path):
    cfg = local(server, "prior.mode=batched")
    build.prior_provider(cfg).answer(PriorQuery(GOAL, "", skills_of(cfg)))
    f = tmp_path / "a.jsonl"
    assert ResponseCache(cache_dir).export(f) == 1
    other = ResponseCache(tmp_path / "other")
    assert other.import_(f) == 1 and other.import_(f) == 0
    f.write_text(f.read_text() + "{not json\n")
    with pytest.raises(Exception, match="a.jsonl:2"):
        ResponseCache(tmp_path / "third").import_(f)


def test_gzip_export_filters_merges_and_a_corrupt_file_is_a_clear_error(tmp_path):
    c = ResponseCache(tmp_path / "c")
    for i, prov in enumerate(("smollm", "local", "smollm")):
        c.set(f"k{i}", {"key": f"k{i}", "prompt": "p", "identity": {"provider": prov, "model": "m"},
                        "response": {"p_yes": [0.5]}})
    f = tmp_path / "a.jsonl.gz"
    assert c.export(f, provider="smollm") == 2
    assert sorted(r["key"] for r in read_records(f)) == ["k0", "k2"]
    assert c.export(f, provider="local", merge=True) == 3 and c.export(f, provider="local") == 1
    assert c.export(f, provider="smollm", model="other") == 0
    # into a directory of shards (how answers ship): only what none of its files holds, as a new file
    shards = tmp_path / "shipped"
    shards.mkdir()
    assert c.export(shards, provider="smollm") == 2 and [p.name for p in shards.iterdir()] == ["answers-01.jsonl.gz"]
    assert c.export(shards, provider="smollm") == 0 and len(list(shards.iterdir())) == 1
    c.set("k3", {"key": "k3", "prompt": "p", "identity": {"provider": "smollm", "model": "m"},
                 "response": {"p_yes": [0.25]}})
    assert c.export(shards) == 2  # k1 (local) and k3 are new
    assert sorted(p.name for p in shards.iterdir()) == ["answers-01.jsonl.gz", "answers-02.jsonl.gz"]
    assert sorted(r["key"] for r in read_records(shards / "answers-02.jsonl.gz")) == ["k1", "k3"]
    from llmhrl.priors.smollm import shipped_answers

    assert sorted(shipped_answers(str(shards))) == ["k0", "k1", "k2", "k3"]
    assert shipped_answers(str(shards))["k3"].tolist() == [0.25]
    assert ResponseCache(tmp_path / "fresh").import_(shards) == 4  # every shard of the directory
    c.export(f)
    f.write_bytes(f.read_bytes()[:-20])  # truncated
    with pytest.raises(CacheError, match="a.jsonl.gz is unreadable"):
        list(read_records(f))


def test_exporting_no_answer_says_what_the_cache_holds(tmp_path, monkeypatch):
    """`llmhrl prior export` that would write an empty file (an empty cache, or a filter that
    matches nothing) stops saying so: replayed, such a file is a prior that knows nothing."""
    from typer.testing import CliRunner

    from llmhrl.cli import app
    from llmhrl.errors import UserError

    monkeypatch.setenv("LLMHRL_CACHE_DIR", str(tmp_path / "c"))
    r = CliRunner().invoke(app, ["prior", "export", str(tmp_path / "a.jsonl")])
    assert isinstance(r.exception, UserError) and "is empty" in str(r.exception), r.output
    c = ResponseCache(tmp_path / "c")
    c.set("k0", {"key": "k0", "prompt": "p", "identity": {"provider": "smollm", "model": "m"},
                 "response": {"p_yes": [0.5]}})
    c.close()
    r = CliRunner().invoke(app, ["prior", "export", str(tmp_path / "a.jsonl"), "--provider", "local"])
    assert isinstance(r.exception, UserError), r.output
    assert "matches --provider local; it holds --provider smollm --model m (1)" in str(r.exception)
    assert not (tmp_path / "a.jsonl").exists()
    r = CliRunner().invoke(app, ["prior", "export", str(tmp_path / "a.jsonl"), "--provider", "smollm"])
    assert r.exit_code == 0 and "exported 1 answers" in r.output, r.output


def test_cache_is_bounded_in_size(tmp_path):
    c = ResponseCache(tmp_path / "c", size_limit_gb=200_000 / 2**30)  # about 200 kB
    blob = "x" * 2000
    for i in range(1000):  # about 2 MB offered
        c.set(f"k{i}", {"key": f"k{i}", "prompt": blob, "identity": {}, "response": {}})
    assert 0 < len(c) < 1000
    assert c.get("k999") is not None  # the newest entries stay


def _local_run_log(server, cache_dir, out, *extra):
    """A non-interactive ``llmhrl train prior=local`` run (as in a sweep job or Slurm): its
    stdout, stderr and Hydra's job log, as lines."""
    env = {**os.environ, "LLMHRL_CACHE_DIR": str(cache_dir)}
    env.pop("LITELLM_LOG", None)
    r = subprocess.run([sys.executable, "-m", "llmhrl.cli", "train", "prior=local",
                        f"prior.api_base={server.url}", "prior.model=rule-model", *TINY,
                        "prior.mode=batched", "train.progress=true", "train.env_steps=1000",
                        f"hydra.run.dir={out}", *extra],
                       capture_output=True, text=True, timeout=600, env=env)
    assert r.returncode == 0, r.stderr[-3000:]
    logs = "".join(p.read_text() for p in out.glob("*.log"))
    return (r.stdout + r.stderr + logs).splitlines()


def test_a_local_llm_run_logs_no_litellm_info_and_reports_retries_once(server, cache_dir, tmp_path):
    server.fail_next = [500, 503]
    gets = server.gets
    lines = _local_run_log(server, cache_dir, tmp_path / "quiet", "prior.backoff=0.05")  # retry soon
    assert len(server.counts) > 10  # the run did talk to the model
    # it checked once that the server answers (GET /models), before it imported the training
    # stack; building the run's prior did not ask again (IMPALA's actors: the test below)
    assert server.gets - gets == 1, server.gets - gets
    assert not [x for x in lines if "LiteLLM" in x or "HTTP Request" in x], lines[:20]
    retries = [x for x in lines if "retry" in x and "rule-model" in x]
    # each retry once, in llmhrl's words, on the console and in the job log (same line twice)
    assert len({x.split("] ")[-1].split(" - ")[-1] for x in retries}) == 2, retries
    # the run's own lines (console and train.log: what it is, progress every 5% but at least 2 s
    # apart, the result) are bounded, and everything else is a few lines, not a library's INFO flood
    own = [x for x in lines if "[llmhrl.run" in x or "unlock_reach/llmxhrl/local/s0: " in x]
    assert 6 <= len(own) < 70, own
    assert any("steps (100%)" in x for x in own) and any("evaluation: success" in x for x in own), own
    assert len(lines) - len(own) < 40, [x for x in lines if x not in own]
    # the test can fail: litellm's own log is there when asked for
    loud = _local_run_log(server, tmp_path / "cache2", tmp_path / "loud", "prior.verbose=true",
                          "train.env_steps=100")
    assert any("LiteLLM" in x for x in loud)


def test_counters_of_an_older_checkpoint_read_zero():
    """A run resumed from a checkpoint written before a counter existed (its pickled PriorStats
    lacks the field) still reports every counter."""
    from llmhrl.priors.base import PriorStats

    old = PriorStats(queries=3)
    del old.__dict__["shipped_hits"]  # as unpickled from a checkpoint written before the field
    m = old.as_metrics()
    assert m["prior_shipped_hits"] == 0 and m["prior_queries"] == 3
    assert set(m) == {f"prior_{k}" for k in PriorStats().__dict__}


def test_a_run_reaches_the_server_once_before_it_trains(server, cache_dir, tmp_path):
    """`llmhrl train prior=local` checks that the server answers once (GET /models), before it
    imports the training stack; building the run's prior does not ask again (PPO's run: the log
    test above), nor does each IMPALA actor, which builds its own prior."""
    env = {**os.environ, "LLMHRL_CACHE_DIR": str(cache_dir)}
    for learner in ("impala",):
        before = server.gets
        r = subprocess.run([sys.executable, "-m", "llmhrl.cli", "train", "prior=local",
                            f"prior.api_base={server.url}", "prior.model=rule-model", "prior.mode=batched",
                            f"learner={learner}", *TINY, "train.env_steps=100", "++learner.num_actors=1",
                            f"hydra.run.dir={tmp_path / learner}"],
                           capture_output=True, text=True, timeout=300, env=env)
        assert r.returncode == 0, r.stderr[-3000:]
        assert server.gets - before == 1, (learner, server.gets - before)
    assert sum(server.counts.values()) > 0  # the runs did ask the model


def test_an_env_without_a_prompt_is_named_when_an_llm_prior_is_built():
    # the env schema holds a prompt key in every env (null where an env has none)
    cfg = make_cfg("prior=local", "prior.model=m", "prior.preflight=false", "env.prompt=null")
    with pytest.raises(ConfigError, match="env=minigrid has no prompt: add a prompt: section"):
        build.prior_provider(cfg)
