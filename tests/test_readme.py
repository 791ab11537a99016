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
