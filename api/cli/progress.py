"""Progress of long CLI work on stderr, drawn by tqdm; only on a terminal, never with ``--quiet``."""

from __future__ import annotations

import sys
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

__all__ = ["ProgressBar", "progress_bar"]


class ProgressBar:
    """Callable ``bar(done, total, message)`` (the runners' progress contract) on a tqdm bar.

    Parameters
    ----------
    enabled : bool, optional
        Draw at all; default: only when stderr is a terminal.
    desc : str, optional
        Label in front of the bar.
    """

    def __init__(self, enabled: bool | None = None, desc: str | None = None):
        self.enabled = sys.stderr.isatty() if enabled is None else bool(enabled)
        self.desc = desc
        self._bar: Any = None

    def __call__(self, done: int, total: int, message: str = "") -> None:
        if not self.enabled:
            return
        if self._bar is None:
            from tqdm import tqdm  # only when a bar is drawn: keeps the CLI's start fast

            self._bar = tqdm(total=total, desc=self.desc, file=sys.stderr, unit="eval", dynamic_ncols=True,
                             leave=True)
        bar = self._bar
        if total != bar.total:
            bar.total = total
        bar.set_postfix_str(str(message)[:30], refresh=False)
        bar.update(max(0, int(done) - bar.n))  # tqdm limits the redraw rate
        if done >= total:
            self.close()

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
            self._bar = None


@contextmanager
def progress_bar(label: str, total: int = 0, quiet: bool = False) -> Iterator[ProgressBar | None]:
    """A :class:`ProgressBar` for one piece of work, closed afterwards; ``None`` when not drawn."""
    bar = ProgressBar(False if quiet else None, desc=label)
    try:
        yield bar if bar.enabled else None
    finally:
        bar.close()
