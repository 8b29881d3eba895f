"""Progress of long runs: a tqdm bar on a terminal, plain lines everywhere else.

A bar redraws several times a second; written into a file (a sweep job's log, Slurm's output,
CI) that is thousands of carriage-return frames per run. Where the stream is not a terminal,
:class:`Progress` prints one plain line when another ``every_frac`` of the total is done or
``every_s`` seconds have passed since the last line, whichever comes first, and a last line at
the end: a 150k-step run writes about 20-40 lines. A fraction's line waits until ``min_every_s``
seconds have passed since the last line, so a run of a few seconds (a tiny test sweep's job) writes
a line or two and its last one, not twenty within a second. ``log`` (a callable) receives those plain
lines too, whether or not anything is shown: a run's ``train.log`` gets them under a bar and with
``train.progress=false``.

A plain line's eta is the work left at the rate of the last ``eta_window_s`` seconds (10 minutes by
default; since the start where that is shorter), not the run's average: a run whose pace
changes (a language-model prior that starts asking once the shipped answers run out, at a tenth
of the earlier pace) shows when it will end at the pace it has now.
"""

from __future__ import annotations

import sys
import time
from collections import deque
from collections.abc import Iterable, Iterator

from llmhrl.timefmt import duration as _dur


class Progress:
    """Counts towards ``total``; ``update_to(n, **postfix)`` after each unit of work.

    ``enabled=False`` shows nothing (``log`` still gets the plain lines); ``bar=None`` (the default) picks the tqdm bar when the
    stream is a terminal and plain lines otherwise."""

    def __init__(self, total: int, initial: int = 0, unit: str = "step", desc: str = "",
                 enabled: bool = True, bar: bool | None = None, every_frac: float = 0.05,
                 every_s: float = 30.0, stream=None, log=None, eta_window_s: float = 600.0,
                 min_every_s: float = 2.0):
        self.total, self.n, self.unit, self.desc = int(total), int(initial), unit, desc
        self.stream = stream if stream is not None else sys.stderr
        self.enabled, self.log = bool(enabled), log
        self.every_frac, self.every_s = float(every_frac), float(every_s)
        self.min_every_s = float(min_every_s)
        self.postfix: dict = {}
        self._tqdm = None
        self._closed = False
        self._t0 = self._last_t = time.monotonic()
        self._last_n = self.n
        self.eta_window_s = float(eta_window_s)
        self._recent: deque[tuple[float, int]] = deque([(self._t0, self.n)])  # (time, n), the eta's window
        if not self.enabled:
            return
        if bar is None:
            bar = bool(getattr(self.stream, "isatty", lambda: False)())
        if bar:
            from tqdm import tqdm

            self._tqdm = tqdm(total=self.total, initial=min(self.n, self.total), unit=unit, desc=desc,
                              dynamic_ncols=True, file=self.stream)

    def update_to(self, n: int, **postfix) -> None:
        """The work done is now ``n`` units; ``postfix`` (success=..., sps=...) is shown beside it."""
        n = min(int(n), self.total)
        self.postfix = postfix
        if self._tqdm is not None:
            self._tqdm.update(n - self._tqdm.n)
            if postfix:
                self._tqdm.set_postfix(**postfix)
        self.n = n
        if not self._plain and self.log is None:
            return
        now = time.monotonic()
        self._recent.append((now, n))
        while len(self._recent) > 2 and now - self._recent[1][0] >= self.eta_window_s:
            self._recent.popleft()  # the oldest kept sample is the last one at least a window back
        step = max(1, int(self.total * self.every_frac))
        since = now - self._last_t
        if (n // step > self._last_n // step and since >= self.min_every_s) or since >= self.every_s:
            self._line(now)

    def _line(self, now: float) -> None:
        pct = 100.0 * self.n / self.total if self.total else 100.0
        elapsed = now - self._t0
        t_old, n_old = self._recent[0]
        rate = (self.n - n_old) / (now - t_old) if now > t_old else 0.0
        eta = (self.total - self.n) / rate if rate > 0 else None
        extra = "".join(f", {k} {v}" for k, v in self.postfix.items())
        eta_s = f", eta {_dur(eta)}" if eta is not None and self.n < self.total else ""
        line = (f"{self.desc}: {self.n}/{self.total} {self.unit}s ({pct:.0f}%){extra}, "
                f"elapsed {_dur(elapsed)}{eta_s}")
        if self._plain:
            print(line, file=self.stream, flush=True)
        if self.log is not None:
            self.log(line)
        self._last_t, self._last_n = now, self.n

    @property
    def _plain(self) -> bool:
        return self.enabled and self._tqdm is None

    def close(self) -> None:
        if self._closed:
            return
        self._closed = True
        if self._tqdm is not None:
            self._tqdm.close()
        if (self._plain or self.log is not None) and self.n != self._last_n:
            self._line(time.monotonic())


def track(iterable: Iterable, total: int, desc: str = "", unit: str = "item", enabled: bool = True,
          initial: int = 0, log=None) -> Iterator:
    """Iterate with a :class:`Progress` counting one unit per item."""
    p = Progress(total, initial=initial, unit=unit, desc=desc, enabled=enabled, log=log)
    n = initial
    try:
        for item in iterable:
            yield item
            n += 1
            p.update_to(n)
    finally:
        p.close()

