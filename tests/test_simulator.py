"""The Python surface of the dual-arm runs: Scenario overrides, Simulator, Result, run --set,
reproduce."""

from __future__ import annotations

import json
import tomllib
from pathlib import Path

import numpy as np
import pytest

import dualarm
from dualarm.cli import main
from metric_keys import SHARED, reported_by
from reference import path_ref

# The Table II metrics every dual-arm run reports, beside the shared ones.
DUAL = {
    "internal_force_max_n",
    "internal_moment_max_nm",
    "internal_force_max_excl_step_n",
    "internal_moment_max_excl_step_nm",
    "internal_force_rms_n",
    "internal_moment_rms_nm",
    "eta_force_max_n",
    "eta_moment_max_nm",
    "grasp_force_max_n",
    "grasp_moment_max_nm",
    "arm_clearance_min_m",
    "arm_object_clearance_min_m",
    "arm_support_clearance_min_m",
}


def test_the_declared_metric_keys_are_what_the_runs_need() -> None:
    assert reported_by("vdc") & reported_by("pc") & reported_by("cmc") == SHARED
    assert reported_by("pc") - SHARED == DUAL
    assert reported_by("pc-adaptive") - SHARED == DUAL | {"payload_mass_estimate_final_kg"}
    assert reported_by("cmc") - SHARED == DUAL | {
        "mass_estimate_final_kg",
        "mass_estimate_mean_last2s_kg",
        "mass_estimate_error_pct",
        "mass_converged",
    }
    assert reported_by("vdc") - SHARED == {
        "payload_mass_estimate_final_kg",
        "estimates_on_bounds_final",
    }
    for key, info in dualarm.metric_info().items():
        assert info["unit"] and info["definition"], key


def test_overrides_apply_and_are_validated_naming_the_key() -> None:
    base = dualarm.Scenario.load("paper")
    s = base.with_overrides({"object.mass": 480.0, "controller.kind": "pc"})
    assert s.controller_kind == "pc"
    assert "mass = 480.0" in s.to_toml()
    assert base.controller_kind == "cmc"
    for overrides, key in [
        ({"object.mas": 1.0}, "object"),
        ({"object.mass": -5.0}, "object.mass"),
        ({"object.mass": float("nan")}, "object.mass"),
        ({"controller.kind": "lqr"}, "controller.kind"),
        ({"controller.object.velocity_gain": [1.0, 2.0]}, "controller.object.velocity_gain"),
        ({"arm.joints[9].link.mass": 1.0}, "arm.joints[9].link.mass"),
        ({"nothing.here": 1.0}, "nothing: unknown field"),
    ]:
        with pytest.raises(ValueError, match=key.replace("[", r"\[").replace("]", r"\]")):
            base.with_overrides(overrides)


def test_numpy_values_are_accepted_as_overrides() -> None:
    s = dualarm.Scenario.load("paper").with_overrides(
        {
            "sensors.seed": np.int64(3),
            "object.mass": np.float64(410.0),
            "world.gravity": np.array([0.0, 0.0, -9.8]),
        }
    )
    assert s.seed == 3 and "mass = 410.0" in s.to_toml()


def test_a_too_fast_internal_force_filter_is_refused() -> None:
    with pytest.raises(ValueError, match="controller.object.internal_filter"):
        dualarm.Scenario.load("paper").with_overrides(
            {"controller.object.internal_filter": [2000.0] * 6}
        )


def test_an_indexed_override_reaches_an_array_of_tables() -> None:
    s = dualarm.Scenario.load("paper").with_overrides({"arm.joints[1].link.mass": 30.0})
    arm = dualarm.ArmModel.from_scenario(s, "left")
    assert "30" in s.to_toml()
    assert isinstance(arm, dualarm.ArmModel)


