"""Leaderboard: submission validation and rendering (the data lives in the top-level folder)."""

from .render import board_frame, render, stale_tables, write_tables
from .submit import SubmissionError, submit

__all__ = ["SubmissionError", "board_frame", "render", "stale_tables", "submit", "write_tables"]
