"""Task kinds and the registry of task specs."""

from .registry import TASK_KINDS, all_specs, register_all, resolve

__all__ = ["TASK_KINDS", "all_specs", "register_all", "resolve"]