def test_a_short_run_saves_and_loads(tmp_path: Path) -> None:
    s = dualarm.Scenario.load("paper").with_overrides({"trajectory.duration": 0.3})
    result = dualarm.Simulator(s).run(controller="pc", progress=False)
    assert result.controller == "pc" and result.completed
    assert result.arrays["time"].shape == (300,)
    assert result.arrays["true_grasp_wrenches"].shape == (300, 2, 6)
    assert reported_by("pc") <= result.metrics().keys()
    assert "mass_estimate_final_kg" not in result.metrics()
    # Ideal sensors read the true wrenches exactly.
    np.testing.assert_array_equal(
        result.arrays["measured_wrist_wrenches"], result.arrays["true_grasp_wrenches"]
    )
    # The shared `_max_` rule (largest absolute component) and RMS of the norm, from the arrays.
    d = result.arrays["eta"] - result.arrays["eta_opt"]
    m = result.metrics()
    assert m["internal_force_max_n"] == pytest.approx(np.abs(d[:, :3]).max(), rel=1e-12)
    assert m["internal_moment_max_nm"] == pytest.approx(np.abs(d[:, 3:]).max(), rel=1e-12)
    rms = np.sqrt(np.mean(np.sum(d[:, :3] ** 2, axis=1)))
    assert m["internal_force_rms_n"] == pytest.approx(rms, rel=1e-12)
    w = result.arrays["true_grasp_wrenches"]
    assert m["grasp_force_max_n"] == pytest.approx(np.linalg.norm(w[:, :, :3], axis=2).max())
    result.save(tmp_path / "pc")
    back = dualarm.Result.load(tmp_path / "pc")
    assert back.controller == "pc" and back.seed == s.seed
    assert back.version == dualarm.__version__
    np.testing.assert_array_equal(back.arrays["object_position"], result.arrays["object_position"])
    assert back.scenario.to_toml() == s.to_toml()
    meta = json.loads((tmp_path / "pc.json").read_text())
    assert {"format_version", "manifest", "scenario", "metrics"} <= meta.keys()
    assert {"controller", "version", "git_revision", "seed"} <= meta["manifest"].keys()


def test_cli_run_takes_a_controller_and_overrides(tmp_path: Path) -> None:
    out = tmp_path / "run"
    code = main(
        [
            "run",
            "paper",
            "--controller",
            "cmc",
            "--set",
            "trajectory.duration=0.2",
            "--set",
            "object.mass=420.0",
            "--out",
            str(out),
        ]
    )
    assert code == 0
    metrics = json.loads((out / "metrics.json").read_text())
    assert reported_by("cmc") <= metrics.keys()
    meta = json.loads((out / "run.json").read_text())
    assert meta["manifest"]["controller"] == "cmc" and "mass = 420.0" in meta["scenario"]
    assert metrics["true_mass_kg"] == 420.0


