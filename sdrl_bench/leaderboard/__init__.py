"""Leaderboard: submission validation and rendering (the data lives in the top-level folder)."""

from .render import render, stale_tables, write_tables
from .submit import SubmissionError, submit

__all__ = ["SubmissionError", "render", "stale_tables", "submit", "write_tables"]
