"""The critic loss's compiled path (``algos/critic_loss.py``): a failed compilation is never
silent, it is recorded in the learner's provenance."""

from __future__ import annotations

import torch

from sdrl_bench.algos import sb3
from sdrl_bench.algos.tqc import TQC
from tests.algos.test_tqc_equivalence import SIZES, _model


def test_a_failed_compilation_goes_eager_and_says_so_in_provenance(monkeypatch):
    def broken(fn, **kwargs):
        def run(*args, **kw):
            raise RuntimeError("no C compiler")

        return run

    monkeypatch.setattr(torch, "compile", broken)
    model = _model(TQC, SIZES["default"])
    model.learn(70)  # the spaces-only env's transitions: what is learnt does not matter here
    record = sb3.describe_tqc(model)
    assert record["critic_loss"].startswith("eager after torch.compile failed at call 1")
    assert "RuntimeError" in record["critic_loss"]


def test_a_compiled_loss_is_recorded_as_compiled():
    model = _model(TQC, SIZES["default"])
    model.learn(70)
    assert sb3.describe_tqc(model)["critic_loss"] == "compiled"
