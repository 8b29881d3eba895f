"""The machine's share of a run: torch threads per process (``train.torch_threads``), a warning
when they would share busy cores, and glibc's malloc kept from returning freed blocks."""

from __future__ import annotations

import os
import time

from llmhrl.errors import UserError


class ThreadsError(UserError, ValueError):
    """``train.torch_threads`` that cannot be."""


def threads(setting, learner_cfg=None) -> int:
    """``train.torch_threads``: a number, or ``auto`` = this process's share of the cores.

    ``auto`` gives a lone run every core it may use (its CPU affinity, which Slurm sets to the
    job's allocation) and a job of a local joblib sweep ``cores // n_jobs``; under another
    launcher, ``SLURM_CPUS_PER_TASK`` or ``OMP_NUM_THREADS`` (Ray sets it to the task's CPUs),
    else one. The
    resolved number is written to the run's config.yaml: results are reproducible for a given
    thread count, and the float reductions of several threads differ in the last bits from one.
    """
    if str(setting) != "auto":
        n = int(setting)
        if n < 1:
            raise ThreadsError(f"train.torch_threads must be >= 1 or auto, got {setting}")
        return n
    n = _auto_threads()
    if learner_cfg is not None and learner_cfg.get("name") == "impala":
        # the IMPALA learner leaves a core to each actor process (one thread each): idle torch
        # threads spin and would take the actors' time
        n = max(1, n - int(learner_cfg.num_actors))
    return n


def _cores() -> int:
    """The cores this process may use (its CPU affinity, which Slurm sets to the job's allocation)."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)


def busy_cores(interval: float = 0.2) -> float | None:
    """How many cores other processes keep busy now: the machine's CPU time over ``interval``
    seconds (``/proc/stat``), less this process's own; the one-minute load average where there is
    no ``/proc/stat`` (it lags: just after other work ended it still reads it); None if neither."""
    def times():
        with open("/proc/stat") as f:
            v = [int(x) for x in f.readline().split()[1:9]]
        return sum(v), v[3] + v[4]  # all, idle + iowait

    try:
        (t0, i0), own0 = times(), time.process_time()
        time.sleep(interval)
        (t1, i1), own1 = times(), time.process_time()
    except (OSError, ValueError, IndexError):
        try:
            return os.getloadavg()[0]
        except (OSError, AttributeError):
            return None
    if t1 <= t0:
        return 0.0
    busy = (t1 - t0 - (i1 - i0)) / (t1 - t0) * (os.cpu_count() or 1)
    return max(0.0, busy - (own1 - own0) / interval)


def crowded(threads: int, cores: int | None = None, busy: float | None = None,
            machine: int | None = None) -> str | None:
    """A warning when this run's torch threads would share their cores with other work, else None.

    Idle torch (OpenMP) threads spin while they wait for each other; on a machine whose cores
    other processes already use, a run of several threads then runs several times slower than
    one of one thread (measured: UnlockReach, 30k steps, 2 cores, two other jobs running: 98 s
    with 2 threads, 26 s with 1; idle: 15 s and 18 s). ``busy``: the cores others use
    (:func:`busy_cores`), counted over the whole machine, so where this process may use only some
    of its cores (``cores`` < ``machine``: Slurm, a container's CPU set) nothing is said."""
    if threads <= 1:
        return None
    cores = cores or _cores()
    if (machine or os.cpu_count() or cores) > cores:
        return None
    busy = busy_cores() if busy is None else busy
    if busy is None or busy + threads <= cores + 0.8:  # less than about a core of others' work
        return None
    return (f"{threads} torch threads on {cores} cores of which other processes keep {busy:.1f} busy: "
            f"waiting threads spin and can slow this run several times over; "
            f"train.torch_threads={max(1, int(cores - busy + 0.5))} avoids that (another thread "
            f"count sums floats in another order, so metrics differ in the last bits)")


def _auto_threads() -> int:
    cores = _cores()
    try:
        from hydra.core.hydra_config import HydraConfig
        from hydra.types import RunMode

        hc = HydraConfig.get()
        if hc.mode == RunMode.MULTIRUN:
            jobs = hc.launcher.get("n_jobs")
            if jobs is not None:  # joblib: n_jobs <= 0 means one job per core
                jobs = int(jobs) if int(jobs) > 0 else cores
                return max(1, cores // jobs)
            env = os.environ.get("SLURM_CPUS_PER_TASK") or os.environ.get("OMP_NUM_THREADS") or 1
            return max(1, int(env))
    except ValueError:  # not under Hydra
        pass
    return max(1, min(cores, 8))


def set_threads(n: int) -> None:
    import torch

    torch.set_num_threads(int(n))
    os.environ.setdefault("OMP_NUM_THREADS", str(n))
    keep_freed_memory()


def keep_freed_memory(limit: int = 1 << 30) -> bool:
    """Let glibc's malloc reuse freed blocks of up to ``limit`` bytes instead of returning them to
    the system (``mallopt`` M_MMAP_THRESHOLD and M_TRIM_THRESHOLD).

    Every minibatch allocates and frees the same few-MB tensors; by default each is a fresh
    ``mmap`` whose pages fault in again. On a 100k-step KeyCorridor v1 run (2-core CPU, under
    cProfile, so a relative number) the PPO update took 29.5 s with it against 36.6 s without.
    The process keeps its peak heap instead of shrinking after it. A no-op where the C library
    is not glibc; returns whether it applied."""
    import ctypes
    import ctypes.util

    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6")
        mallopt = libc.mallopt
    except (OSError, AttributeError):
        return False
    m_trim_threshold, m_mmap_threshold = -1, -3
    return bool(mallopt(m_mmap_threshold, limit)) and bool(mallopt(m_trim_threshold, limit))

