"""The package's folders are layers and imports only go down (the README's Architecture
section): a module may import its own layer and the layers below, never one above."""

from __future__ import annotations

import ast
from pathlib import Path

import sdrl_bench

LAYERS = (
    "config",
    "envs",
    "policies",
    "algos",
    "results",
    "scoring",
    "run",
    "deploy",
    "leaderboard",
    "sweep",
    "cli",
)
PACKAGE = Path(sdrl_bench.__file__).resolve().parent


def _layer(module: str) -> int:
    parts = module.split(".")
    if parts == ["sdrl_bench"]:
        return LAYERS.index("envs")  # the public ``make`` builds an env
    return LAYERS.index(parts[1])


def _imports(path: Path, module: str) -> set[str]:
    package = module.split(".") if path.name == "__init__.py" else module.split(".")[:-1]
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names if a.name.startswith("sdrl_bench")}
        elif isinstance(node, ast.ImportFrom):
            if node.level:  # relative: resolve against this module's package
                base = package[: len(package) - (node.level - 1)]
                name = ".".join(base + ([node.module] if node.module else []))
            else:
                name = node.module or ""
            if name.startswith("sdrl_bench"):
                found.add(name)
    return found


def test_imports_only_go_down():
    violations = []
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(PACKAGE.parent).with_suffix("")
        module = ".".join(rel.parts).removesuffix(".__init__")
        if module == "sdrl_bench":
            continue
        own = _layer(module)
        for imported in _imports(path, module):
            if _layer(imported) > own:
                violations.append(f"{module} imports {imported}")
    assert not violations, "\n".join(violations)


def test_every_folder_is_a_layer():
    folders = {p.name for p in PACKAGE.iterdir() if p.is_dir() and not p.name.startswith("_")}
    assert folders == set(LAYERS)
    assert {p.name for p in PACKAGE.glob("*.py")} == {"__init__.py"}
