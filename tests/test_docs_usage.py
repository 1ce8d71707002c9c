"""docs/usage.md's Python blocks run, as the README's do (tests/test_cylinder_api.py): in order, in
one namespace, in a temporary folder so that nothing is written into the tree. Shell and console
blocks are not run, as in the README's test; a TOML block that starts with `extends` must load.

The long blocks run shortened. Each substitution below names what it shortens and why, and must
still match the page: a block that changes fails here until its substitution is updated."""

import re
from pathlib import Path

import pytest

import dualarm

ROOT = Path(__file__).resolve().parents[1]
USAGE = ROOT / "docs" / "usage.md"

# Every run of `paper` the page starts: its 12 s path cut to 1.5 s (0.5 s hold, then the circle).
SHORT = '{"trajectory.duration": 1.5, "trajectory.hold": 0.5}'

SUBSTITUTIONS = [
    # The closed-loop run, the dual-arm environment and the variants: 1.5 s instead of 12 s.
    ('dualarm.Scenario.load("paper")', f'dualarm.Scenario.load("paper").with_overrides({SHORT})'),
    # Both sweeps (on threads and on Dask): the same shortened `paper`.
    (
        'dualarm.sweep("paper",',
        f'dualarm.sweep(dualarm.Scenario.load("paper").with_overrides({SHORT}),',
    ),
    # (The waypoint path is kept whole: one 11 s run, through its last waypoint at 10 s.)
    # The comparison: two of the 25 variants, 2 s each (the page's quick look), not 50 runs of 12 s.
    (
        "dualarm.compare(duration=None, workers=None)",
        "dualarm.compare(dualarm.variants()[:2], duration=2.0, workers=None)",
    ),
    # Dask: a cluster in this process instead of a scheduler at tcp://scheduler:8786.
    ("from distributed import Client\n", "from distributed import Client, LocalCluster\n"),
    (
        'Client("tcp://scheduler:8786")',
        "Client(LocalCluster(n_workers=1, processes=False, dashboard_address=None))",
    ),
]


def _blocks(language: str) -> list[str]:
    return re.findall(rf"```{language}\n(.*?)```", USAGE.read_text(), flags=re.S)


def _shortened(blocks: list[str]) -> list[str]:
    used = [0] * len(SUBSTITUTIONS)
    out = []
    for block in blocks:
        for k, (old, new) in enumerate(SUBSTITUTIONS):
            used[k] += block.count(old)
            block = block.replace(old, new)
        out.append(block)
    unused = [old for (old, _), n in zip(SUBSTITUTIONS, used, strict=True) if n == 0]
    assert not unused, f"substitutions that no longer match docs/usage.md: {unused}"
    return out


def test_usage_python_blocks_run(tmp_path, monkeypatch):
    blocks = _shortened(_blocks("python"))
    assert len(blocks) >= 10, "docs/usage.md has its Python blocks"
    monkeypatch.chdir(tmp_path)
    namespace: dict = {}
    try:
        for k, block in enumerate(blocks):
            exec(compile(block, f"docs/usage.md python block {k}", "exec"), namespace)
    finally:
        client = namespace.get("client")
        if client is not None:
            cluster = client.cluster
            client.close()
            cluster.close()
    # What the blocks say they make.
    assert isinstance(namespace["arm"], dualarm.ArmModel)
    assert namespace["client"].status == "closed"  # the Dask block ran
    assert namespace["plant"].time == pytest.approx(0.1)
    assert isinstance(namespace["again"], dualarm.Result)
    assert namespace["comparison"].summary_markdown()
    assert len(namespace["frame"]) > 0 and len(namespace["table"]) == 3
    for name in (
        "pc-480kg.npz",
        "pc-480kg.json",
        "pc-480kg.png",
        "sweep.csv",
        "sweep.parquet",
        "compare.csv",
        "compare-summary.csv",
        "compare.png",
    ):
        assert (tmp_path / name).is_file(), name
    # Nothing was written into the tree.
    assert not (ROOT / "pc-480kg.npz").exists() and not (ROOT / "docs" / "pc-480kg.npz").exists()


def test_usage_toml_scenarios_load():
    scenarios = [b for b in _blocks("toml") if b.lstrip().startswith("extends")]
    assert scenarios, "docs/usage.md has a scenario file"
    for text in scenarios:
        assert dualarm.Scenario.from_toml(text).to_toml()
