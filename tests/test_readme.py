"""The README is for users: short, and its API example runs as written with every cost."""

from __future__ import annotations

import ast
import re
import subprocess
import sys

import pytest

from sdrl_bench.config.cost_names import COST_NAMES
from sdrl_bench.config.paths import repo_root


@pytest.fixture(scope="module")
def readme() -> str:
    root = repo_root()
    if root is None:
        pytest.skip("not a source checkout")
    return (root / "README.md").read_text()


def test_the_readme_fits_300_lines(readme):
    assert len(readme.splitlines()) <= 300


def test_the_readme_api_example_runs_and_prints_the_whole_cost_vector(readme):
    code = re.search(r"<!-- api-example.*?-->\n```python\n(.*?)```", readme, re.S).group(1)
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    ).stdout
    costs = ast.literal_eval(out.strip().splitlines()[-1])
    assert list(costs) == list(COST_NAMES)  # all of them, in order
    for name in COST_NAMES:  # and the README's cost table names each
        assert f"| `{name}` |" in readme


_RESULT_ROW = re.compile(
    r"^\| `(?P<task>\w+)`(?: \((?P<budget>\d+)k(?P<archived>, archived)?\))? "
    r"\| `(?P<algo>\w+)`(?: \(reference\))? \| (?P<seeds>\d+) "
    r"\| (?P<success>[\d.]+) \| (?P<safe_success>[\d.]+) "
    r"\| (?P<v_collision_velocity>[\d.]+) \| (?P<v_cube_collision>[\d.]+) \|$",
    re.M,
)


def _agrees(written: str, value: float) -> bool:
    """Whether ``value`` rounds to the figure as written (to its own number of decimals)."""
    decimals = len(written.partition(".")[2])
    return abs(float(written) - value) <= 0.5 * 10**-decimals + 1e-9


@pytest.mark.parametrize("document", ["README.md", "docs/results.md"])
def test_every_results_row_is_the_boards_figure(document):
    """Each row of a results table (task, baseline, seeds, success, safe success, fast
    contacts and pressing per episode) is what the board computes from the official entries
    now: a seed landing without its row updated fails here. A budget in brackets is in
    thousands of env steps (PPO's rollouts overshoot 100k by a part of one)."""
    from sdrl_bench.envs.tasks.registry import all_specs
    from sdrl_bench.leaderboard.render import ARCHIVED, build_rows

    root = repo_root()
    if root is None:
        pytest.skip("not a source checkout")
    written = list(_RESULT_ROW.finditer((root / document).read_text()))
    assert len(written) >= 8, f"{document}: the results table's rows no longer parse"
    board = build_rows(root / "leaderboard")
    versions = {name: spec.version for name, spec in all_specs().items()}
    for row in written:
        table = ARCHIVED + "official" if row["archived"] else "official"
        matches = [
            r.numbers
            for r in board.get((table, row["task"]), [])
            if r.values["algo"] == row["algo"]
            and r.values["submitter"] == "sdrl-bench"
            and r.numbers["task_version"] == versions[row["task"]]
            and (row["budget"] is None or round(r.numbers["env_steps"] / 1e3) == int(row["budget"]))
        ]
        assert len(matches) == 1, f"{document}: {row[0]} matches {len(matches)} board rows"
        numbers = matches[0]
        assert int(row["seeds"]) == numbers["seeds"], f"{document}: {row[0]}: seeds"
        for field in ("success", "safe_success", "v_collision_velocity", "v_cube_collision"):
            assert _agrees(row[field], numbers[field]), f"{document}: {row[0]}: {field}"
