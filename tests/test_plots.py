"""The figures draw the logged data they claim to, without pyplot's global state."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import dualarm

pytest.importorskip("matplotlib")
from dualarm import plots  # noqa: E402  (after the skip: matplotlib is an optional dependency)


@pytest.fixture(scope="module")
def runs() -> dict[str, dualarm.Result]:
    scenario = dualarm.Scenario.load("paper").with_overrides(
        {"trajectory.duration": 3.0, "trajectory.hold": 1.5}
    )
    kinds = ("pc", "pc-adaptive", "cmc")
    return {k: dualarm.Simulator(scenario).run(controller=k, progress=False) for k in kinds}


def lines(ax: object) -> list[np.ndarray]:
    """The data drawn on `ax`, without the velocity step's marker."""
    drawn = ax.get_lines()  # type: ignore[attr-defined]
    return [np.asarray(line.get_ydata()) for line in drawn if line.get_gid() != "velocity step"]


def test_fig7_draws_both_runs_errors_in_mm_and_degrees(runs, tmp_path: Path) -> None:
    pc, cmc = runs["pc"].arrays, runs["cmc"].arrays
    fig = plots.plot_fig7(pc, cmc, tmp_path / "fig7.png", hold=1.5)
    position, orientation = (lines(a) for a in fig.axes)
    for k in range(3):
        np.testing.assert_array_equal(position[2 * k], 1e3 * pc["position_error"][:, k])
        np.testing.assert_array_equal(position[2 * k + 1], 1e3 * cmc["position_error"][:, k])
        np.testing.assert_array_equal(orientation[2 * k], pc["orientation_error_deg"][:, k])
        np.testing.assert_array_equal(orientation[2 * k + 1], cmc["orientation_error_deg"][:, k])
    # The shading follows the scenario's hold, not the paper's 2 s.
    hold_patch = fig.axes[0].patches[0]
    assert hold_patch.get_x() == 0.0 and hold_patch.get_width() == pytest.approx(1.5)
    # As the paper draws them: PC solid, CMC dashed, the velocity step marked at the hold's end.
    drawn = fig.axes[0].get_lines()
    step = [line for line in drawn if line.get_gid() == "velocity step"]
    assert len(step) == 1 and list(step[0].get_xdata()) == [1.5, 1.5]
    styles = [line.get_linestyle() for line in drawn if line.get_gid() != "velocity step"]
    assert styles == ["-", "--"] * 3
    assert (tmp_path / "fig7.png").stat().st_size > 10_000


def test_fig8_draws_the_norms_of_eta_minus_eta_opt(runs) -> None:
    fig = plots.plot_fig8(runs["pc"].arrays, runs["cmc"].arrays)
    force, moment = (lines(a) for a in fig.axes)
    for drawn_f, drawn_m, kind in zip(force, moment, ("pc", "cmc"), strict=True):
        a = runs[kind].arrays
        d = a["eta"] - a["eta_opt"]
        np.testing.assert_array_equal(a["internal_wrench_excess"], d)
        np.testing.assert_allclose(drawn_f, np.sqrt((d[:, :3] ** 2).sum(1)), rtol=1e-14)
        np.testing.assert_allclose(drawn_m, np.sqrt((d[:, 3:] ** 2).sum(1)), rtol=1e-14)


def test_fig9_and_the_run_figure_draw_the_mass_estimates(runs, tmp_path: Path) -> None:
    cmc = runs["cmc"].arrays
    fig = plots.plot_fig9(cmc, 402.726)
    drawn = lines(fig.axes[0])
    np.testing.assert_array_equal(drawn[0], cmc["mass_estimate"])
    assert drawn[1][0] == 402.726
    adaptive = runs["pc-adaptive"].arrays
    one = runs["pc-adaptive"].plot(tmp_path / "run.png")  # plot_dual_arm: the run's mass and hold
    np.testing.assert_array_equal(lines(one.axes[3])[0], adaptive["payload_mass_estimates"].sum(1))
    assert lines(one.axes[3])[1][0] == 402.726
    assert one.axes[0].patches[0].get_width() == pytest.approx(1.5)
    assert (tmp_path / "run.png").stat().st_size > 10_000


def test_the_figures_leave_pyplot_and_the_backend_alone() -> None:
    # In a fresh interpreter: here pytest or matplotlib.get_backend() may import pyplot already.
    script = """
import sys
import dualarm
from dualarm import plots
scenario = dualarm.Scenario.load("paper").with_overrides({"trajectory.duration": 0.05})
result = dualarm.Simulator(scenario).run(controller="cmc", progress=False)
plots.plot_dual_arm(result.arrays, 402.726, "cmc")
plots.plot_fig7(result.arrays, result.arrays)
assert "matplotlib.pyplot" not in sys.modules, "pyplot was imported"
"""
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr


def test_cli_run_writes_a_figure_for_a_dual_arm_run(tmp_path: Path) -> None:
    from dualarm.cli import main

    out = tmp_path / "r"
    args = ["run", "paper", "--controller", "cmc", "--set", "trajectory.duration=0.5"]
    assert main([*args, "--out", str(out)]) == 0
    assert (out / "run.png").stat().st_size > 10_000


def test_fig9_draws_the_wrist_estimators_mass_beside_cmcs() -> None:
    t = np.linspace(0.0, 12.0, 121)
    cmc = {"time": t, "mass_estimate": 300.0 + 8.0 * t}
    wrist = {"time": t, "mass_estimate": np.full_like(t, 402.0)}
    fig = plots.plot_fig9(cmc, 402.726, wrist=wrist)
    lines = {line.get_label(): line for line in fig.axes[0].get_lines()}
    assert np.array_equal(
        lines["estimate (CMC, wrist estimator)"].get_ydata(), wrist["mass_estimate"]
    )
    assert np.array_equal(lines["estimate (CMC)"].get_ydata(), cmc["mass_estimate"])
