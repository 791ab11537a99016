"""The plain-text table formats shared by ``sdrl-bench score`` and the leaderboard: Markdown
pipe tables, CSV and rich's boxed text. Callers build the header and the cells (strings); the
framing around them (titles, notes) stays theirs."""

from __future__ import annotations

import csv
import io
from collections.abc import Iterable, Sequence
from typing import Literal

Cells = Sequence[str]


def markdown_table(header: Cells, rows: Iterable[Cells]) -> list[str]:
    """A GitHub pipe table, one string per line."""
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return lines


def csv_text(header: Cells, rows: Iterable[Cells]) -> str:
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(header)
    writer.writerows(rows)
    return out.getvalue()


def rich_text(
    tables: Iterable[tuple[str, Cells, Iterable[Cells]]],
    *,
    width: int,
    justify: Literal["left", "right"] = "left",
    first_column_justify: Literal["left", "right"] = "left",
    empty: str | None = None,
) -> str:
    """``(title, header, rows)`` tables as rich's boxed text (what a terminal shows), ``width``
    characters wide; ``empty`` is printed when there is no table."""
    from rich.console import Console
    from rich.table import Table

    console = Console(record=True, width=width, file=io.StringIO())
    printed = False
    for title, header, rows in tables:
        table = Table(title=title, title_justify="left")
        for i, name in enumerate(header):
            table.add_column(name, justify=first_column_justify if i == 0 else justify)
        for row in rows:
            table.add_row(*row)
        console.print(table)
        printed = True
    if not printed and empty is not None:
        console.print(empty)
    return console.export_text()
