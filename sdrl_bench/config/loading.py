"""Strict loading of the package's YAML documents (task specs, protocols, baselines, sweeps).

Every document is a strict pydantic model: an unknown key, a missing key or a wrong type is a
``SpecError`` whose message names the file and the field. Dotted-key overrides (``--set``) go
through the same validation.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, TypeVar

import yaml
from pydantic import BaseModel, ValidationError

M = TypeVar("M", bound=BaseModel)


class SpecError(ValueError):
    """A task spec (or an override of it) is invalid; the message names the file and field."""


def format_errors(source: str, err: ValidationError, what: str = "task spec") -> str:
    lines = [f"invalid {what} {source}:"]
    for e in err.errors():
        field = ".".join(str(p) for p in e["loc"]) or "<root>"
        lines.append(f"  field '{field}': {e['msg']}")
    return "\n".join(lines)


def read_yaml(path: Path, what: str = "task spec") -> Any:
    try:
        return yaml.safe_load(path.read_text())
    except yaml.YAMLError as err:
        raise SpecError(f"invalid {what} {path}: not valid YAML ({err})") from None
    except OSError as err:
        raise SpecError(f"cannot read {what} {path}: {err}") from None


def load_strict(path: Path, model: type[M], what: str) -> M:
    """Load a YAML file into a strict pydantic model; errors name the file and the field."""
    data = read_yaml(path, what)
    if not isinstance(data, dict):
        raise SpecError(f"invalid {what} {path}: top level must be a mapping")
    try:
        return model.model_validate(lists_to_tuples(data))
    except ValidationError as err:
        raise SpecError(format_errors(str(path), err, what)) from None


def apply_overrides(
    model: M, overrides: dict[str, Any], what: str, open_mappings: tuple[str, ...] = ()
) -> M:
    """A copy of ``model`` with dotted-key overrides; an unknown key is an error, except
    directly inside the free-form mappings named in ``open_mappings`` (hyperparameters)."""
    data = model.model_dump(mode="python")
    for dotted, value in overrides.items():
        node = data
        parts = dotted.split(".")
        for part in parts[:-1]:
            if not isinstance(node, dict) or part not in node:
                raise SpecError(f"unknown {what} override '{dotted}' (no field '{part}')")
            node = node[part]
        is_open = ".".join(parts[:-1]) in open_mappings
        if not isinstance(node, dict) or (parts[-1] not in node and not is_open):
            raise SpecError(f"unknown {what} override '{dotted}' (no field '{parts[-1]}')")
        node[parts[-1]] = value
    try:
        return type(model).model_validate(lists_to_tuples(data))
    except ValidationError as err:
        raise SpecError(format_errors(f"(with overrides {sorted(overrides)})", err, what)) from None


def deep_merge(base: dict[str, Any], update: dict[str, Any]) -> dict[str, Any]:
    merged = dict(base)
    for key, value in update.items():
        if isinstance(value, dict) and isinstance(merged.get(key), dict):
            merged[key] = deep_merge(merged[key], value)
        else:
            merged[key] = value
    return merged


def lists_to_tuples(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: lists_to_tuples(v) for k, v in value.items()}
    if isinstance(value, list):
        return tuple(lists_to_tuples(v) for v in value)
    return value
