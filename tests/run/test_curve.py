"""``sdrl-bench curve`` on folders that hold no curve says why (the happy paths are in
test_runner's kill-and-resume test, on a real run)."""

from __future__ import annotations

import pytest

from sdrl_bench.cli import main
from sdrl_bench.config.files import atomic_write_json
from sdrl_bench.run.curve import load_curve


def test_folder_without_a_run_is_named(tmp_path):
    with pytest.raises(FileNotFoundError, match="not a run folder"):
        load_curve(tmp_path)


def test_run_without_a_checkpoint_yet(tmp_path, capsys):
    atomic_write_json(tmp_path / "run.json", {})
    with pytest.raises(FileNotFoundError, match="no checkpoint yet"):
        load_curve(tmp_path)
    assert main(["curve", str(tmp_path)]) == 2
    assert "no checkpoint yet" in capsys.readouterr().out
