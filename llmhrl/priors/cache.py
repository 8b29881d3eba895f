"""A disk cache of LLM responses, shared by every run and every process on a machine.

Backed by ``diskcache`` (SQLite in WAL mode): several processes may read and write at once
without losing entries, a process killed mid-write leaves the database consistent (each write
is one transaction), and the size is bounded (least recently stored entries go first).

An entry is one request: its key hashes everything that changes an answer (provider, model,
decoding parameters, prompt template version and the full prompt); its value keeps the prompt,
that identity and the response (text, first-token log-probabilities, token counts, cost), so
the cache can be exported to a JSONL file that the ``replay`` prior reads.
"""

from __future__ import annotations

import contextlib
import gzip
import hashlib
import json
import os
import sqlite3
from collections.abc import Iterator
from pathlib import Path

import diskcache

from llmhrl.errors import UserError

ENV_VAR = "LLMHRL_CACHE_DIR"


def default_dir(configured: str | None = None) -> Path:
    """``LLMHRL_CACHE_DIR``, else ``prior.cache_dir``, else the user's cache directory."""
    if os.environ.get(ENV_VAR):
        return Path(os.environ[ENV_VAR]).expanduser()
    if configured:
        return Path(configured).expanduser()
    import platformdirs

    return Path(platformdirs.user_cache_dir("llmhrl")) / "prior"


def request_key(identity: dict, prompt: str) -> str:
    """The cache key of one request: identity (provider, model, params, template) + prompt."""
    blob = json.dumps({"identity": identity, "prompt": prompt}, sort_keys=True)
    return hashlib.sha256(blob.encode()).hexdigest()


class CacheError(UserError, RuntimeError):
    """The cache directory cannot be used; the message says how to recover."""


class ResponseCache:
    """diskcache-backed store of request records, one per key."""

    def __init__(self, directory: str | Path, size_limit_gb: float = 2.0):
        self.directory = Path(directory)
        try:
            self.directory.mkdir(parents=True, exist_ok=True)
            self._cache = diskcache.Cache(str(self.directory), size_limit=int(size_limit_gb * 2**30),
                                          timeout=60)
            len(self._cache)  # reads the database: a corrupt file fails here, not mid-run
        except (sqlite3.DatabaseError, OSError) as e:
            raise CacheError(
                f"the prior cache at {self.directory} is unreadable ({e}). Move it away (or set "
                f"{ENV_VAR} / prior.cache_dir to a fresh directory) and rerun; answers exported "
                f"with `llmhrl prior export` can be re-imported with `llmhrl prior import`."
            ) from e

    def get(self, key: str) -> dict | None:
        return self._cache.get(key)

    def set(self, key: str, record: dict) -> None:
        self._cache.set(key, record)

    def __contains__(self, key: str) -> bool:
        return key in self._cache

    def __len__(self) -> int:
        return len(self._cache)

    @contextlib.contextmanager
    def lock(self, key: str, expire: float = 300.0):
        """Cross-process lock on one key, so concurrent runs send each request once. It expires
        after ``expire`` seconds, so a killed holder never blocks the others for long."""
        lock = diskcache.Lock(self._cache, f"lock:{key}", expire=expire)
        lock.acquire()
        try:
            yield
        finally:
            lock.release()

    def records(self) -> Iterator[dict]:
        for key in list(self._cache.iterkeys()):
            if isinstance(key, str) and key.startswith("lock:"):
                continue
            rec = self._cache.get(key)
            if isinstance(rec, dict) and "prompt" in rec:
                yield rec

    def identities(self) -> dict[tuple, int]:
        """How many records of each (provider, model) the cache holds."""
        out: dict[tuple, int] = {}
        for rec in self.records():
            ident = rec.get("identity", {})
            key = (ident.get("provider"), ident.get("model"))
            out[key] = out.get(key, 0) + 1
        return out

    def export(self, path: str | Path, provider: str | None = None, model: str | None = None,
               merge: bool = False) -> int:
        """Write every record (of ``provider`` and ``model`` only, where given) as one JSON line,
        gzipped where ``path`` ends in ``.gz``; ``merge`` keeps the records already in ``path``.
        Returns how many the file holds.

        Where ``path`` is a directory of shards (as the answers shipped with llmhrl are), only
        the records that none of its files holds are written, as its next shard
        (``answers-NN.jsonl.gz``; none when nothing is new): a repository that ships answers
        then grows by the new ones, not by a rewritten file. Returns how many were new."""
        chosen = [rec for rec in self.records() if _matches(rec, provider, model)]
        if Path(path).is_dir():
            have = {r["key"] for r in read_records(path)}
            new = {rec["key"]: rec for rec in chosen if rec["key"] not in have}
            if new:
                write_records(next_shard(path), new.values())
            return len(new)
        recs = {r["key"]: r for r in read_records(path)} if merge and Path(path).exists() else {}
        recs.update((rec["key"], rec) for rec in chosen)
        write_records(path, recs.values())
        return len(recs)

    def import_(self, path: str | Path) -> int:
        """Add the records of an exported file, or of every file of a directory of them (existing
        keys are kept); returns how many new."""
        n = 0
        for rec in read_records(path):
            if rec["key"] not in self._cache:
                self._cache.set(rec["key"], rec)
                n += 1
        return n

    def close(self) -> None:
        self._cache.close()


