"""The ``sdrl-bench`` command (top layer): one thin module per command group."""

from .main import main

__all__ = ["main"]
