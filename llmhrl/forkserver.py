"""Worker processes started from a fork server: a process that has imported the modules the
workers need (torch, TensorDict, TorchRL: about 4 s of CPU per process) once, and forks each
worker from that state instead of starting a fresh interpreter for it, as ``spawn`` does.

The server runs no torch op and holds no threads, so a fork of it is safe, unlike a fork of a
process that has trained. It lives as long as the process that started it, so later workers of
that process (the next run of a sweep's worker) fork from it too. Its children inherit the
environment of the server's start, so each worker is handed the environment of now
(:func:`adopt`). ``spawn`` where there is no fork server (Windows)."""

from __future__ import annotations

import multiprocessing as mp
import os


def context(preload: list[str]):
    """A multiprocessing context whose server imports ``preload`` (module names) when it
    starts; a module that fails to import there is imported by the worker instead."""
    if "forkserver" not in mp.get_all_start_methods():
        return mp.get_context("spawn")
    ctx = mp.get_context("forkserver")
    ctx.set_forkserver_preload(list(preload))
    return ctx


def adopt(environ: dict | None) -> None:
    """In a worker: the environment its starter had when it started the worker."""
    if environ is not None:
        os.environ.clear()
        os.environ.update(environ)
