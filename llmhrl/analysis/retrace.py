"""Retracing: a run of one code version trained again at another, compared row for row.

A sweep of an older code version need not be run again where one of its runs, trained again at
the current code, gives identical metrics: every row of ``metrics.jsonl`` and the final
evaluation, leaving out what measures the machine (wall time, steps per second) or where an
answer came from (disk cache, shipped answers, a live call: a property of the cache, not of the
run). :func:`compare` makes that check; :func:`record` keeps its outcome in the sweep directory's
``retraced.json``, which the results pages read (:func:`retraced`) to name, beside each older
code version, the version that retraced it and the runs that show it.
"""

from __future__ import annotations

import json
import math
from collections import defaultdict
from dataclasses import dataclass, field
from pathlib import Path

from llmhrl.errors import UserError

RECORD = "retraced.json"

# keys that measure the machine or the answer cache, not the run
_MACHINE = ("steps_per_s", "train_wall_s", "code_version", "prior_cache_hits", "prior_shipped_hits",
            "prior_live_calls")


class RetraceError(UserError, ValueError):
    """A directory that holds no finished run, or a record that cannot be read."""


@dataclass
class Retrace:
    """The outcome of comparing two runs' records."""

    rows: int
    other_rows: int
    differing: list[int] = field(default_factory=list)
    first: dict = field(default_factory=dict)  # key -> (this, other) at the first differing row
    eval_diff: dict = field(default_factory=dict)

    @property
    def identical(self) -> bool:
        return self.rows == self.other_rows and not self.differing and not self.eval_diff

    def text(self) -> str:
        if self.identical:
            return f"identical: {self.rows} metrics rows and the final evaluation (timings left out)"
        parts = []
        if self.rows != self.other_rows:
            parts.append(f"{self.rows} metrics rows against {self.other_rows}")
        if self.differing:
            parts.append(f"{len(self.differing)} rows differ, the first at row {self.differing[0] + 1}: "
                         + ", ".join(f"{k} {a!r} against {b!r}" for k, (a, b) in sorted(self.first.items())))
        if self.eval_diff:
            parts.append("the evaluation differs: "
                         + ", ".join(f"{k} {a!r} against {b!r}" for k, (a, b) in sorted(self.eval_diff.items())))
        return "different: " + "; ".join(parts)


def _strip(row: dict) -> dict:
    return {k: v for k, v in row.items() if k not in _MACHINE}


def _rows(run: Path) -> list[dict]:
    path = Path(run) / "metrics.jsonl"
    if not path.is_file() or not (Path(run) / "eval.json").is_file():
        raise RetraceError(f"{run} holds no finished run (metrics.jsonl and eval.json); "
                           f"give the directory of a run that finished")
    return [_strip(json.loads(line)) for line in path.read_text().splitlines() if line.strip()]


def _same(a, b) -> bool:
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return a == b


def _diff(a: dict, b: dict) -> dict:
    return {k: (a.get(k), b.get(k)) for k in set(a) | set(b) if not _same(a.get(k), b.get(k))}


def compare(run: Path, other: Path) -> Retrace:
    """Compare the records of ``run`` with those of ``other``, row for row."""
    a, b = _rows(run), _rows(other)
    out = Retrace(rows=len(a), other_rows=len(b))
    for i, (x, y) in enumerate(zip(a, b)):
        d = _diff(x, y)
        if d:
            if not out.differing:
                out.first = d
            out.differing.append(i)
    ea = _strip(json.loads((Path(run) / "eval.json").read_text()))
    eb = _strip(json.loads((Path(other) / "eval.json").read_text()))
    out.eval_diff = _diff(ea, eb)
    return out


def _name(run: Path) -> str:
    """A run's directory with its sweep directory's name: ``discount/battle_..._seed0``."""
    run = Path(run).resolve()
    return f"{run.parent.name}/{run.name}"


def version_of(run: Path) -> str:
    return str(json.loads((Path(run) / "eval.json").read_text()).get("code_version"))


def retraced(sweep: Path) -> dict[str, dict]:
    """``{older version: {"by": version, "runs": [[run, retraced by run], ...]}}`` of a sweep
    directory's ``retraced.json`` (empty where it has none)."""
    path = Path(sweep) / RECORD
    if not path.is_file():
        return {}
    try:
        data = json.loads(path.read_text())
    except json.JSONDecodeError as e:
        raise RetraceError(f"{path} is no JSON ({e}); remove it and record the retraces again "
                           f"(llmhrl retrace NEW OLD --record {sweep})") from e
    if not isinstance(data, dict) or not all(isinstance(v, dict) and "by" in v for v in data.values()):
        raise RetraceError(f"{path} does not map code versions to {{'by': ..., 'runs': [...]}}; remove it "
                           f"and record the retraces again (llmhrl retrace NEW OLD --record {sweep})")
    return data


def record(sweep: Path, run: Path, other: Path, result: Retrace) -> Path:
    """Keep, in ``sweep/retraced.json``, that ``run`` (the new code version) retraced ``other``
    (an older one) identically. Refuses a retrace that is not identical."""
    if not result.identical:
        raise RetraceError(f"{run} does not retrace {other} ({result.text()}): nothing recorded")
    new, old = version_of(run), version_of(other)
    if new == old:
        raise RetraceError(f"{run} and {other} are both of code version {new}: a retrace compares two versions")
    data = retraced(sweep)
    entry = data.setdefault(old, {"by": new, "runs": []})
    if entry["by"] != new:
        raise RetraceError(f"{Path(sweep) / RECORD} has {old} retraced by {entry['by']}, not {new}")
    pair = [_name(other), _name(run)]
    if pair not in entry["runs"]:
        entry["runs"].append(pair)
        entry["runs"].sort()
    path = Path(sweep) / RECORD
    path.write_text(json.dumps(data, indent=1, sort_keys=True) + "\n")
    return path


def retraced_all(sweeps: list[Path]) -> dict[str, dict]:
    """:func:`retraced` of several sweep directories in one mapping (a later directory's entry
    for a version wins), each entry with ``"where"``: the file it came from."""
    out: dict[str, dict] = {}
    for d in sweeps:
        for v, entry in retraced(d).items():
            out[v] = {**entry, "where": Path(d) / RECORD}
    return out


def versions_text(rows: list[dict], sweeps: list[Path]) -> str:
    """The code versions that trained the runs, with the count of each; an older version that
    a run of another retraced identically (the sweep's ``retraced.json``) is named with the
    version that retraced it and the runs that show it."""
    count: dict[str, int] = defaultdict(int)
    for r in rows:
        count[str(r["code_version"])] += 1
    record = retraced_all(sweeps)
    parts = []
    for v in sorted(count, key=lambda v: (v in record, v)):
        text = f"`{v}` ({count[v]} runs)"
        if v in record:
            pairs = record[v]["runs"]
            shown = (f"`{pairs[0][1]}` against `{pairs[0][0]}`" + (f" and {len(pairs) - 1} more pairs" if len(pairs) > 1 else "")
                     + f", listed in `{record[v]['where']}`")
            text += (f", whose training code `{record[v]['by']}` retraced with identical metrics row "
                     f"for row and the same final evaluation ({shown})")
        parts.append(text)
    return ("Runs trained by code version " + (parts[0] if len(parts) == 1 else
            ", ".join(parts[:-1]) + " and " + parts[-1]) + ".")
