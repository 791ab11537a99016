"""The CLI's rich console, wide enough for the cost tables when output is piped, and the one
way commands print titled tables in their ``--format`` (table, markdown, csv)."""

import shutil
from collections.abc import Sequence

from rich.console import Console

console = Console(width=shutil.get_terminal_size((160, 40)).columns)


def counted(n: int, noun: str) -> str:
    """``1 episode``, ``3 episodes``: a count and its noun, singular for one."""
    return f"{n} {noun}" if n == 1 else f"{n} {noun}s"


Table = tuple[str, Sequence[str], Sequence[Sequence[str]]]
"""(title, header, rows) of one table."""


def print_tables(tables: Sequence[Table], fmt: str, markdown_titles: bool = True) -> None:
    """``tables`` as a rich table (``table``), GitHub markdown (titles as paragraphs unless
    ``markdown_titles`` is False) or CSV (no titles; one header per table)."""
    from sdrl_bench.scoring.formats import csv_text, markdown_table, rich_text

    if fmt == "markdown":
        for index, (title, header, rows) in enumerate(tables):
            gap = [""] if index else []  # a blank line ends the table before
            head = [title, ""] if markdown_titles else []
            print("\n".join([*gap, *head, *markdown_table(header, rows)]))
    elif fmt == "csv":
        for _, header, rows in tables:
            print(csv_text(header, rows), end="")
    else:
        console.print(rich_text(tables, width=140), end="", soft_wrap=True)