def test_reproduce_writes_table_ii_and_the_reductions(tmp_path: Path) -> None:
    out = tmp_path / "repro"
    assert main(["reproduce", "--out", str(out), "--no-plots"]) == 0
    summary = json.loads((out / "metrics.json").read_text())
    runs = {"pc", "pc-adaptive", "pc_no_model", "cmc"}
    assert runs | {"reduction_pct", "table_ii", "paper", "wall_s", "variants"} <= summary.keys()
    assert summary["variants"]["pc-adaptive"]["controller"] == "pc-adaptive"
    assert summary["variants"]["pc_no_model"]["overrides"] == {"controller.pc.payload": "none"}
    pc, adaptive, cmc = summary["pc"], summary["pc-adaptive"], summary["cmc"]
    for name, key in [
        ("position", "position_error_max_m"),
        ("orientation", "orientation_error_max_deg"),
        ("internal_force", "internal_force_max_n"),
        ("internal_moment", "internal_moment_max_nm"),
    ]:
        assert summary["reduction_pct"][name] == pytest.approx(100 * (1 - cmc[key] / pc[key]))
        assert summary["reduction_pct_vs_pc-adaptive"][name] == pytest.approx(
            100 * (1 - cmc[key] / adaptive[key])
        )
    # What this implementation achieves against both baselines (docs/results.md).
    for base in (pc, adaptive):
        for key in [
            "internal_moment_max_nm",
            "internal_moment_rms_nm",
            "orientation_error_rms_deg",
        ]:
            assert cmc[key] < base[key], key
        assert cmc["internal_force_rms_n"] < 0.7 * base["internal_force_rms_n"]
    # The paper's PC does not learn the object: it sags under the path (1.03 mm mean z error after
    # the step, CMC −0.12 mm); with no object model at all the sag is several times larger.
    assert pc["position_error_z_mean_motion_m"] > 5 * abs(cmc["position_error_z_mean_motion_m"])
    assert cmc["mass_estimate_error_pct"] == pytest.approx(-1.71, abs=0.5)
    no_model = summary["pc_no_model"]
    assert no_model["position_error_max_m"] > 3 * pc["position_error_max_m"]
    assert "mass_converged" in cmc and "mass_converged" not in pc
    assert (
        "payload_mass_estimate_final_kg" in adaptive and "payload_mass_estimate_final_kg" not in pc
    )
    rows = {r["metric"]: r for r in summary["table_ii"]}
    row = rows["internal_moment_max_nm"]
    assert row["cmc"] == cmc["internal_moment_max_nm"] and row["paper_reduction_pct"] == 89.4
    assert rows["position_error_max_m"]["pc"] == pytest.approx(1e3 * pc["position_error_max_m"])
    table = (out / "table_ii.md").read_text()
    assert "| position, max | mm |" in table and "PC-adaptive" in table
    paper = summary["paper"]
    assert paper["cmc_position_error_max_m_as_read"] == 0.547e-3
    assert paper["table_ii_as_printed"]["cmc"]["position_error_max_m"] == 0.547e-4
    assert (out / "pc.npz").exists() and (out / "cmc.json").exists()
    assert (out / "pc-adaptive.npz").exists() and (out / "pc_no_model.json").exists()
    assert not (out / "pc_adaptive.json").exists()
    assert rows["internal_force_rms_n"]["reduction_vs_pc-adaptive_pct"] == pytest.approx(
        100 * (1 - cmc["internal_force_rms_n"] / adaptive["internal_force_rms_n"])
    )


def test_ctrl_c_stops_a_run_and_keeps_what_was_computed(ctrl_c_handled) -> None:
    import _thread
    import threading

    timer = threading.Timer(0.5, _thread.interrupt_main)
    timer.start()
    try:
        # A 60 s run: the interrupt at 0.5 s lands mid-run however fast the machine is.
        long = dualarm.Scenario.load("paper").with_overrides({"trajectory.duration": 60.0})
        result = dualarm.Simulator(long).run(controller="cmc", progress=False)
    finally:
        timer.cancel()
    n = len(result.arrays["time"])
    assert not result.completed
    assert 0 < n < 60000
    assert result.arrays["object_position"].shape == (n, 3)
    assert np.isfinite(result.metrics()["position_error_max_m"])


def test_run_many_matches_each_run_alone_and_keeps_the_order() -> None:
    base = dualarm.Scenario.load("paper").with_overrides({"trajectory.duration": 2.5})
    variants = [base.with_overrides({"object.mass": m}) for m in (300.0, 402.726, 500.0)]
    together = dualarm.run_many(variants, controller="cmc", workers=2)
    assert [r.scenario_toml for r in together] == [v.to_toml() for v in variants]
    for variant, result in zip(variants, together, strict=True):
        alone = dualarm.Simulator(variant).run(controller="cmc", progress=False)
        assert result.completed and result.arrays.keys() == alone.arrays.keys()
        for name, array in alone.arrays.items():
            np.testing.assert_array_equal(result.arrays[name], array, err_msg=name)
    # The masses differ, so the runs do: the order of the results is the order given.
    masses = [r.metrics()["true_mass_kg"] for r in together]
    assert masses == pytest.approx([300.0, 402.726, 500.0])
    with pytest.raises(ValueError, match="workers"):
        dualarm.run_many(variants, workers=0)


