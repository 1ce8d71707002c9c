"""Every number of the built-in scenarios (and of a waypoint path), set to a bad value: loading
either fails with a ValueError that names the key (or a table holding it), or the scenario loads
and then the plant, the design report and a run of each controller kind either start or fail
with a ValueError that names a scenario key. A later failure may name another key than the one
overridden: it is a consequence of the whole description (the path's start out of the arm's
reach names the path; a singular rest state names the arms). Nothing panics across the FFI
boundary (a PanicException is a BaseException, not a ValueError) and nothing aborts the process.
"""

from __future__ import annotations

import math
import re
import tomllib
from collections.abc import Iterator

import numpy as np
import pytest

import dualarm
from dualarm import _core


def numeric_leaves(table: object, prefix: str = "") -> Iterator[tuple[str, object]]:
    """(dotted key, value) of every number and every array of numbers, in the override syntax."""
    if isinstance(table, dict):
        for key, value in table.items():
            yield from numeric_leaves(value, f"{prefix}.{key}" if prefix else key)
    elif isinstance(table, list) and table and all(isinstance(x, (dict, list)) for x in table):
        # Arrays of tables and arrays of rows (waypoints), entry by entry.
        for i, value in enumerate(table):
            yield from numeric_leaves(value, f"{prefix}[{i}]")
    elif isinstance(table, bool):
        return
    elif isinstance(table, (int, float)) or (
        isinstance(table, list)
        and table
        and all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in table)
    ):
        yield prefix, table


def bad_values(value: object) -> list[object]:
    if isinstance(value, list):
        return [
            [math.nan, *value[1:]],
            value[:-1],
            [*value, 1.0],
            [0.0] * len(value),
            [1e12] * len(value),
            [-x for x in value],
        ]
    assert isinstance(value, (int, float))
    values: list[object] = [0.0, -abs(value) - 1.0, math.nan, math.inf, 1e9 * (abs(value) + 1.0)]
    if isinstance(value, int):
        values = [int(v) if math.isfinite(v) else v for v in values]  # type: ignore[arg-type]
    return values


def names_key(message: str, key: str) -> bool:
    """The message names `key`, a table holding it below the top level (`object.grasp_left` for
    `object.grasp_left.xyz`; `sensors` alone for `sensors.force_bias` is too vague), or the array
    holding an entry (`trajectory.waypoints` for `trajectory.waypoints[0]`)."""
    parts = key.split(".")
    names = [".".join(parts[:n]) for n in range(len(parts), min(2, len(parts)) - 1, -1)]
    names.append(re.sub(r"\[\d+\]$", "", key))
    return any(name in message for name in names)


KEY = re.compile(r"^[a-z_]+(\[\d+\])?\.[a-z_]")

WAYPOINTS = {
    "trajectory.kind": "waypoints",
    "trajectory.waypoints": [[0.5, 0.0, 1.5, 1.05], [3.0, 0.0, 1.5, 1.2]],
}


@pytest.mark.parametrize("name", ["paper", "single-arm-circle", "waypoints"])
def test_every_bad_number_is_a_named_value_error_or_a_run(name: str) -> None:
    if name == "waypoints":
        base = dualarm.Scenario.load("paper").with_overrides(WAYPOINTS)
    else:
        base = dualarm.Scenario.load(name)
    kinds = ["vdc"] if name == "single-arm-circle" else ["pc", "cmc"]
    leaves = list(numeric_leaves(tomllib.loads(base.to_toml())))
    assert len(leaves) > 150, "the walk missed most of the scenario"
    problems = []
    rejected = started = 0
    for key, value in leaves:
        for bad in bad_values(value):
            try:
                scenario = base.with_overrides({key: bad})
            except ValueError as e:
                rejected += 1
                if not names_key(str(e), key):
                    problems.append(f"{key} = {bad}: error does not name it: {e}")
                continue
            except BaseException as e:  # noqa: BLE001 - a panic is what this test looks for
                problems.append(f"{key} = {bad}: load raised {type(e).__name__}: {e}")
                continue
            uses = {
                "plant": lambda s=scenario: _core.Plant(s),
                "design report": lambda s=scenario: s.design_report(samples=3),
            }
            for kind in kinds:
                uses[kind] = lambda s=scenario, k=kind: _core.Run(s, k).advance(30)
            for use, call in uses.items():
                try:
                    call()
                    started += 1
                except ValueError as e:
                    if not KEY.match(str(e)):
                        problems.append(f"{key} = {bad}: {use}: error names no key: {e}")
                except BaseException as e:  # noqa: BLE001
                    problems.append(f"{key} = {bad}: {use} raised {type(e).__name__}: {e}")
    assert not problems, "\n".join(problems)
    # Both branches are exercised: most bad numbers are refused, some are merely unusual.
    print(f"{name}: {rejected} refused on load, {started} uses started")
    assert rejected > 500 and started > 200, (rejected, started)


