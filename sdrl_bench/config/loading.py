"""Strict loading of the package's YAML documents (task specs, protocols, baselines, sweeps).

Every document is a strict pydantic model: an unknown key, a missing key, a wrong type or a key
given twice (which plain YAML resolves silently, the last one winning) is a ``SpecError`` whose
message names the file and the field. Dotted-key overrides (``--set``) go
through the same validation.
"""

from __future__ import annotations

from collections.abc import Callable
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


class _UniqueKeyLoader(yaml.SafeLoader):
    """``yaml.SafeLoader`` that refuses a mapping with the same key twice."""

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict[Any, Any]:
        seen: set[Any] = set()
        for key_node, _ in node.value:
            if key_node.tag == "tag:yaml.org,2002:merge":
                continue  # ``<<: *anchor``: its keys may be overridden, as YAML merges them
            key = self.construct_object(key_node, deep=deep)
            if not isinstance(key, str | int | float | bool):
                continue  # an unhashable key is the SafeLoader's own error, below
            if key in seen:
                raise yaml.constructor.ConstructorError(
                    None, None, f"key {key!r} given twice", key_node.start_mark
                )
            seen.add(key)
        return super().construct_mapping(node, deep=deep)


def read_yaml(path: Path, what: str = "task spec") -> Any:
    try:
        return yaml.load(path.read_text(), Loader=_UniqueKeyLoader)  # a SafeLoader
    except yaml.YAMLError as err:
        raise SpecError(f"invalid {what} {path}: not valid YAML ({_one_line(err)})") from None
    except OSError as err:
        raise SpecError(f"cannot read {what} {path}: {err}") from None


def _one_line(err: yaml.YAMLError) -> str:
    """The parser's problem and where it is, without the multi-line excerpt it prints."""
    mark = getattr(err, "problem_mark", None)
    problem = getattr(err, "problem", None)
    if problem is None or mark is None:
        return " ".join(str(err).split())
    return f"{problem} at line {mark.line + 1}, column {mark.column + 1}"


def resolve_base(
    path: Path,
    data: Any,
    locate: Callable[[Path, str], Path],
    what: str,
    seen: tuple[Path, ...] = (),
) -> Any:
    """A variant names ``base: <name>`` and lists only what differs from that document:
    mappings merge deeply, anything else it gives replaces the base's value. ``locate(path,
    name)`` finds the base's file (and raises ``SpecError`` for an unknown name). Validation
    (and a task's hash) apply to the merged result, so a variant is as strict and as
    versioned as a standalone document."""
    if not isinstance(data, dict) or "base" not in data:
        return data
    base_name = data["base"]
    if not isinstance(base_name, str):
        raise SpecError(f"invalid {what} {path}: field 'base' must be the name of a {what}")
    base_path = locate(path, base_name)
    if base_path in (*seen, path):
        raise SpecError(f"invalid {what} {path}: 'base' chain loops through {base_path}")
    base = resolve_base(base_path, read_yaml(base_path, what), locate, what, (*seen, path))
    if not isinstance(base, dict):
        raise SpecError(f"invalid {what} {base_path}: top level must be a mapping")
    return deep_merge(base, {k: v for k, v in data.items() if k != "base"})


def load_strict(
    path: Path,
    model: type[M],
    what: str,
    locate_base: Callable[[Path, str], Path] | None = None,
) -> M:
    """Load a YAML file into a strict pydantic model; errors name the file and the field.
    With ``locate_base`` the file may be a variant of another (``resolve_base``)."""
    data = read_yaml(path, what)
    if locate_base is not None:
        data = resolve_base(path, data, locate_base, what)
    if not isinstance(data, dict):
        raise SpecError(f"invalid {what} {path}: top level must be a mapping")
    try:
        return model.model_validate(lists_to_tuples(data))
    except ValidationError as err:
        raise SpecError(format_errors(str(path), err, what)) from None


def apply_overrides(
    model: M, overrides: dict[str, Any], what: str, open_mappings: tuple[str, ...] = ()
) -> M:
    """A copy of ``model`` with dotted-key overrides; an unknown key is an error naming the
    valid ones, except directly inside the free-form mappings named in ``open_mappings``
    (hyperparameters), where a value must keep the kind (number, text, list, mapping) of the
    one it replaces."""
    data = model.model_dump(mode="python")
    for dotted, value in overrides.items():
        node = data
        parts = dotted.split(".")
        for depth, part in enumerate(parts[:-1]):
            if not isinstance(node, dict) or part not in node:
                raise SpecError(_unknown(what, dotted, part, node, parts[:depth]))
            node = node[part]
        is_open = ".".join(parts[:-1]) in open_mappings
        if not isinstance(node, dict) or (parts[-1] not in node and not is_open):
            raise SpecError(_unknown(what, dotted, parts[-1], node, parts[:-1]))
        if is_open and parts[-1] in node:
            _same_kind(what, dotted, node[parts[-1]], value)
        node[parts[-1]] = value
    try:
        return type(model).model_validate(lists_to_tuples(data))
    except ValidationError as err:
        raise SpecError(format_errors(f"(with overrides {sorted(overrides)})", err, what)) from None


def _unknown(what: str, dotted: str, part: str, node: Any, parents: list[str]) -> str:
    where = ".".join(parents)
    if not isinstance(node, dict):
        return f"unknown {what} override '{dotted}': '{where}' has no fields"
    valid = ", ".join(sorted(str(k) for k in node))
    return f"unknown {what} override '{dotted}' (no field '{part}'); valid fields: {valid}"


def _kind(value: Any) -> str:
    if isinstance(value, bool):
        return "true or false"
    if isinstance(value, int | float):
        return "a number"
    if isinstance(value, str):
        return "text"
    if isinstance(value, list | tuple):
        return "a list"
    if isinstance(value, dict):
        return "a mapping"
    return type(value).__name__


def _same_kind(what: str, dotted: str, old: Any, new: Any) -> None:
    """A free-form field's override keeps the kind of its value (``learning_rate=fast`` on a
    number fails here, before any work, instead of inside the learner). ``null`` sets it to
    the learner's default and is allowed, as is anything over a ``null``."""
    if old is None or new is None:
        return
    if _kind(old) != _kind(new):
        raise SpecError(
            f"{what} override '{dotted}': expected {_kind(old)} (like {old!r}), got {new!r}"
        )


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
