"""A progress bar on stderr for long CLI work (suppressed with --quiet or when stderr is not a terminal)."""

from __future__ import annotations

import sys
import time

__all__ = ["ProgressBar"]


class ProgressBar:
    """Callable ``bar(done, total, message)`` drawing one line on stderr.

    Parameters
    ----------
    enabled : bool
        Draw at all; default: only when stderr is a terminal.
    """

    def __init__(self, enabled: bool | None = None, width: int = 30):
        self.enabled = sys.stderr.isatty() if enabled is None else enabled
        self.width = width
        self.t0 = time.perf_counter()
        self._last = 0.0

    def __call__(self, done: int, total: int, message: str = "") -> None:
        if not self.enabled:
            return
        now = time.perf_counter()
        if done < total and now - self._last < 0.1:
            return
        self._last = now
        frac = 0.0 if total <= 0 else min(done / total, 1.0)
        fill = int(round(frac * self.width))
        elapsed = now - self.t0
        eta = elapsed / frac - elapsed if frac > 0 else float("nan")
        bar = "#" * fill + "-" * (self.width - fill)
        sys.stderr.write(f"\r[{bar}] {done}/{total} {frac:5.1%} {elapsed:6.1f}s eta {eta:5.0f}s {message[:30]:<30}")
        if done >= total:
            sys.stderr.write("\n")
        sys.stderr.flush()
