"""Every number the public API hands back is a numpy array (or a scalar): no lists of floats.

The high-level surface is called on real inputs and its results walked, dictionaries and tuples
included; the low-level functions, which the reference tests call, are held to it through their
stubs (test_stubs.py keeps the stubs equal to the bindings). A list of numbers is allowed only
where it is metadata: a channel's shape."""

from __future__ import annotations

import ast
import inspect
import numbers
from pathlib import Path

import numpy as np
import pytest

import dualarm
import dualarm._core as core

STUBS = Path(__file__).resolve().parent.parent / "python/dualarm/_core.pyi"


def _lists_of_numbers(value: object, where: str) -> list[str]:
    """The places inside `value` that hold a list or tuple of numbers."""
    if isinstance(value, dict):
        found = []
        for k, v in value.items():
            if k != "shape":  # a channel's shape, like ndarray.shape
                found += _lists_of_numbers(v, f"{where}[{k!r}]")
        return found
    if isinstance(value, (list, tuple)):
        if value and all(isinstance(v, numbers.Number) and not isinstance(v, bool) for v in value):
            return [where]
        found = []
        for i, v in enumerate(value):
            found += _lists_of_numbers(v, f"{where}[{i}]")
        return found
    return []


@pytest.fixture(scope="module")
def calls() -> dict[str, object]:
    """The result of every public method of the high-level classes, by `Class.method`."""
    s = dualarm.Scenario.load("paper").with_overrides({"trajectory.duration": 0.01})
    arm = dualarm.ArmModel.from_scenario(s)
    q = arm.posture
    plant = dualarm.Plant(s)
    plant.step(np.zeros((2, 7)))
    run = core.Run(s, "cmc")
    run.advance(5)
    result = dualarm.Simulator(s).run("cmc", progress=False)
    params = dualarm.CylinderParams()
    out = {
        "ArmModel.limits": arm.limits,
        "ArmModel.posture": q,
        "ArmModel.cylinder_joints": arm.cylinder_joints,
        "ArmModel.forward_kinematics": arm.forward_kinematics(q),
        "ArmModel.body_poses": arm.body_poses(q),
        "ArmModel.jacobian": arm.jacobian(q),
        "ArmModel.mass_matrix": arm.mass_matrix(q),
        "ArmModel.inverse_dynamics": arm.inverse_dynamics(q, q * 0, q * 0),
        "ArmModel.gravity": arm.gravity(q),
        "ArmModel.cylinder_lengths": arm.cylinder_lengths(q),
        "ArmModel.cylinder_length_rates": arm.cylinder_length_rates(q, q * 0 + 0.1),
        "ArmModel.cylinder_strokes": arm.cylinder_strokes(q),
        "ArmModel.description": arm.description(),
        "Plant.measurements": plant.measurements(),
        "Plant.get_state": plant.get_state(),
        "Plant.true_outputs": plant.true_outputs(),
        "Run.log_arrays": run.log_arrays(),
        "Run.channel_info": run.channel_info(),
        "Run.estimate_bounds": core.Run(
            dualarm.Scenario.load("single-arm-circle"), "vdc"
        ).estimate_bounds(),
        "Run.metrics": run.metrics(),
        "Run.agent_view": run.agent_view(),
        "Run.snapshot": run.snapshot().vector,
        "Snapshot.vector": run.snapshot().vector,
        "Snapshot.names": run.snapshot().names,
        "Snapshot.discrete": run.snapshot().discrete,
        "Snapshot.with_vector": run.snapshot().with_vector(run.snapshot().vector).vector,
        "Snapshot.bits": run.snapshot().bits(),
        "Snapshot.with_bits": run.snapshot().with_bits(*run.snapshot().bits()).vector,
        "Scenario.design_report": s.design_report(samples=5),
        "Result.metrics": result.metrics(),
        "Result.manifest": result.manifest(),
        "Result.arrays": result.arrays,
        "CylinderParams.to_dict": params.to_dict(),
        "cylinder_derivative": core.cylinder_derivative(
            params, [5e6, 5e6, 0, 0, 0, 0, 0], 0.2, 0.0, 0.1
        ),
        "simulate_cylinder": vars(dualarm.simulate_cylinder(np.zeros(5), dt=1e-3)),
        "channel_info": dualarm.channel_info(),
        "metric_info": dualarm.metric_info(),
        "scenario_keys": dualarm.scenario_keys(),
    }
    return out


def test_the_high_level_api_returns_arrays(calls) -> None:
    found = [place for name, value in calls.items() for place in _lists_of_numbers(value, name)]
    assert found == []
    # The walk does look: the arrays are there, with the shapes the API documents.
    assert calls["ArmModel.cylinder_strokes"].shape == (3,)
    assert calls["ArmModel.cylinder_joints"].tolist() == [1, 3, 5]
    assert calls["ArmModel.description"]["masses"].shape == (13,)
    lower, upper = calls["Run.estimate_bounds"]["body_estimates"]
    assert lower.shape == upper.shape == (13, 13)
    assert _lists_of_numbers({"a": [[1.0, 2.0]]}, "x") == ["x['a'][0]"]


def test_every_public_method_of_the_classes_is_walked(calls) -> None:
    walked = {name.split(".")[1] for name in calls if "." in name}
    for cls in (dualarm.ArmModel, dualarm.Plant, core.Run, core.Snapshot):
        methods = {
            n
            for n, m in inspect.getmembers(cls)
            if not n.startswith("_") and (callable(m) or isinstance(m, property))
        }
        # Constructors, actions and text are not numbers.
        skip = {"load", "from_scenario", "arm", "to_urdf", "step", "set_state", "advance"}
        skip |= {"clear_log", "lumped"}
        skip |= {"controller", "error", "finished", "ticks", "total_ticks", "time", "wall_s"}
        skip |= {"true_mass", "warnings", "control_period", "restore", "tick"}
        skip |= {"set_residual", "hold_valves", "release_valves"}
        assert methods - skip - walked == set(), cls.__name__


def test_no_stub_declares_a_list_of_numbers_as_a_return() -> None:
    bad = []
    for node in ast.walk(ast.parse(STUBS.read_text())):
        if isinstance(node, ast.FunctionDef) and node.returns is not None:
            text = ast.unparse(node.returns)
            if "list[float]" in text or "list[int]" in text or "tuple[float" in text:
                bad.append(f"{node.name} -> {text}")
    assert bad == []
