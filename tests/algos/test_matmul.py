"""The gradient step's choice of matrix-product library (``sdrl_bench.algos.matmul``)."""

from __future__ import annotations

import pytest
import torch

from sdrl_bench.algos import matmul
from sdrl_bench.algos.tqc import TQC
from tests.algos.test_tqc_equivalence import NO_ONEDNN, SIZES, _model


def test_a_bad_choice_fails_naming_the_choices():
    with pytest.raises(ValueError, match="matmul must be one of auto, blas, onednn; got 'mkl'"):
        _model(TQC, SIZES["default"], matmul="mkl")


@pytest.mark.parametrize(
    ("vendor", "machine", "expected"),
    [
        ("GenuineIntel", "x86_64", "blas"),
        ("AuthenticAMD", "x86_64", "onednn"),
        ("HygonGenuine", "x86_64", "onednn"),
        (None, "x86_64", "blas"),
        ("AuthenticAMD", "aarch64", "blas"),
    ],
)
def test_auto_picks_onednn_on_non_intel_x86_only(monkeypatch, vendor, machine, expected):
    monkeypatch.setattr(matmul, "cpu_vendor", lambda: vendor)
    monkeypatch.setattr(matmul.platform, "machine", lambda: machine)
    monkeypatch.setattr(matmul, "onednn_available", lambda: True)
    assert matmul.resolve("auto") == expected
    assert matmul.resolve("blas") == "blas"
    assert matmul.resolve("onednn") == "onednn"


def test_without_onednn_auto_is_blas_and_onednn_is_an_error(monkeypatch):
    monkeypatch.setattr(matmul, "onednn_available", lambda: False)
    monkeypatch.setattr(matmul, "cpu_vendor", lambda: "AuthenticAMD")
    assert matmul.resolve("auto") == "blas"
    with pytest.raises(ValueError, match="no oneDNN"):
        matmul.resolve("onednn")


@NO_ONEDNN
def test_linear_and_its_gradients_are_torchs():
    gen = torch.Generator().manual_seed(0)
    x = torch.randn(64, 27, generator=gen, requires_grad=True)
    w = torch.randn(48, 27, generator=gen, requires_grad=True)
    b = torch.randn(48, generator=gen, requires_grad=True)
    grad = torch.randn(64, 48, generator=gen)
    mine = torch.autograd.grad(matmul.linear(x, w, b), (x, w, b), grad)
    theirs = torch.autograd.grad(torch.nn.functional.linear(x, w, b), (x, w, b), grad)
    for a, c in zip(mine, theirs, strict=True):
        torch.testing.assert_close(a, c, atol=1e-4, rtol=1e-5)
    (only_x,) = torch.autograd.grad(matmul.linear(x, w.detach(), None), (x,), grad)
    torch.testing.assert_close(only_x, theirs[0], atol=1e-4, rtol=1e-5)


@NO_ONEDNN
def test_the_same_inputs_give_the_same_bits():
    gen = torch.Generator().manual_seed(1)
    x, w = torch.randn(256, 256, generator=gen), torch.randn(256, 256, generator=gen)
    assert torch.equal(matmul.linear(x, w, None), matmul.linear(x.clone(), w.clone(), None))


def test_a_loaded_model_resolves_its_saved_choice(tmp_path):
    model = _model(TQC, SIZES["default"], matmul="blas")
    model.save(tmp_path / "model.zip")
    loaded = TQC.load(tmp_path / "model.zip")
    assert loaded.matmul == "blas" and loaded.matmul_backend == "blas"
