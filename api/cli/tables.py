"""Console tables of the command line, drawn by rich (a maintained library)."""

from __future__ import annotations

import io
from typing import Sequence

__all__ = ["render"]


def render(header: Sequence[str], rows: Sequence[Sequence[str]], right: Sequence[int] = ()) -> str:
    """A plain-text table: columns two spaces apart, numbers right-aligned where asked.

    Parameters
    ----------
    header : sequence of str
    rows : sequence of sequences of str
    right : sequence of int
        Indices of the columns to right-align (numbers).

    Returns
    -------
    str
        The table without trailing spaces, no colour codes (safe for files and pipes).
    """
    from rich.console import Console
    from rich.table import Table

    table = Table(box=None, pad_edge=False, show_edge=False, header_style="")
    for i, name in enumerate(header):
        table.add_column(name, justify="right" if i in right else "left", no_wrap=True)
    for r in rows:
        table.add_row(*[str(c) for c in r])
    buf = io.StringIO()
    Console(file=buf, width=10_000, color_system=None, highlight=False, soft_wrap=True).print(table)
    return "\n".join(line.rstrip() for line in buf.getvalue().splitlines())
