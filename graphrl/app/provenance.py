"""What besides a run's config and seed decides its floats: recorded in every `run.json`.

The same config and seed give the same results bit for bit on one machine, but not across
machines: numpy picks SIMD versions of exp and friends by CPU (on AVX-512 its exp differs
from libm's in the last bit on about 5 % of arguments), and its LAPACK and scipy's are
built per platform. A decision at a near-tie then goes the other way and the run differs
from there on. So a run records the versions, the CPU, numpy's SIMD targets in use and
which compiled path of the local GP its probe chose (`exploration.gp_path`).
"""

from __future__ import annotations

import platform
from importlib import metadata

import numpy as np

from graphrl.agents.graph import exploration


def _version(package: str) -> str | None:
    try:
        return metadata.version(package)
    except metadata.PackageNotFoundError:
        return None


def _cpu_model() -> str:
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def _numpy_simd() -> list[str]:
    """The SIMD targets numpy dispatches to here: its baseline and the dispatch targets
    this CPU supports (numpy's own names; empty where numpy does not say)."""
    try:
        from numpy._core import _multiarray_umath as umath
    except ImportError:  # numpy < 2
        from numpy.core import _multiarray_umath as umath  # type: ignore[no-redef]
    found = getattr(umath, "__cpu_features__", {})
    return (list(getattr(umath, "__cpu_baseline__", []))
            + [t for t in getattr(umath, "__cpu_dispatch__", []) if found.get(t)])


def float_environment() -> dict:
    return {"machine": platform.machine(), "cpu": _cpu_model(), "numpy_simd": _numpy_simd(),
            "numpy": np.__version__, "scipy": _version("scipy"), "numba": _version("numba"),
            "gp_path": exploration.gp_path()}
