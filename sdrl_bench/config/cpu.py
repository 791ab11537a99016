"""Which kind of CPU this is, as far as the learner's arithmetic can tell.

Bit-for-bit retraining is promised per kind of CPU: torch's matrix-product libraries pick their
kernels by vendor and by instruction set (MKL runs AVX2 kernels on an AMD CPU that has AVX-512;
oneDNN picks by instruction set alone; AMX adds tile kernels on recent Intel CPUs), and two
kernels sum in different orders. "AMD EPYC" names both a Zen 1 (AVX2) and a Zen 5 (AVX-512),
so a kind is the vendor, family and model numbers plus the kernel-selecting flags.

Read from ``/proc/cpuinfo`` (Linux); elsewhere the fields are None and the kind says so.
"""

from __future__ import annotations

import functools
import platform
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

KERNEL_FLAGS = (
    "avx",
    "avx2",
    "fma",
    "avx512f",
    "avx512bw",
    "avx512vl",
    "avx512_vnni",
    "avx512_bf16",
    "avx512_fp16",
    "amx_tile",
    "amx_bf16",
    "amx_int8",
)
"""The ``/proc/cpuinfo`` flags that select MKL's and oneDNN's float32 kernels."""


@dataclass(frozen=True)
class CpuKind:
    machine: str
    """``platform.machine()``: ``x86_64``, ``aarch64``, ..."""
    vendor: str | None
    """``GenuineIntel``, ``AuthenticAMD``, ... (None: unknown)."""
    family: int | None
    model_number: int | None
    model_name: str | None
    """The marketing name (``AMD EPYC``): for people; the numbers above identify the core."""
    kernel_flags: tuple[str, ...]
    """Which of ``KERNEL_FLAGS`` the CPU has, in that order."""

    @property
    def isa(self) -> str:
        """The widest vector or matrix extension: ``amx``, ``avx512``, ``avx2``, ``avx`` or
        ``baseline``."""
        flags = set(self.kernel_flags)
        if "amx_tile" in flags:
            return "amx"
        if "avx512f" in flags:
            return "avx512"
        if "avx2" in flags:
            return "avx2"
        return "avx" if "avx" in flags else "baseline"

    @property
    def label(self) -> str:
        """One line that names the kind: ``AuthenticAMD family 25 model 1, avx2 (x86_64)``."""
        if self.vendor is None:
            return f"unknown CPU ({self.machine})"
        numbers = f"family {self.family} model {self.model_number}"
        return f"{self.vendor} {numbers}, {self.isa} ({self.machine})"

    def record(self) -> dict[str, Any]:
        """The fields a results file records (``provenance.hardware.cpu``)."""
        return {**asdict(self), "kernel_flags": list(self.kernel_flags), "label": self.label}


def _cpuinfo(text: str) -> dict[str, str]:
    """The first processor's ``key: value`` lines."""
    fields: dict[str, str] = {}
    for line in text.splitlines():
        if not line.strip():
            if fields:
                break
            continue
        key, _, value = line.partition(":")
        fields.setdefault(key.strip(), value.strip())
    return fields


def _int(value: str | None) -> int | None:
    try:
        return int(value) if value is not None else None
    except ValueError:
        return None


def parse_cpuinfo(text: str, machine: str) -> CpuKind:
    """The kind described by a ``/proc/cpuinfo`` text (tested on hand-written ones)."""
    fields = _cpuinfo(text)
    flags = set(fields.get("flags", "").split())
    return CpuKind(
        machine=machine,
        vendor=fields.get("vendor_id"),
        family=_int(fields.get("cpu family")),
        model_number=_int(fields.get("model")),
        model_name=fields.get("model name"),
        kernel_flags=tuple(f for f in KERNEL_FLAGS if f in flags),
    )


@functools.cache
def this_cpu() -> CpuKind:
    """This machine's kind (read once per process)."""
    try:
        text = Path("/proc/cpuinfo").read_text()
    except OSError:
        text = ""
    return parse_cpuinfo(text, platform.machine())
