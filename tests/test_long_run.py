"""A long run stays bounded: 600 s of paper (the circle sixty times) under CMC, its log thinned
to every 100th tick, in a child process whose peak memory is read. The metrics of a thinned log
are the full log's (crates/sim/tests/health.rs); here the run itself: it completes, its memory
does not grow with its length, the tracking holds in every 10 s window, and the mass estimate
stays within 3 % of the truth in every 10 s window after the first 20 s.

Slow (about a minute): it runs in CI like every other test."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

CHILD = r"""
import json, resource, sys
import numpy as np
import dualarm

duration = float(sys.argv[1])
overrides = {"trajectory.duration": duration, "log.every": 100}
s = dualarm.Scenario.load("paper").with_overrides(overrides)
r = dualarm.Simulator(s).run("cmc", progress=False)
t, m = r.arrays["time"], r.arrays["mass_estimate"]
e = np.linalg.norm(r.arrays["position_error"], axis=1)
truth = r.metrics()["true_mass_kg"]
windows = []
for k in range(int(duration // 10)):
    sel = (t >= 10 * k) & (t < 10 * (k + 1))
    windows.append([float(np.abs(m[sel] - truth).max() / truth), float(e[sel].max())])
print(json.dumps({
    "completed": r.completed,
    "rows": len(t),
    "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
    "windows": windows,
    "warnings": r.warnings,
}))
"""


def run_child(duration: float) -> dict:
    out = subprocess.run(
        [sys.executable, "-c", CHILD, str(duration)],
        capture_output=True,
        text=True,
        timeout=600,
        check=True,
    )
    return json.loads(out.stdout)


@pytest.fixture(scope="module")
def long() -> dict:
    return run_child(600.0)


def test_a_600_s_run_completes_in_bounded_memory(long) -> None:
    assert long["completed"] and long["warnings"] == []
    assert long["rows"] == 6001  # every 100th of 600 000 ticks, and the last
    # Measured: 53 MB for 600 s (a full log would need about 1 GB); a 12 s run is the yardstick.
    short = run_child(12.0)
    assert long["peak_rss_mb"] < short["peak_rss_mb"] + 20.0, (long, short["peak_rss_mb"])


def test_the_mass_estimate_stays_within_3_percent_after_20_s(long) -> None:
    worst = max(w[0] for w in long["windows"][2:])
    # Measured: 2.95 % in [20, 30) s, at most 2.1 % from 30 s on (a rise to 407.5 kg at 170 s
    # that decays to 401.5 kg by 590 s; truth 402.726 kg).
    assert worst <= 0.03, worst


def test_the_tracking_holds_in_every_window(long) -> None:
    peaks = [w[1] for w in long["windows"]]
    # Each window's peak position error within 1.2 x the first full circle's (from 2.5 s).
    reference = max(peaks[1:3])
    assert max(peaks[3:]) <= 1.2 * reference, peaks
