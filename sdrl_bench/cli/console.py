"""The CLI's rich console, wide enough for the cost tables when output is piped."""

import shutil

from rich.console import Console

console = Console(width=shutil.get_terminal_size((160, 40)).columns)
