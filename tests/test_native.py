"""The two builds of the core in one wheel (python/dualarm/_native.py): which one loads, and that
they compute the same numbers bit for bit."""

import importlib.metadata
import os
import pickle
import subprocess
import sys
from pathlib import Path

import pytest

import dualarm
from dualarm import _native

V3_LINE = (
    "flags\t\t: fpu sse2 pni ssse3 sse4_1 sse4_2 popcnt cx16 lahf_lm"
    " avx avx2 bmi1 bmi2 f16c fma abm movbe xsave\n"
)


def test_the_cpu_flags_decide(tmp_path: Path) -> None:
    full, partial = tmp_path / "full", tmp_path / "partial"
    full.write_text("processor\t: 0\n" + V3_LINE)
    partial.write_text("processor\t: 0\n" + V3_LINE.replace(" fma", ""))
    expected = _native.platform.machine().lower() in ("x86_64", "amd64")
    assert _native.cpu_runs_v3(str(full)) is expected
    assert _native.cpu_runs_v3(str(partial)) is False
    assert _native.cpu_runs_v3(str(tmp_path / "missing")) is False


def test_a_wrong_choice_names_the_variable(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("DUALARM_CORE", "avx512")
    with pytest.raises(ImportError, match="DUALARM_CORE"):
        _native.choose()


def has_v3() -> bool:
    present = _native.importlib.util.find_spec("dualarm._core_v3") is not None
    if not present and os.environ.get("DUALARM_EXPECT_V3") == "1":
        pytest.fail("the install has no dualarm._core_v3 (`pip install .` builds it)")
    return present


def test_the_wheel_lists_what_the_build_backend_adds() -> None:
    # scripts/build_backend.py writes both into maturin's wheel and its RECORD, which pip installs
    # and uninstalls by; the second core under the first one's extension suffix, which the
    # interpreter imports.
    if not has_v3():
        pytest.skip("a build without dualarm._core_v3 (maturin develop, DUALARM_PORTABLE_ONLY=1)")
    files = {f.as_posix() for f in importlib.metadata.files("dualarm") or ()}
    core = next(f for f in files if f.startswith("dualarm/_core.") and f.endswith(".so"))
    assert core.replace("/_core.", "/_core_v3.") in files
    assert "dualarm/dualarm_fmi.so" in files


def test_the_cpu_gets_the_build_it_runs_best() -> None:
    if not has_v3():
        pytest.skip("a build without dualarm._core_v3 (maturin develop)")
    expected = "x86-64-v3" if _native.cpu_runs_v3() else "portable"
    assert dualarm._core.__build__ == expected
    # Every part of the package sees that one module: its classes are the package's.
    module = {"x86-64-v3": "dualarm._core_v3", "portable": "dualarm._core"}[expected]
    assert dualarm.simulation.Scenario is dualarm._core.Scenario is dualarm.Scenario
    assert sys.modules[module].__build__ == expected
    # A pickled function names dualarm._core, which every install has, whichever build ran.
    assert dualarm._core.speed_report.__module__ == "dualarm._core"
    assert pickle.loads(pickle.dumps(dualarm._core.speed_report)) is dualarm._core.speed_report


RUN = """
import hashlib, dualarm
r = dualarm.Simulator("paper").run(controller="cmc", progress=False)
h = hashlib.sha256()
for name in sorted(r.arrays):
    h.update(name.encode()); h.update(r.arrays[name].tobytes())
for k, v in sorted(r.metrics().items()):
    if "wall" not in k:
        h.update(f"{k}={v!r}".encode())
print(dualarm._core.__build__, h.hexdigest())
"""


def run_with(build: str) -> list[str]:
    env = {**os.environ, "DUALARM_CORE": build}
    out = subprocess.run(
        [sys.executable, "-c", RUN], env=env, capture_output=True, text=True, check=True
    )
    return out.stdout.split()


def test_both_builds_run_paper_bit_for_bit() -> None:
    # Every logged array and every metric of the 12 s CMC run: the x86-64-v3 build vectorises
    # with AVX2 but fuses no multiply-add the source does not write (Rust never contracts
    # a * b + c), and f64::mul_add is correctly rounded in both: the same numbers to the bit.
    if not has_v3() or not _native.cpu_runs_v3():
        pytest.skip("needs dualarm._core_v3 and a CPU that runs it")
    portable, v3 = run_with("portable"), run_with("x86-64-v3")
    assert portable[0] == "portable" and v3[0] == "x86-64-v3"
    assert portable[1] == v3[1]
