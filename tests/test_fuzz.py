"""Malformed scenarios by the hundred, each loaded and run briefly in a child process: a signal, a
hang, a panic, an exception outside the project's family (``ValueError``, ``dualarm.Error``) or a
run that completes with non-finite output fails the test, naming the case."""

from __future__ import annotations

import json
import random
import subprocess
import sys
from pathlib import Path

from hypothesis import given, settings
from hypothesis import strategies as st

import dualarm

#: Cases per run of the test, and the wall-clock budget of the child that runs them (s).
CASES = 520
BUDGET_S = 240

WORKER = r"""
import json, math, sys, traceback
import numpy as np
import dualarm

cases = json.load(open(sys.argv[1]))
base = dualarm.Scenario.load("paper")
for i, case in enumerate(cases):
    print(json.dumps({"i": i, "phase": "start"}), flush=True)
    try:
        if "file" in case:
            s = dualarm.Scenario.load(case["file"])
        else:
            s = base.with_overrides({**case["overrides"], "trajectory.duration": 0.05})
        r = dualarm.Simulator(s).run(progress=False)
        finite = all(np.isfinite(v).all() for v in r.arrays.values())
        outcome = {"outcome": "ran", "completed": r.completed, "error": r.error, "finite": finite}
    except (ValueError, dualarm.Error) as e:
        outcome = {"outcome": "refused", "type": type(e).__name__, "message": str(e)[:200]}
    except BaseException as e:
        outcome = {"outcome": "other", "type": type(e).__name__, "message": str(e)[:200]}
    print(json.dumps({"i": i, **outcome}), flush=True)
"""

NASTY = [
    float("nan"),
    float("inf"),
    float("-inf"),
    0.0,
    -1.0,
    1e308,
    -1e308,
    1e-300,
    5e-324,
    2**62,
    -(2**62),
    "text",
    True,
    [],
    [float("nan")],
    [[1.0]],
    {},
    {"x": 1.0},
]


def _override_case(rng: random.Random, keys: list[str]) -> dict:
    """One to three dotted overrides, each a declared key (an unknown one sometimes) set to a
    nasty value or a random float or integer, sometimes repeated into an array."""
    overrides: dict = {}
    for _ in range(rng.randint(1, 3)):
        key = rng.choice(keys).replace("[i]", f"[{rng.randint(0, 8)}]")
        if rng.randrange(10) == 0:
            key = key + ".unknown" if rng.random() < 0.5 else "nowhere." + key
        if rng.random() < 0.5:
            value = rng.choice(NASTY)
        elif rng.random() < 0.5:
            value = rng.choice([-1.0, 1.0]) * 10.0 ** rng.uniform(-320, 308)
        else:
            value = rng.randint(-(2**63), 2**63 - 1)
        # Arrays keep their length sometimes, so a single bad entry gets through to the model.
        if rng.randrange(4) == 0:
            value = [value] * rng.randint(1, 7)
        overrides[key] = value
    return {"overrides": overrides}


def _file_cases(folder: Path, rng: random.Random, n: int) -> list[dict]:
    """Truncated, byte-damaged and self-extending scenario files."""
    text = (Path(__file__).parents[1] / "crates" / "sim" / "scenarios" / "paper.toml").read_bytes()
    cases = []
    for k in range(n):
        path = folder / f"f{k}.toml"
        how = k % 4
        if how == 0:
            path.write_bytes(text[: rng.randrange(len(text))])
        elif how == 1:
            data = bytearray(text)
            for _ in range(rng.randrange(1, 8)):
                data[rng.randrange(len(data))] = rng.randrange(256)
            path.write_bytes(bytes(data))
        elif how == 2:
            path.write_text(f'extends = "{path.name}"\n')
        else:
            depth = rng.randrange(1, 200)
            path.write_text('extends = "paper"\n[object]\nmass = ' + "[" * depth + "]" * depth)
        cases.append({"file": str(path)})
    return cases


# The seed comes from hypothesis (derandomized in conftest.py): one large example, whose cases
# run in one child so that a crash is seen and named.
@settings(max_examples=1, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_malformed_scenarios_never_crash_hang_or_hide_a_non_finite_result(
    tmp_path_factory, seed: int
) -> None:
    rng = random.Random(seed)
    keys = [k["key"] for k in dualarm.scenario_keys()]
    overrides = [_override_case(rng, keys) for _ in range(CASES - 40)]
    folder = tmp_path_factory.mktemp("fuzz")
    cases = overrides + _file_cases(folder, rng, 40)
    (folder / "cases.json").write_text(json.dumps(cases))
    (folder / "worker.py").write_text(WORKER)
    child = subprocess.run(
        [sys.executable, str(folder / "worker.py"), str(folder / "cases.json")],
        capture_output=True,
        text=True,
        timeout=BUDGET_S,
        cwd=folder,
    )
    lines = [json.loads(line) for line in child.stdout.splitlines() if line.startswith("{")]
    done = {d["i"]: d for d in lines if "outcome" in d}
    started = [d["i"] for d in lines if d.get("phase") == "start"]
    last = started[-1] if started else None
    assert child.returncode == 0, (
        f"the child ended with status {child.returncode} in case {last}: "
        f"{cases[last] if last is not None else ''}\n{child.stderr[-2000:]}"
    )
    assert len(done) == len(cases), f"{len(done)} of {len(cases)} cases reported"
    for i, d in done.items():
        assert d["outcome"] != "other", f"case {i} {cases[i]}: {d}"
        if d["outcome"] == "ran" and d["completed"]:
            assert d["finite"], f"case {i} {cases[i]} completed with non-finite output"
    refused = sum(d["outcome"] == "refused" for d in done.values())
    ran = sum(d["outcome"] == "ran" for d in done.values())
    print(f"{len(cases)} cases: {refused} refused naming a key, {ran} ran")
    assert refused > 0 and ran > 0
