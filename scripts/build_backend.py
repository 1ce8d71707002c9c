"""The build backend of `pip install .` (pyproject.toml's `[build-system]`): maturin's, whose wheel
then gains what maturin's one cargo build cannot give it:

- `dualarm/dualarm_fmi.so`, the FMUs' binary (crates/fmi, docs/fmi.md), which `dualarm export fmu`
  copies into each FMU;
- on Linux x86-64, `dualarm/_core_v3<the extension suffix of maturin's core>`: the core built again
  with `-C target-cpu=x86-64-v3` and the feature `x86-64-v3` (AVX2, FMA, BMI2), which
  python/dualarm/_native.py loads in the place of `_core` on a CPU that runs it. Both give the same
  numbers bit for bit (tests/test_native.py).

Its sdist is maturin's with the Cargo.lock of the workspace maturin writes into it: maturin keeps
the crates the bindings build from and drops the others (the benchmarks) from the members, and the
lock of the whole workspace would then need updating, which the `--locked` builds refuse.

`DUALARM_PORTABLE_ONLY=1` leaves out the second core: the same results, in a build about a third
shorter. An editable install (`pip install -e .`, `maturin develop`) is maturin's alone: the
portable core and no FMU library.
"""

from __future__ import annotations

import base64
import hashlib
import io
import json
import os
import subprocess
import sys
import tarfile
import tempfile
import zipfile
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import maturin
from maturin import (
    build_editable,
    get_requires_for_build_editable,
    get_requires_for_build_sdist,
    get_requires_for_build_wheel,
    prepare_metadata_for_build_editable,
    prepare_metadata_for_build_wheel,
)

__all__ = [
    "build_editable",
    "build_sdist",
    "build_wheel",
    "get_requires_for_build_editable",
    "get_requires_for_build_sdist",
    "get_requires_for_build_wheel",
    "prepare_metadata_for_build_editable",
    "prepare_metadata_for_build_wheel",
]

PACKAGE = "dualarm"


def build_wheel(
    wheel_directory: str,
    config_settings: Mapping[str, Any] | None = None,
    metadata_directory: str | None = None,
) -> str:
    """PEP 517's hook: maturin's wheel, completed."""
    name = maturin.build_wheel(wheel_directory, config_settings, metadata_directory)
    complete(Path(wheel_directory) / name)
    return name


def build_sdist(sdist_directory: str, config_settings: Mapping[str, Any] | None = None) -> str:
    """PEP 517's hook: maturin's sdist, its Cargo.lock that of the workspace it holds."""
    name = maturin.build_sdist(sdist_directory, config_settings)
    prune_lock(Path(sdist_directory) / name)
    return name


def prune_lock(sdist: Path) -> None:
    """Rewrites the Cargo.lock of `sdist` (a .tar.gz) for the workspace in it: cargo, offline and
    unlocked, drops the packages no member needs and keeps every other's pinned version."""
    with tempfile.TemporaryDirectory(prefix="dualarm-sdist-") as tmp:
        with tarfile.open(sdist) as src:
            members = src.getmembers()
            lock = next(
                m for m in members if m.name.count("/") == 1 and m.name.endswith("/Cargo.lock")
            )
            src.extractall(tmp, filter="data")
        root = Path(tmp) / lock.name.split("/")[0]
        subprocess.run(
            ["cargo", "metadata", "--format-version", "1", "--offline"],
            cwd=root,
            check=True,
            stdout=subprocess.DEVNULL,
        )
        pruned = (root / "Cargo.lock").read_bytes()
        rebuilt = sdist.with_suffix(".tmp")
        with tarfile.open(sdist) as src, tarfile.open(rebuilt, "w:gz", format=src.format) as dst:
            for m in members:
                if m.name == lock.name:
                    m.size = len(pruned)
                    dst.addfile(m, io.BytesIO(pruned))
                else:
                    dst.addfile(m, src.extractfile(m) if m.isfile() else None)
        rebuilt.replace(sdist)
    print(f"pruned the Cargo.lock of {sdist.name} to its workspace")