def _matches(rec: dict, provider: str | None, model: str | None) -> bool:
    ident = rec.get("identity", {})
    return (provider is None or ident.get("provider") == provider) and (model is None or ident.get("model") == model)


SHARD = "answers-{:02d}.jsonl.gz"


def shard_files(path: str | Path) -> list[Path]:
    """The record files of ``path``: itself, or a directory's ``*.jsonl`` / ``*.jsonl.gz`` in name order."""
    path = Path(path)
    if not path.is_dir():
        return [path]
    return sorted(p for p in path.iterdir() if p.name.endswith((".jsonl", ".jsonl.gz")))


def next_shard(path: str | Path) -> Path:
    """The first free ``answers-NN.jsonl.gz`` name in directory ``path``."""
    n = 1
    while (Path(path) / SHARD.format(n)).exists():
        n += 1
    return Path(path) / SHARD.format(n)


def _open(path: Path, mode: str):
    return gzip.open(path, mode + "t", encoding="utf-8") if path.suffix == ".gz" else path.open(mode)


def write_records(path: str | Path, records) -> None:
    """Records as sorted JSON lines (gzip where ``path`` ends in ``.gz``), written atomically."""
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp" + path.suffix)
    with _open(tmp, "w") as f:
        for rec in sorted(records, key=lambda r: r["key"]):
            f.write(json.dumps(rec, sort_keys=True) + "\n")
    tmp.replace(path)


def read_records(path: str | Path) -> Iterator[dict]:
    """Records of an exported JSONL file (or .jsonl.gz), or of every such file of a directory
    (:func:`shard_files`, as the answers shipped with llmhrl are kept); a malformed line fails
    with its file and line number."""
    for f in shard_files(path):
        yield from _read_file(f)


def _read_file(path: Path) -> Iterator[dict]:
    if not path.exists():
        raise FileNotFoundError(f"replay file {path} does not exist; write one with `llmhrl prior export`")
    i = 0
    try:
        with _open(path, "r") as f:
            for i, line in enumerate(f, 1):
                if not line.strip():
                    continue
                try:
                    rec = json.loads(line)
                    rec["key"], rec["prompt"], rec["identity"], rec["response"]
                except (json.JSONDecodeError, KeyError, TypeError) as e:
                    raise CacheError(f"{path}:{i} is not a prior record ({e}); the file is corrupt or "
                                     f"not written by `llmhrl prior export`") from e
                yield rec
    except (EOFError, OSError, UnicodeDecodeError) as e:  # a truncated or non-gzip .gz file
        raise CacheError(f"{path} is unreadable after line {i} ({e}); the file is corrupt or not "
                         f"written by `llmhrl prior export`") from e
