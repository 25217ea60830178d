"""A progress bar for long integrations (`eomgen simulate`, `eomgen check`), drawn on a
terminal's stderr only."""

from __future__ import annotations

import sys
import time


class Progress:
    """A one-line progress bar on a terminal's stderr, shown once a run has taken more than
    DELAY seconds and redrawn at most every STEP seconds; nothing when stderr is not a terminal."""

    DELAY, STEP, WIDTH = 1.0, 0.1, 30

    def __init__(self, label: str, t_end: float) -> None:
        self.label, self.t_end = label, t_end
        self.start = self.last = time.monotonic()
        self.drawn = False
        self.enabled = sys.stderr.isatty()

    def __call__(self, t: float) -> None:
        now = time.monotonic()
        if not self.enabled or now - self.start < self.DELAY or now - self.last < self.STEP:
            return
        self.last = now
        done = min(max(t / self.t_end, 0.0), 1.0)
        bar = "#" * round(done * self.WIDTH)
        sys.stderr.write(
            f"\r{self.label}: t = {t:.4g} of {self.t_end:g} s [{bar:<{self.WIDTH}}] {done:4.0%}"
        )
        sys.stderr.flush()
        self.drawn = True

    def close(self) -> None:
        if self.drawn:
            sys.stderr.write("\r\033[K")
            sys.stderr.flush()
