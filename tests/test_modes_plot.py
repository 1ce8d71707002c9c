"""The poles' figure (``dualarm modes --plot``, ``plots.plot_modes``): it draws each mode where
its frequency and damping put it, coloured by the dominant subsystem."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import dualarm
from dualarm import cli
from dualarm.linear import Modes

pytest.importorskip("matplotlib")
from dualarm import plots  # noqa: E402  (after the skip: matplotlib is an optional dependency)

ARGV = ["modes", "paper", "--controller", "pc", "--at", "0.2", "--top", "3"]
SHORT = ["--set", "trajectory.duration=0.3"]


@pytest.fixture(scope="module")
def modes() -> Modes:
    scenario = dualarm.Scenario.load("paper").with_overrides({"trajectory.duration": 0.3})
    return dualarm.linearize(scenario, controller="pc", at=0.2).modes()


def _points(fig) -> dict[str, list[tuple[float, float]]]:
    """Each scatter's (damping, frequency) points, by its legend label."""
    (ax,) = fig.axes
    return {c.get_label(): [tuple(p) for p in c.get_offsets()] for c in ax.collections}


def test_the_points_are_the_modes(modes: Modes) -> None:
    shown = modes.least_damped(len(modes))
    assert modes.integrators > 0
    assert len(shown) == len(modes) - modes.integrators - modes.closure_modes
    points = _points(plots.plot_modes(modes))
    expected: dict[str, list[tuple[float, float]]] = {}
    for mode in shown:
        expected.setdefault(mode.dominant, []).append((mode.damping, mode.frequency_hz))
    assert points.keys() == expected.keys()
    for name, xy in expected.items():
        np.testing.assert_array_equal(np.array(points[name]), np.array(xy), err_msg=name)


def test_top_limits_the_points_to_the_table(modes: Modes) -> None:
    fig = plots.plot_modes(modes, top=3)
    drawn = sorted(p for xy in _points(fig).values() for p in xy)
    assert drawn == sorted((m.damping, m.frequency_hz) for m in modes.least_damped(3))
    title = fig.axes[0].get_title()
    assert f"({modes.integrators} integrators, {modes.closure_modes} closure modes" in title


def test_the_cli_writes_the_figure(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "poles.png"
    assert cli.main([*ARGV, "--plot", str(out), *SHORT]) == 0
    assert out.read_bytes().startswith(b"\x89PNG") and out.stat().st_size > 1000
    assert f"wrote {out}" in capsys.readouterr().out
    # An existing figure is kept unless --force, and refused before the linearisation.
    assert cli.main([*ARGV, "--plot", str(out), *SHORT]) == cli.BAD_INPUT
    assert "exists" in capsys.readouterr().err
    assert cli.main([*ARGV, "--plot", str(out), "--force", *SHORT]) == 0


def test_the_cli_refuses_a_format_it_cannot_write(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert cli.main([*ARGV, "--plot", str(tmp_path / "poles.gif"), *SHORT]) == cli.BAD_INPUT
    assert "use .png, .svg or .pdf" in capsys.readouterr().err
    assert not list(tmp_path.iterdir())