WAYPOINT_LIST = [
    [1.0, 0.0, 1.5, 1.05],
    [4.0, 0.0, 1.5, 1.30],
    [7.0, 0.0, 1.3, 1.30],
    [10.0, 0.0, 1.5, 1.05],
]
WAYPOINTS = f"""
extends = "paper"
[trajectory]
kind = "waypoints"
duration = 11.0
waypoints = {WAYPOINT_LIST}
"""


def test_a_waypoint_path_runs_under_both_controllers() -> None:
    scenario = dualarm.Scenario.from_toml(WAYPOINTS)
    assert scenario.motion_start == 1.0
    for kind in ("pc", "cmc"):
        result = dualarm.Simulator(scenario).run(controller=kind, progress=False)
        a, m = result.arrays, result.metrics()
        assert result.completed and len(a["time"]) == 11000
        # The logged desired path is the minimum-jerk reference, written here from its formula.
        np.testing.assert_allclose(
            a["desired_object_position"],
            path_ref.minimum_jerk(WAYPOINT_LIST, a["time"]),
            atol=1e-12,
        )
        # Measured: 1.82 mm (PC) and 0.86 mm (CMC) maximum, 0.88 and 0.53 mm RMS; no saturation.
        assert m["position_error_max_m"] < 3e-3, (kind, m["position_error_max_m"])
        assert m["valve_saturation_fraction"] == 0.0
    # The lift and the descent excite the mass: measured 395.6 kg of 402.726 kg.
    assert abs(m["mass_estimate_final_kg"] / 402.726 - 1.0) < 0.02


def test_ctrl_c_stops_run_many_and_keeps_what_was_computed(ctrl_c_handled) -> None:
    import _thread
    import threading

    long = dualarm.Scenario.load("paper").with_overrides({"trajectory.duration": 60.0})
    timer = threading.Timer(0.5, _thread.interrupt_main)
    timer.start()
    try:
        results = dualarm.run_many([long, long, long], controller="cmc", workers=2)
    finally:
        timer.cancel()
    assert len(results) == 3 and not any(r.completed for r in results)
    ticks = [len(r.arrays["time"]) for r in results]
    # The two runs in progress stop at their next chunk; the third never starts.
    assert ticks[0] > 0 and ticks[1] > 0 and max(ticks) < 60000, ticks
    assert ticks[2] == 0, ticks


def test_under_a_compliant_grasp_cmc_holds_where_the_adaptive_pc_rings_up() -> None:
    # docs/results.md, "The compliant grasp variant": the ring-up is the adaptive PC's, whose
    # payload estimates chase the grasp's oscillation. The springs need a step of 0.125 ms (CMC's
    # metrics there within 1e-4 of 62.5 µs). Measured: CMC 3.7 mm, 414 N, no saturation, 396.5 kg;
    # PC-adaptive 31.9 mm, 3461 N, 7.4 % saturated. The ring-up's size is chaotic: it changes with
    # the step (62.5 µs: 19 mm, 6615 N, 4.4 %) and with round-off (libm's sines gave 25 mm, 6794 N,
    # 6.2 %), so its force is bounded at 5 times CMC's, below the 8.4 times the least of those gave;
    # a PC-adaptive that held would stay near the paper's PC, 512 N.
    compliant = dualarm.Scenario.load("paper").with_overrides(
        {"grasp.kind": "compliant", "plant.integrator_step": 1.25e-4}
    )
    cmc = dualarm.Simulator(compliant).run(controller="cmc", progress=False).metrics()
    pc = dualarm.Simulator(compliant).run(controller="pc-adaptive", progress=False).metrics()
    assert cmc["position_error_max_m"] < 8e-3 and cmc["valve_saturation_fraction"] == 0.0
    assert cmc["internal_force_max_n"] < 500.0 and abs(cmc["mass_estimate_error_pct"]) < 2.5
    assert pc["position_error_max_m"] > 4 * cmc["position_error_max_m"]
    assert pc["internal_force_max_n"] > 5 * cmc["internal_force_max_n"]
    assert pc["valve_saturation_fraction"] > 0.02