def complete(wheel: Path) -> None:
    """Builds the FMU library and, on Linux x86-64, the core's x86-64-v3 build, beside maturin's
    build, and adds them to `wheel`."""
    target = target_directory()
    # maturin's target folder and profile, where a warm folder builds only the crate and its link
    # again. Alone: built with -p dualarm-py, its features would unify and the core would export
    # the fmi2 functions too.
    cargo("build", "--release", "--locked", "-p", "dualarm-fmi")
    files = {"dualarm_fmi.so": (target / "release" / "libdualarm_fmi.so").read_bytes()}
    host = rust_host()
    # x86-64 Linux only: _native.py reads the CPU's features from /proc/cpuinfo.
    if host.startswith("x86_64-unknown-linux-") and os.environ.get("DUALARM_PORTABLE_ONLY") != "1":
        v3 = target / "x86-64-v3"
        # An explicit --target keeps the flags off the build scripts, which run on this machine.
        # PYO3_PYTHON: the interpreter maturin builds for (PEP 517: the frontend's sys.executable,
        # which maturin's hook passes it), so that both cores are built for one Python.
        env = {
            **os.environ,
            "PYO3_PYTHON": sys.executable,
            "PYO3_BUILD_EXTENSION_MODULE": "1",
            "RUSTFLAGS": "-C target-cpu=x86-64-v3",
        }
        cargo(
            *("build", "--release", "--locked", "-p", "dualarm-py", "--features", "x86-64-v3"),
            *("--target", host, "--target-dir", str(v3)),
            env=env,
        )
        files[f"_core_v3{core_suffix(wheel)}"] = (
            v3 / host / "release" / "lib_core.so"
        ).read_bytes()
    add_to_wheel(wheel, files)


def cargo(*args: str, env: Mapping[str, str] | None = None) -> None:
    print("Running `cargo " + " ".join(args) + "`", flush=True)
    subprocess.run(["cargo", *args], check=True, env=env)


def target_directory() -> Path:
    """Cargo's target folder, which maturin builds in (CARGO_TARGET_DIR, a config, or target/)."""
    out = subprocess.run(
        ["cargo", "metadata", "--format-version", "1", "--no-deps"],
        check=True,
        capture_output=True,
        text=True,
    )
    return Path(json.loads(out.stdout)["target_directory"])


def rust_host() -> str:
    out = subprocess.run(
        [os.environ.get("RUSTC", "rustc"), "-vV"], check=True, capture_output=True, text=True
    )
    return next(line.split()[1] for line in out.stdout.splitlines() if line.startswith("host:"))


def core_suffix(wheel: Path) -> str:
    """The extension suffix of maturin's core in `wheel` (`.cpython-311-x86_64-linux-gnu.so`)."""
    prefix = f"{PACKAGE}/_core."
    with zipfile.ZipFile(wheel) as z:
        # Not the stub (`_core.pyi`): Linux's extensions, the one platform of the second build.
        name = next(n for n in z.namelist() if n.startswith(prefix) and n.endswith(".so"))
    return name.removeprefix(f"{PACKAGE}/_core")


def record_line(name: str, data: bytes) -> str:
    digest = base64.urlsafe_b64encode(hashlib.sha256(data).digest()).rstrip(b"=").decode()
    return f"{name},sha256={digest},{len(data)}"


def add_to_wheel(wheel: Path, files: Mapping[str, bytes]) -> None:
    """Stores each file as dualarm/<its name> in `wheel`, replacing one of that name, and lists it
    in the wheel's RECORD (path, sha256, size), as the wheel format asks of every file."""
    named = {f"{PACKAGE}/{name}": data for name, data in files.items()}
    rebuilt = wheel.with_suffix(".tmp")
    with zipfile.ZipFile(wheel) as src, zipfile.ZipFile(rebuilt, "w", zipfile.ZIP_DEFLATED) as dst:
        for item in src.infolist():
            if item.filename in named:
                continue
            content = src.read(item)
            if item.filename.endswith(".dist-info/RECORD"):
                lines = [
                    line
                    for line in content.decode().splitlines()
                    if line and line.split(",", 1)[0] not in named
                ]
                # The RECORD's own line, unhashed, stays last.
                lines[-1:-1] = [record_line(name, data) for name, data in named.items()]
                content = ("\n".join(lines) + "\n").encode()
            dst.writestr(item, content)
        for name, data in named.items():
            info = zipfile.ZipInfo(name, date_time=(1980, 1, 1, 0, 0, 0))
            info.external_attr = 0o755 << 16
            info.compress_type = zipfile.ZIP_DEFLATED
            dst.writestr(info, data)
    rebuilt.replace(wheel)
    for name, data in named.items():
        print(f"added {name} ({len(data) / 1e6:.1f} MB) to {wheel.name}")
