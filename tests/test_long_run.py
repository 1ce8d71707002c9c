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


def test_a_streamed_log_is_the_kept_log_in_chunks(tmp_path) -> None:
    import numpy as np

    import dualarm

    s = dualarm.Scenario.load("paper").with_overrides({"trajectory.duration": 25.0})
    kept = dualarm.Simulator(s).run("cmc", progress=False)
    streamed = dualarm.Simulator(s).run("cmc", progress=False, stream_to=tmp_path / "log")
    assert streamed.arrays == {} and streamed.chunks == [f"log-0000{k}.npz" for k in range(3)]
    assert {k: v for k, v in streamed.metrics().items() if k != "wall_s"} == {
        k: v for k, v in kept.metrics().items() if k != "wall_s"
    }
    back = dualarm.Result.load(tmp_path / "log" / "run")
    assert back.arrays.keys() == kept.arrays.keys()
    for k, v in kept.arrays.items():
        np.testing.assert_array_equal(back.arrays[k], v, err_msg=k)
    assert back.estimates == kept.estimates and back.warnings == kept.warnings
    with pytest.raises(dualarm.ResultFileError, match="new or empty folder"):
        dualarm.Simulator(s).run("cmc", progress=False, stream_to=tmp_path / "log")
    # Loaded whole, it saves and loads as any result.
    back.save(tmp_path / "copy" / "x")
    again = dualarm.Result.load(tmp_path / "copy" / "x")
    np.testing.assert_array_equal(again.arrays["time"], kept.arrays["time"])


def test_a_streamed_single_arm_run_keeps_its_estimate_report(tmp_path) -> None:
    import dualarm

    s = dualarm.Scenario.load("single-arm-circle").with_overrides(
        {"trajectory.duration": 12.0, "log.every": 7}
    )
    kept = dualarm.Simulator(s).run(progress=False)
    streamed = dualarm.Simulator(s).run(progress=False, stream_to=tmp_path / "one")
    assert kept.estimates and streamed.estimates == kept.estimates
    assert streamed.warnings == kept.warnings


STREAMED = r"""
import resource, sys
import dualarm

s = dualarm.Scenario.load("paper").with_overrides({"trajectory.duration": float(sys.argv[1])})
dualarm.Simulator(s).run("cmc", progress=False, stream_to=sys.argv[2])
print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024)
"""


def test_a_streamed_run_holds_one_chunk_whatever_its_length(tmp_path) -> None:
    def peak(duration: float) -> float:
        out = subprocess.run(
            [sys.executable, "-c", STREAMED, str(duration), str(tmp_path / f"s{duration}")],
            capture_output=True,
            text=True,
            timeout=600,
            check=True,
        )
        return float(out.stdout)

    # Every tick kept: 120 s would hold about 200 MB of log; streamed, as much as 20 s does.
    short, long = peak(20.0), peak(120.0)
    assert long < short + 25.0, (short, long)
    assert len(list((tmp_path / "s120.0").glob("log-*.npz"))) == 12
