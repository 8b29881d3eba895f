"""Progress of long runs: plain lines off a terminal (a bounded number), a bar on one."""

import io

from llmhrl.runner.progress import Progress


class _Tty(io.StringIO):
    def isatty(self):
        return True


def _clock(monkeypatch):
    import llmhrl.runner.progress as progress

    clock = {"t": 0.0}
    monkeypatch.setattr(progress.time, "monotonic", lambda: clock["t"])
    return clock


def test_plain_lines_every_5_percent_when_not_a_terminal(monkeypatch):
    clock = _clock(monkeypatch)
    out = io.StringIO()
    p = Progress(150_000, desc="unlock_reach/llmxhrl/s0", stream=out, every_s=1e9)
    for n in range(0, 150_001, 512):  # one update per PPO iteration's worth of steps, 0.3 s each
        clock["t"] += 0.3
        p.update_to(n, success="0.50", sps="1500")
    p.update_to(150_000)
    p.close()
    lines = out.getvalue().splitlines()
    assert 19 <= len(lines) <= 21, lines
    assert "\r" not in out.getvalue()
    assert lines[-1].startswith("unlock_reach/llmxhrl/s0: 150000/150000 steps (100%)")
    assert "success 0.50" in lines[0] and "eta" in lines[0]


def test_a_run_of_a_second_writes_its_last_line_only(monkeypatch):
    """A tiny job (a test sweep's, a uArm run) crosses every 5% within a second: one line, not 20."""
    clock = _clock(monkeypatch)
    out, lines = io.StringIO(), []
    p = Progress(2000, desc="uarm/llmxhrl/s0", stream=out, every_s=30, log=lines.append)
    for n in range(0, 2001, 20):
        clock["t"] += 0.01
        p.update_to(n)
    p.close()
    assert out.getvalue().splitlines() == lines and len(lines) == 1, lines
    assert lines[0].startswith("uarm/llmxhrl/s0: 2000/2000 steps (100%)")


def test_plain_lines_also_every_30_seconds(monkeypatch):
    clock = _clock(monkeypatch)
    out = io.StringIO()
    p = Progress(1_000_000, stream=out, every_s=30)
    for n in range(1, 11):  # a slow run: 0.1% per minute
        clock["t"] += 60
        p.update_to(n * 1000)
    assert len(out.getvalue().splitlines()) == 10


def test_a_bar_on_a_terminal_and_nothing_when_disabled():
    tty = _Tty()
    p = Progress(1000, stream=tty)
    p.update_to(500, success="0.1")
    p.close()
    assert "\r" in tty.getvalue()  # tqdm redraws in place
    quiet = io.StringIO()
    p = Progress(1000, stream=quiet, enabled=False)
    p.update_to(1000)
    p.close()
    assert quiet.getvalue() == ""


def test_log_gets_the_plain_lines_under_a_bar_and_when_disabled(monkeypatch):
    clock = _clock(monkeypatch)
    for stream, enabled in ((_Tty(), True), (io.StringIO(), False)):
        lines = []
        p = Progress(1000, stream=stream, enabled=enabled, every_s=1e9, log=lines.append)
        for n in range(0, 1001, 10):
            clock["t"] += 1.0
            p.update_to(n, success="0.5")
        p.close()
        assert 19 <= len(lines) <= 21 and lines[-1].startswith(": 1000/1000 steps (100%), success 0.5")
        assert all("\r" not in line for line in lines)
    assert stream.getvalue() == ""  # disabled: the stream still gets nothing


def test_the_eta_is_at_the_recent_pace_not_the_average(monkeypatch):
    """A run that slows tenfold (a language-model prior starting to ask) shows the eta of its pace
    over the last 10 minutes; its average since the start would promise it far too soon."""
    import llmhrl.runner.progress as progress

    clock = {"t": 0.0}
    monkeypatch.setattr(progress.time, "monotonic", lambda: clock["t"])
    out = io.StringIO()
    p = Progress(1_000_000, stream=out, every_s=60, every_frac=1.0)
    n = 0
    for _ in range(60):  # an hour at 100 steps/s
        clock["t"] += 60
        n += 6000
        p.update_to(n)
    for _ in range(30):  # then half an hour at 10 steps/s
        clock["t"] += 60
        n += 600
        p.update_to(n)
    last = out.getvalue().splitlines()[-1]
    left = (1_000_000 - n) / 10  # seconds at the pace of the last 10 minutes: 62,200 s
    assert last.endswith(f"eta {progress._dur(left)}"), last
    assert progress._dur(left) == "17h16m"  # the average since the start (70 steps/s) would say 2h28m
