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


def test_the_compile_cache_limit_is_an_error_on_record_not_a_silent_eager_loss(monkeypatch):
    """Past torch.compile's cache limit dynamo would run the loss eagerly without a word."""
    from sdrl_bench.algos import critic_loss

    monkeypatch.setattr(critic_loss, "RECOMPILE_LIMIT", 1)
    paths = []
    for width in (24, 40):  # two learner shapes: the second needs a second compiled entry
        model = _model(TQC, {"net_arch": [width], "n_critics": 2, "n_quantiles": 5})
        model.learn(70)
        paths.append(sb3.describe_tqc(model)["critic_loss"])
    assert paths[-1].startswith("eager after torch.compile failed"), paths
