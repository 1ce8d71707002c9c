"""The source distribution builds with the `--locked` builds its wheel runs: the build backend
(scripts/build_backend.py) gives maturin's sdist the Cargo.lock of the workspace maturin writes into
it (the benchmarks, which the bindings do not build from, are no member there)."""

from __future__ import annotations

import importlib.util
import subprocess
import tarfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def _backend():  # noqa: ANN202 (a module)
    spec = importlib.util.spec_from_file_location(
        "build_backend", ROOT / "scripts" / "build_backend.py"
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_sdist_s_lock_is_its_workspace_s(tmp_path: Path, monkeypatch) -> None:
    monkeypatch.chdir(ROOT)
    name = _backend().build_sdist(str(tmp_path / "dist"))
    with tarfile.open(tmp_path / "dist" / name) as t:
        t.extractall(tmp_path / "src", filter="data")
    (root,) = (tmp_path / "src").iterdir()
    lock = (root / "Cargo.lock").read_text()
    assert 'name = "dualarm-py"' in lock and 'name = "dualarm-fmi"' in lock
    assert 'name = "dualarm-benches"' not in lock and 'name = "criterion"' not in lock
    # What maturin's and the FMU library's --locked builds check first: cargo would have to
    # rewrite a lock that does not fit the workspace, and refuses.
    subprocess.run(
        ["cargo", "metadata", "--format-version", "1", "--locked", "--offline"],
        cwd=root,
        check=True,
        stdout=subprocess.DEVNULL,
    )
    # Every package the sdist keeps is at the version the repository pins.
    pinned = {p.strip() for p in (ROOT / "Cargo.lock").read_text().split("[[package]]")}
    kept = [p.strip() for p in lock.split("[[package]]")[1:]]
    assert len(kept) > 50 and [p for p in kept if p not in pinned] == []
