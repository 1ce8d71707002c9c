"""Which build of the Rust core this process runs.

On Linux x86-64 the wheel of ``pip install .`` has the core twice (``scripts/build_backend.py``):
``_core`` for any x86-64 CPU and ``_core_v3`` compiled for x86-64-v3 (AVX2, FMA, BMI2: Intel since
2013, AMD since 2015). On a CPU with those features the package loads ``_core_v3`` in the place of
``_core``, so every ``dualarm._core`` import in the package, a pickle and a stub see the one module.
The two builds give the same numbers bit for bit (the compiler fuses no multiply-add that the source
does not ask for; ``tests/test_native.py`` compares them), only faster. ``DUALARM_CORE=portable``
(or ``x86-64-v3``) chooses by hand.
"""

from __future__ import annotations

import importlib
import importlib.util
import os
import platform
import sys

#: The features of x86-64-v3 beyond x86-64's SSE2 (v2's and v3's), as Linux's /proc/cpuinfo names
#: them (SSE3 is "pni", LZCNT "abm"; the kernel lists xsave only where it enables it).
V3_FLAGS = frozenset(
    {"pni", "ssse3", "sse4_1", "sse4_2", "popcnt", "cx16", "lahf_lm"}
    | {"avx", "avx2", "bmi1", "bmi2", "f16c", "fma", "abm", "movbe", "xsave"}
)


def cpu_runs_v3(cpuinfo: str = "/proc/cpuinfo") -> bool:
    """Whether this CPU (and its kernel) runs x86-64-v3 code; False where it cannot tell."""
    if platform.machine().lower() not in ("x86_64", "amd64"):
        return False
    try:
        with open(cpuinfo, encoding="ascii", errors="replace") as f:
            for line in f:
                if line.startswith("flags"):
                    return V3_FLAGS <= set(line.split(":", 1)[1].split())
    except OSError:
        pass
    return False


def choose() -> str:
    """The build to load: ``DUALARM_CORE`` if set, else the best one present that the CPU runs."""
    wanted = os.environ.get("DUALARM_CORE", "")
    if wanted not in ("", "portable", "x86-64-v3"):
        raise ImportError(f"DUALARM_CORE={wanted!r}: must be 'portable' or 'x86-64-v3'")
    present = importlib.util.find_spec("dualarm._core_v3") is not None
    if wanted == "x86-64-v3":
        if not present:
            raise ImportError("DUALARM_CORE=x86-64-v3, but this install has no dualarm._core_v3")
        # Its first AVX2 instruction would kill the process (SIGILL): refuse it instead.
        if not cpu_runs_v3():
            raise ImportError("DUALARM_CORE=x86-64-v3, but this CPU lacks x86-64-v3's features")
        return "x86-64-v3"
    if wanted == "portable" or not present:
        return "portable"
    return "x86-64-v3" if cpu_runs_v3() else "portable"


def load() -> None:
    """Puts the chosen build in the place of ``dualarm._core`` (before anything imports it)."""
    if choose() == "x86-64-v3" and "dualarm._core" not in sys.modules:
        core = importlib.import_module("dualarm._core_v3")
        sys.modules["dualarm._core"] = core
        sys.modules["dualarm"]._core = core  # type: ignore[attr-defined]