def test_a_result_saved_before_internal_wrench_excess_was_logged_still_loads(
    tmp_path: Path,
) -> None:
    s = dualarm.Scenario.load("paper").with_overrides({"trajectory.duration": 0.05})
    result = dualarm.Simulator(s).run(controller="cmc", progress=False)
    result.save(tmp_path / "new")
    old = dict(result.arrays)
    del old["internal_wrench_excess"]
    np.savez_compressed(tmp_path / "old.npz", **old)
    (tmp_path / "old.json").write_text((tmp_path / "new.json").read_text())
    back = dualarm.Result.load(tmp_path / "old")
    np.testing.assert_array_equal(
        back.arrays["internal_wrench_excess"], result.arrays["internal_wrench_excess"]
    )


def test_the_single_arm_counts_the_estimates_left_on_their_bounds_and_knows_its_payload() -> None:
    # Bounds a hair around the nominal values: the adaptation reaches many of them in 0.3 s.
    s = dualarm.Scenario.load("single-arm-circle").with_overrides(
        {
            "trajectory.duration": 0.3,
            "controller.adaptation.inertia_bounds": [0.9999, 1.0001],
            "controller.adaptation.friction_bounds": [0.9999, 1.0001],
        }
    )
    result = dualarm.Simulator(s).run("vdc", progress=False)
    on_bounds = 0
    for name, e in result.estimates.items():
        final = result.arrays[name][-1].ravel()
        lower, upper = np.asarray(e["lower"]), np.asarray(e["upper"])
        assert lower.size == final.size == result.arrays[name][0].size, name
        on = (upper > lower) & ((final <= lower) | (final >= upper))
        on_bounds += int(on.sum())
    m = result.metrics()
    assert on_bounds > 10
    assert m["estimates_on_bounds_final"] == on_bounds
    assert type(m["estimates_on_bounds_final"]) is int
    table = tomllib.loads(s.to_toml())
    share = table["single_arm"]["payload_share"]
    assert m["true_mass_kg"] == pytest.approx(table["object"]["mass"] * share, rel=1e-12)
    info = dualarm.metric_info()["estimates_on_bounds_final"]
    assert info["runs"] == ["vdc"] and info["unit"] == "1"


def test_channels_are_declared_with_shape_unit_and_meaning() -> None:
    info = dualarm.channel_info()
    assert info["true_grasp_wrenches"] == [
        {
            "shape": [2, 6],
            "unit": "N, N·m",
            "description": info["true_grasp_wrenches"][0]["description"],
            "runs": ["pc", "pc-adaptive", "cmc"],
        }
    ]
    assert [(d["shape"], d["runs"]) for d in info["pressures"]] == [
        ([7, 2], ["vdc"]),
        ([2, 7, 2], ["pc", "pc-adaptive", "cmc"]),
    ]
    # Declared once for both kinds of run; one number per tick has the shape ().
    everyone = ["vdc", "pc", "pc-adaptive", "cmc"]
    assert [(d["shape"], d["runs"]) for d in info["position_error"]] == [([3], everyone)]
    assert [(d["shape"], d["runs"]) for d in info["time"]] == [([], everyone)]
    for scenario, controller, arms in [("paper", "cmc", (2,)), ("single-arm-circle", "vdc", ())]:
        s = dualarm.Scenario.load(scenario).with_overrides({"trajectory.duration": 0.01})
        run = dualarm._core.Run(s, controller)
        run.advance(10)
        arrays = run.log_arrays()
        assert arrays["time"].shape == (10,)
        assert arrays["pressures"].shape == (10, *arms, 7, 2)
        # The rows as logged, arm by arm: the first arm's joint angles are the run's first 7.
        assert arrays["joint_angles"].shape == (10, *arms, 7)
        for name, declared in run.channel_info().items():
            shape, unit, description = declared["shape"], declared["unit"], declared["description"]
            assert arrays[name].shape == (10, *shape), name
            assert unit and description, name
            assert declared in [
                {k: d[k] for k in ("shape", "unit", "description")} for d in info[name]
            ], name
