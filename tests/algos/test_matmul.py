"""The gradient step's choice of matrix-product library (``sdrl_bench.algos.matmul``)."""

from __future__ import annotations

import pytest
import torch

from sdrl_bench.algos import matmul
from sdrl_bench.algos.tqc import TQC
from sdrl_bench.config.cpu import CpuKind
from tests.algos.test_tqc_equivalence import NO_ONEDNN, SIZES, _model


def test_a_bad_choice_fails_naming_the_choices():
    with pytest.raises(ValueError, match="matmul must be one of auto, blas, onednn; got 'mkl'"):
        _model(TQC, SIZES["default"], matmul="mkl")


def _kind(vendor, machine, flags):
    return CpuKind(machine, vendor, 25, 1, "test CPU", tuple(flags))


AVX2 = ("avx", "avx2", "fma")
AVX512 = (*AVX2, "avx512f", "avx512bw", "avx512vl")


@pytest.mark.parametrize(
    ("vendor", "machine", "flags", "expected"),
    [
        ("GenuineIntel", "x86_64", AVX512, "blas"),  # MKL's own kernels are Intel's widest
        ("AuthenticAMD", "x86_64", AVX512, "onednn"),  # MKL would run AVX2 kernels
        ("HygonGenuine", "x86_64", AVX512, "onednn"),
        ("AuthenticAMD", "x86_64", AVX2, "blas"),  # AVX2 only: MKL's kernels are the widest
        (None, "x86_64", AVX512, "blas"),
        ("AuthenticAMD", "aarch64", AVX512, "blas"),
    ],
)
def test_auto_picks_onednn_where_mkl_would_run_below_the_instruction_set(
    monkeypatch, vendor, machine, flags, expected
):
    monkeypatch.setattr(matmul, "this_cpu", lambda: _kind(vendor, machine, flags))
    monkeypatch.setattr(matmul, "onednn_available", lambda: True)
    assert matmul.resolve("auto") == expected
    assert matmul.resolve("blas") == "blas"
    assert matmul.resolve("onednn") == "onednn"


def test_without_onednn_auto_is_blas_and_onednn_is_an_error(monkeypatch):
    monkeypatch.setattr(matmul, "onednn_available", lambda: False)
    monkeypatch.setattr(matmul, "this_cpu", lambda: _kind("AuthenticAMD", "x86_64", AVX512))
    assert matmul.resolve("auto") == "blas"
    with pytest.raises(ValueError, match="no oneDNN"):
        matmul.resolve("onednn")


def test_a_new_model_resolves_auto_by_default():
    assert _model(TQC, SIZES["default"]).matmul == "auto"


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