def test_an_absurdly_long_run_is_refused_naming_its_duration() -> None:
    long = dualarm.Scenario.load("paper").with_overrides({"trajectory.duration": 1e13})
    with pytest.raises(ValueError, match=r"trajectory\.duration: .*log of .* rows needs"):
        _core.Run(long)


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("q", np.full((2, 7), np.nan)),
        ("qd", np.full((2, 7), np.inf)),
        ("object_position", np.array([0.0, np.nan, 0.0])),
        ("object_twist", np.full(6, np.nan)),
        ("object_quaternion", np.zeros(4)),
    ],
)
def test_set_state_refuses_a_non_finite_state_naming_the_field(
    field: str, value: np.ndarray
) -> None:
    plant = _core.Plant(dualarm.Scenario.load("paper"))
    state = plant.get_state()
    before = plant.get_state()["q"].copy()
    state[field] = value
    with pytest.raises(ValueError, match=rf"^{field}: must be finite"):
        plant.set_state(state)
    # The refused state left the plant as it was.
    np.testing.assert_array_equal(plant.get_state()["q"], before)


def test_arm_model_refuses_wrong_shapes_and_names() -> None:
    arm = _core.ArmModel.load("paper")
    calls = [
        lambda: arm.forward_kinematics(np.zeros(6)),
        lambda: arm.jacobian(np.zeros(8)),
        lambda: arm.jacobian(np.zeros(7), frame="tool"),
        lambda: arm.mass_matrix(np.zeros((7, 1))),
        lambda: arm.inverse_dynamics(np.zeros(7), np.zeros(7), np.zeros(6)),
        lambda: arm.cylinder_length_rates(np.zeros(7), np.zeros(3)),
        lambda: _core.ArmModel.load("paper", arm="middle"),
    ]
    for call in calls:
        with pytest.raises((ValueError, TypeError)):
            call()


@pytest.mark.parametrize("name", ["paper", "single-arm-circle"])
def test_a_path_out_of_reach_is_refused_naming_the_trajectory(name: str) -> None:
    far = dualarm.Scenario.load(name).with_overrides({"trajectory.radius": 4.0})
    with pytest.raises(ValueError, match=r"^trajectory\.centre: the path's start.*out of reach"):
        _core.Run(far)


def test_set_state_normalises_huge_and_tiny_quaternions_and_checks_the_time() -> None:
    plant = _core.Plant(dualarm.Scenario.load("paper"))
    state = plant.get_state()
    for scale in (1e200, 1e-200):
        state["object_quaternion"] = np.array([scale, scale, 0.0, 0.0])
        plant.set_state(state)
        h = np.sqrt(0.5)
        np.testing.assert_allclose(plant.get_state()["object_quaternion"], [h, h, 0, 0], atol=1e-15)
    for time, message in ((np.nan, "time: must be finite"), ("abc", "time: must be a number")):
        state["time"] = time
        with pytest.raises(ValueError, match=message):
            plant.set_state(state)
