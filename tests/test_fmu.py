"""The FMUs of docs/fmi.md, checked with fmpy: they validate, the plant FMU driven by a CMC run's
logged valve commands reproduces that run, the plant and controller FMUs in a master loop
reproduce the closed loop, FMU states continue bit for bit, errors are logged and survived, and
both FMUs run where only fmpy is installed."""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap
import time
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave, defaultCallbacks, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE
from fmpy.validation import validate_fmu

import dualarm

ARMS, JOINTS = 2, 7
VALVES = [f"arm{i}.J{j}.valve" for i in (1, 2) for j in range(1, JOINTS + 1)]
WRENCH = ["Fx", "Fy", "Fz", "Mx", "My", "Mz"]
XYZ = ["x", "y", "z"]


def joint_names(field: str) -> list[str]:
    return [f"arm{i}.J{j}.{field}" for i in (1, 2) for j in range(1, JOINTS + 1)]


#: The controller FMU's sensor monitor flags (0 consistent, 1 encoder replaced, 2 stroke).
FLAGS = joint_names("sensor_flag")
WRIST_FLAGS = [f"arm{i}.wrist.sensor_flag" for i in (1, 2)]


#: The sensor readings, the controller FMU's inputs (arm by arm, as docs/fmi.md lists them).
READINGS = [
    name
    for i in (1, 2)
    for name in [
        f"arm{i}.J{j}.{field}"
        for j in range(1, JOINTS + 1)
        for field in ("angle", "stroke", "p_a", "p_b")
    ]
    + [f"arm{i}.wrist.{a}" for a in WRENCH]
]


class Slave:
    """One FMU instance under fmpy, its logger's messages kept."""

    def __init__(self, fmu: Path, folder: Path, name: str, logging: bool = False) -> None:
        self.description = read_model_description(fmu)
        self.vr = {v.name: v.valueReference for v in self.description.modelVariables}
        self.dt = float(self.description.defaultExperiment.stepSize)
        self.messages: list[tuple[int, str]] = []

        def log(_env: object, _name: bytes, status: int, _category: bytes, text: bytes) -> None:
            self.messages.append((status, text.decode()))

        # Kept on the instance: the library calls them for as long as it lives.
        self._logger = fmi2CallbackLoggerTYPE(log)
        self._callbacks = fmi2CallbackFunctions()
        self._callbacks.logger = self._logger
        self._callbacks.allocateMemory = defaultCallbacks.allocateMemory
        self._callbacks.freeMemory = defaultCallbacks.freeMemory
        self.slave = FMU2Slave(
            guid=self.description.guid,
            unzipDirectory=extract(fmu, folder / name),
            modelIdentifier=self.description.coSimulation.modelIdentifier,
            instanceName=name,
        )
        self.slave.instantiate(callbacks=self._callbacks, loggingOn=logging)
        self.time = 0.0

    def start(self, parameters: dict[str, float] | None = None) -> None:
        self.slave.setupExperiment(startTime=0.0)
        self.slave.enterInitializationMode()
        for name, value in (parameters or {}).items():
            self.slave.setReal([self.vr[name]], [value])
        self.slave.exitInitializationMode()

    def get(self, names: list[str]) -> np.ndarray:
        return np.array(self.slave.getReal([self.vr[n] for n in names]))

    def set(self, names: list[str], values: np.ndarray) -> None:
        self.slave.setReal([self.vr[n] for n in names], [float(x) for x in values])

    def step(self, periods: int = 1) -> None:
        self.slave.doStep(self.time, periods * self.dt)
        self.time += periods * self.dt

    def errors(self) -> list[str]:
        return [text for status, text in self.messages if status >= 3]

    def close(self) -> None:
        self.slave.terminate()
        self.slave.freeInstance()


@pytest.fixture(scope="module")
def fmus(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """The plant and the CMC controller FMUs of paper."""
    folder = tmp_path_factory.mktemp("fmus")
    scenario = dualarm.Scenario.load("paper")
    return {
        "plant": scenario.to_fmu(folder / "plant.fmu"),
        "cmc": scenario.to_fmu(folder / "cmc.fmu", "cmc"),
    }


@pytest.fixture(scope="module")
def cmc_run() -> dualarm.Result:
    """The whole paper run under CMC (12 s)."""
    return dualarm.Simulator("paper").run("cmc", progress=False)


def test_both_fmus_validate_and_list_the_issue_s_variables(fmus):
    for kind, fmu in fmus.items():
        assert validate_fmu(str(fmu)) == [], kind
    plant = {v.name: v for v in read_model_description(fmus["plant"]).modelVariables}
    assert [plant[n].causality for n in VALVES] == ["input"] * 14
    for n in READINGS + [f"object.position.{a}" for a in XYZ] + ["object.internal_wrench.Fx"]:
        assert plant[n].causality == "output", n
    # Cylinders at J2, J4, J6 (m), vanes elsewhere (rad).
    assert [plant[f"arm1.J{j}.stroke"].unit for j in range(1, 8)] == ["rad", "m"] * 3 + ["rad"]
    assert plant["object.mass"].causality == "parameter" and plant["object.mass"].unit == "kg"
    assert float(plant["object.mass"].start) == 402.726
    assert plant["supply_pressure"].unit == "Pa"
    controller = {v.name: v for v in read_model_description(fmus["cmc"]).modelVariables}
    assert [controller[n].causality for n in READINGS] == ["input"] * len(READINGS)
    assert [controller[n].causality for n in VALVES] == ["output"] * 14
    assert controller["object.mass_estimate"].unit == "kg"
    with zipfile.ZipFile(fmus["plant"]) as z:
        names = set(z.namelist())
    assert "binaries/linux64/dualarm_plant.so" in names
    assert {"resources/scenario.toml", "resources/fmu.toml"} <= names


def relative_error(got: np.ndarray, expected: np.ndarray) -> float:
    """The largest error of each variable over the run relative to its largest magnitude."""
    got = got.reshape(len(got), -1)
    expected = expected.reshape(len(expected), -1)
    scale = np.maximum(np.abs(expected).max(axis=0), 1e-300)
    return float((np.abs(got - expected).max(axis=0) / scale).max())


def test_the_plant_fmu_under_the_logged_commands_reproduces_the_cmc_run(fmus, cmc_run, tmp_path):
    a = cmc_run.arrays
    ticks = len(a["time"])
    assert ticks == 12000
    plant = Slave(fmus["plant"], tmp_path, "plant")
    plant.start()
    groups = {
        "angle": (joint_names("angle"), a["joint_angles"]),
        "stroke": (joint_names("stroke"), a["strokes"]),
        "pressure": (
            [f"arm{i}.J{j}.p_{c}" for i in (1, 2) for j in range(1, 8) for c in "ab"],
            a["pressures"],
        ),
        "wrist": (
            [f"arm{i}.wrist.{w}" for i in (1, 2) for w in WRENCH],
            a["measured_wrist_wrenches"],
        ),
        "position": ([f"object.position.{x}" for x in XYZ], a["object_position"]),
        "quaternion": ([f"object.quaternion.{x}" for x in "wxyz"], a["object_quaternion"]),
        "twist": (
            [f"object.velocity.{x}" for x in XYZ] + [f"object.angular_velocity.{x}" for x in XYZ],
            a["object_twist"],
        ),
        "grasp": ([f"arm{i}.grasp.{w}" for i in (1, 2) for w in WRENCH], a["true_grasp_wrenches"]),
        "eta": ([f"object.internal_wrench.{w}" for w in WRENCH], a["eta"]),
        "excess": (
            [f"object.internal_wrench_excess.{w}" for w in WRENCH],
            a["internal_wrench_excess"],
        ),
    }
    names = [n for group, _ in groups.values() for n in group]
    got = np.empty((ticks, len(names)))
    commands = a["valve_commands"].reshape(ticks, 14)
    begin = time.perf_counter()
    for k in range(ticks):
        got[k] = plant.get(names)
        plant.set(VALVES, commands[k])
        plant.step()
    wall = time.perf_counter() - begin
    plant.close()
    errors = {}
    at = 0
    for key, (group, expected) in groups.items():
        block = got[:, at : at + len(group)]
        at += len(group)
        if key == "angle":
            errors[key] = float(np.abs(block - expected.reshape(ticks, -1)).max())
        else:
            errors[key] = relative_error(block, expected)
    print(f"plant FMU, 12 000 periods in {wall:.1f} s; errors {json.dumps(errors)}")
    assert errors["angle"] <= 1e-9, errors
    for key, e in errors.items():
        assert e <= 1e-9, (key, errors)


def closed_loop(
    plant_fmu: Path,
    controller_fmu: Path,
    folder: Path,
    ticks: int,
    estimates: tuple[str, ...] = ("object.mass_estimate",),
    frozen: tuple[str, range] | None = None,
    zeroed: tuple[list[str], range] | None = None,
    messages: list[tuple[int, str]] | None = None,
) -> dict[str, np.ndarray]:
    """Plant and controller FMUs wired as the closed loop: each period, the readings go to the
    controller, its step gives the commands for the period, the plant steps under them. A
    `frozen` (reading, periods) hands the controller that reading as it was at the first of the
    periods, over them (an `encoder_freeze` fault's); a `zeroed` (readings, periods) hands it
    zeros for them (a `wrist_dropout` fault's). Given `messages`, the controller logs and its
    logger's (status, text) are appended there."""
    plant = Slave(plant_fmu, folder, "plant")
    control = Slave(controller_fmu, folder, controller_fmu.stem, logging=messages is not None)
    plant.start()
    control.start()
    logged = {
        "position": [f"object.position.{x}" for x in XYZ],
        "excess": [f"object.internal_wrench_excess.{w}" for w in WRENCH],
        "eta": [f"object.internal_wrench.{w}" for w in WRENCH],
        "grasp": [f"arm{i}.grasp.{w}" for i in (1, 2) for w in WRENCH],
    }
    out = {key: np.empty((ticks, len(n))) for key, n in logged.items()}
    out["commands"] = np.empty((ticks, 14))
    out["mass"] = np.empty((ticks, len(estimates)))
    out["desired"] = np.empty((ticks, 3))
    out["flags"] = np.empty((ticks, len(FLAGS)))
    out["wrist_flags"] = np.empty((ticks, 2))
    desired = [f"object.desired_position.{x}" for x in XYZ]
    held = None
    for k in range(ticks):
        for key, names in logged.items():
            out[key][k] = plant.get(names)
        readings = plant.get(READINGS)
        if frozen is not None and k in frozen[1]:
            at = READINGS.index(frozen[0])
            held = readings[at] if held is None else held
            readings[at] = held
        if zeroed is not None and k in zeroed[1]:
            for name in zeroed[0]:
                readings[READINGS.index(name)] = 0.0
        control.set(READINGS, readings)
        control.step()
        out["flags"][k] = control.get(FLAGS)
        out["wrist_flags"][k] = control.get(WRIST_FLAGS)
        out["commands"][k] = control.get(VALVES)
        out["mass"][k] = control.get(list(estimates))
        out["desired"][k] = control.get(desired)
        plant.set(VALVES, out["commands"][k])
        plant.step()
    plant.close()
    control.close()
    if messages is not None:
        messages.extend(control.messages)
    return out


def test_plant_and_controller_fmus_in_a_master_loop_reproduce_the_cmc_run(fmus, cmc_run, tmp_path):
    a, m = cmc_run.arrays, cmc_run.metrics()
    ticks = len(a["time"])
    begin = time.perf_counter()
    out = closed_loop(fmus["plant"], fmus["cmc"], tmp_path, ticks)
    wall = time.perf_counter() - begin
    excess, grasp = out["excess"], out["grasp"].reshape(ticks, 2, 6)
    dp = out["desired"] - out["position"]
    reproduced = {
        "mass_estimate_final_kg": out["mass"][-1, 0],
        "internal_force_max_n": np.abs(excess[:, :3]).max(),
        "internal_moment_max_nm": np.abs(excess[:, 3:]).max(),
        "grasp_force_max_n": np.linalg.norm(grasp[:, :, :3], axis=2).max(),
        "grasp_moment_max_nm": np.linalg.norm(grasp[:, :, 3:], axis=2).max(),
        "internal_force_rms_n": np.sqrt(np.mean(np.sum(excess[:, :3] ** 2, axis=1))),
        "eta_force_max_n": np.abs(out["eta"][:, :3]).max(),
        "position_error_max_m": np.abs(dp).max(),
        "position_error_rms_m": np.sqrt(np.mean(np.sum(dp**2, axis=1))),
    }
    errors = {k: abs(v - m[k]) / abs(m[k]) for k, v in reproduced.items()}
    series = {
        "commands": relative_error(out["commands"], a["valve_commands"]),
        "mass_estimate": relative_error(out["mass"], a["mass_estimate"][:, None]),
        "position_error": relative_error(dp, a["position_error"]),
    }
    print(f"master loop, 12 000 periods in {wall:.1f} s; metrics {errors}; series {series}")
    for key, e in {**errors, **series}.items():
        assert e <= 1e-9, (key, errors, series)
    # The controller FMU runs the run's sensor monitor: on a fault-free loop it raises nothing.
    assert not out["flags"].any()


def test_the_controller_fmu_s_monitor_flags_a_frozen_encoder_input_within_20_ms(fmus, tmp_path):
    """Arm 1's J2 encoder handed to the CMC FMU frozen from 4 s for 100 ms (the `encoder frozen`
    case of `dualarm faults`, fed by the master instead of the plant) is flagged 10 ms in, that
    joint's alone, and the loop is the run's with that fault: the same flags period by period and
    the same commands within 1e-9, the monitor's replacement and held adaptation included."""
    entry = dict(dualarm._core.fault_cases())["encoder frozen"]
    s = dualarm.Scenario.from_toml(f'extends = "paper"\n[[faults]]\n{entry}\n')
    run = dualarm.Simulator(s.with_overrides({"trajectory.duration": 4.2})).run(
        "cmc", progress=False
    )
    ticks = len(run.arrays["time"])
    messages: list[tuple[int, str]] = []
    out = closed_loop(
        fmus["plant"],
        fmus["cmc"],
        tmp_path,
        ticks,
        frozen=("arm1.J2.angle", range(4000, 4100)),
        messages=messages,
    )
    # The flag reaches the importer's logger as it is raised: one fmi2Warning, naming the reading.
    (warning,) = [text for status, text in messages if status == 1]
    assert "at 4.010 s arm 1 J2 encoder stopped changing" in warning, warning
    assert "still flagged" in warning and not [text for status, text in messages if status > 1]
    flagged = np.flatnonzero(out["flags"].any(axis=1))
    assert 4010 <= flagged[0] <= 4020, flagged[0]
    assert set(np.flatnonzero(out["flags"].any(axis=0))) == {FLAGS.index("arm1.J2.sensor_flag")}
    assert set(out["flags"][flagged, FLAGS.index("arm1.J2.sensor_flag")]) == {1.0}
    # Cleared once the readings agree again, from the freeze's end (4.1 s) on.
    assert 4100 <= flagged[-1] + 1 < 4200
    assert out["flags"].tobytes() == run.arrays["sensor_flags"].reshape(ticks, -1).tobytes()
    assert relative_error(out["commands"], run.arrays["valve_commands"]) <= 1e-9


def test_the_controller_fmu_s_monitor_replaces_a_dead_wrist_input_as_the_run_does(fmus, tmp_path):
    """Arm 1's wrist readings handed to the CMC FMU as zeros from 4 s for 200 ms (the `wrist
    sensor dropout` case, fed by the master) are flagged 10 ms in and replaced, and the loop is
    the run's with that fault: the same wrist flags period by period, the same commands."""
    entry = dict(dualarm._core.fault_cases())["wrist sensor dropout"]
    s = dualarm.Scenario.from_toml(f'extends = "paper"\n[[faults]]\n{entry}\n')
    run = dualarm.Simulator(s.with_overrides({"trajectory.duration": 4.4})).run(
        "cmc", progress=False
    )
    ticks = len(run.arrays["time"])
    wrist = [name for name in READINGS if name.startswith("arm1.wrist.")]
    assert len(wrist) == 6
    out = closed_loop(
        fmus["plant"], fmus["cmc"], tmp_path, ticks, zeroed=(wrist, range(4000, 4200))
    )
    flagged = np.flatnonzero(out["wrist_flags"][:, 0])
    assert flagged[0] == 4010 and not out["wrist_flags"][:, 1].any()
    assert out["wrist_flags"].tobytes() == run.arrays["wrist_flags"].tobytes()
    assert not out["flags"].any()
    assert relative_error(out["commands"], run.arrays["valve_commands"]) <= 1e-9


@pytest.mark.parametrize("controller", ["pc", "pc-adaptive"])
def test_the_pc_controller_fmus_in_the_master_loop_reproduce_their_runs(fmus, controller, tmp_path):
    """The baselines' FMUs close the same loop: 4 s of paper (the step and a third of the
    circle), their commands and pc-adaptive's payload estimates within 1e-9."""
    short = dualarm.Scenario.load("paper").with_overrides({"trajectory.duration": 4.0})
    run = dualarm.Simulator(short).run(controller, progress=False)
    fmu = dualarm.Scenario.load("paper").to_fmu(tmp_path / f"{controller}.fmu", controller)
    estimates = (
        ("arm1.payload_mass_estimate", "arm2.payload_mass_estimate")
        if controller == "pc-adaptive"
        else ()
    )
    ticks = len(run.arrays["time"])
    out = closed_loop(fmus["plant"], fmu, tmp_path, ticks, estimates)
    assert relative_error(out["commands"], run.arrays["valve_commands"]) <= 1e-9
    assert relative_error(out["position"], run.arrays["object_position"]) <= 1e-9
    if estimates:
        expected = run.arrays["payload_mass_estimates"]
        assert relative_error(out["mass"], expected) <= 1e-9
        assert (
            np.ptp(expected[:, 0]) > 1.0
        )  # the estimates move: the comparison is not of constants


def test_fmu_states_continue_bit_for_bit_and_serialised_states_round_trip(fmus, tmp_path):
    plant = Slave(fmus["plant"], tmp_path, "plant")
    plant.start()
    rng = np.random.default_rng(7)
    commands = rng.uniform(-0.3, 0.3, (600, 14))
    outputs = [v.name for v in plant.description.modelVariables if v.causality == "output"]
    for k in range(300):
        plant.set(VALVES, commands[k])
        plant.step()

    def run_on(slave: Slave) -> np.ndarray:
        rows = []
        for k in range(300, 600):
            slave.set(VALVES, commands[k])
            slave.step()
            rows.append(slave.get(outputs))
        return np.array(rows)

    start = plant.time
    state = plant.slave.getFMUstate()
    first = run_on(plant)
    plant.slave.setFMUstate(state)
    plant.time = start
    again = run_on(plant)
    assert np.array_equal(first.view(np.uint64), again.view(np.uint64))
    saved = plant.slave.serializeFMUstate(state)
    plant.slave.freeFMUstate(state)
    # Into another instance of the same FMU: the words carry the whole state.
    other = Slave(fmus["plant"], tmp_path, "other")
    other.start()
    restored = other.slave.deSerializeFMUstate(saved)
    other.slave.setFMUstate(restored)
    other.slave.freeFMUstate(restored)
    assert other.slave.getRealStatus(2) == pytest.approx(start, abs=1e-12)
    other.time = start
    third = run_on(other)
    assert np.array_equal(first.view(np.uint64), third.view(np.uint64))
    plant.close()
    with pytest.raises(FMICallException):
        other.slave.deSerializeFMUstate(saved[:-8])
    assert any("fmi2DeSerializeFMUstate" in e for e in other.errors())
    other.close()


def test_a_wrong_step_and_bad_parameters_are_logged_fmi_errors_and_survived(fmus, tmp_path):
    plant = Slave(fmus["plant"], tmp_path, "plant")
    plant.start()
    with pytest.raises(FMICallException):
        plant.slave.doStep(0.0, 1.5 * plant.dt)
    assert any("communication step 0.0015 s" in e for e in plant.errors()), plant.messages
    plant.step(2)  # the instance goes on
    assert plant.slave.getRealStatus(2) == pytest.approx(2 * plant.dt)
    plant.close()
    with pytest.raises(ValueError) as refused:
        dualarm.Scenario.load("paper").with_overrides({"object.mass": -1.0})
    for name, value, message in [
        ("object.mass", -1.0, str(refused.value)),
        ("supply_pressure", 0.0, "supply_pressure: must be finite and > 0"),
    ]:
        bad = Slave(fmus["plant"], tmp_path, f"bad-{name}")
        with pytest.raises(FMICallException):
            bad.start({name: value})
        assert any(message in e for e in bad.errors()), (name, bad.messages)
        bad.slave.freeInstance()
    controller = Slave(fmus["cmc"], tmp_path, "cmc")
    controller.start()
    with pytest.raises(FMICallException):
        controller.slave.setReal([controller.vr["arm1.J1.angle"]], [float("nan")])
    assert any("arm1.J1.angle: must be finite" in e for e in controller.errors())
    controller.close()


def test_a_parameter_changes_the_plant_it_builds(fmus, tmp_path):
    """The object's mass as a parameter: the FMU's wrenches are those of the scenario with that
    mass (a different value, not the default's)."""
    heavier = dualarm.Scenario.load("paper").with_overrides({"object.mass": 480.0})
    expected = heavier.to_fmu(tmp_path / "heavier.fmu")
    values = []
    for fmu, parameters in [(fmus["plant"], {"object.mass": 480.0}), (expected, {})]:
        plant = Slave(fmu, tmp_path, f"p{len(values)}")
        plant.start(parameters)
        plant.step(10)
        values.append(plant.get([f"arm1.grasp.{w}" for w in WRENCH]))
        plant.close()
    assert np.array_equal(values[0], values[1])


def test_both_fmus_run_in_a_virtual_environment_with_only_fmpy(fmus, cmc_run, tmp_path):
    """A fresh venv, fmpy installed from the index (CI has network), no dualarm: 200 periods of
    the master loop give the run's mass estimate and object position."""
    env = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(env)], check=True)
    python = env / "bin" / "python"
    subprocess.run(
        [str(python), "-m", "pip", "install", "--quiet", "fmpy"], check=True, timeout=600
    )
    script = textwrap.dedent(
        f"""
        import importlib.util, json
        assert importlib.util.find_spec("dualarm") is None
        from fmpy import extract, read_model_description
        from fmpy.fmi2 import FMU2Slave

        def open_slave(path, name):
            md = read_model_description(path)
            s = FMU2Slave(guid=md.guid, unzipDirectory=extract(path),
                          modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
            s.instantiate()
            s.setupExperiment(startTime=0.0)
            s.enterInitializationMode()
            s.exitInitializationMode()
            return s, {{v.name: v.valueReference for v in md.modelVariables}}

        plant, pv = open_slave({str(fmus["plant"])!r}, "plant")
        control, cv = open_slave({str(fmus["cmc"])!r}, "cmc")
        readings, valves = {READINGS!r}, {VALVES!r}
        dt = 1e-3
        for k in range(200):
            y = plant.getReal([pv[n] for n in readings])
            control.setReal([cv[n] for n in readings], y)
            control.doStep(k * dt, dt)
            plant.setReal([pv[n] for n in valves], control.getReal([cv[n] for n in valves]))
            plant.doStep(k * dt, dt)
        print(json.dumps({{
            "mass": control.getReal([cv["object.mass_estimate"]])[0],
            "position": plant.getReal([pv["object.position." + x] for x in "xyz"]),
        }}))
        """
    )
    done = subprocess.run(
        [str(python), "-I", "-c", script], capture_output=True, text=True, cwd=tmp_path
    )
    assert done.returncode == 0, done.stderr
    got = json.loads(done.stdout.strip().splitlines()[-1])
    a = cmc_run.arrays
    # The estimate of the 200th period, and the position after it (the 201st row).
    assert got["mass"] == pytest.approx(a["mass_estimate"][199], rel=1e-12)
    assert got["position"] == pytest.approx(list(a["object_position"][200]), rel=1e-12)


def test_the_command_exports_either_fmu_and_names_what_is_wrong(tmp_path, capsys, monkeypatch):
    from dualarm import fmu as fmu_module
    from dualarm.cli import main

    plant, cmc = tmp_path / "plant.fmu", tmp_path / "cmc.fmu"
    assert main(["export", "fmu", "--scenario", "paper", "--out", str(plant)]) == 0
    assert main(["export", "fmu", "--controller", "cmc", "--out", str(cmc)]) == 0
    assert validate_fmu(str(plant)) == [] and validate_fmu(str(cmc)) == []
    assert read_model_description(cmc).coSimulation.modelIdentifier == "dualarm_cmc"
    capsys.readouterr()
    assert main(["export", "fmu", "--controller", "vdc", "--out", str(tmp_path / "x.fmu")]) == 2
    assert "controller.kind" in capsys.readouterr().err
    assert main(["export", "mjcf", "--controller", "cmc", "--out", str(tmp_path / "x.xml")]) == 2
    assert "--controller: only for `dualarm export fmu`" in capsys.readouterr().err
    # An install without the library (an editable one) says how to build it, writing nothing.
    monkeypatch.setattr(fmu_module, "LIBRARY_NAME", "absent.so")
    assert main(["export", "fmu", "--out", str(tmp_path / "y.fmu")]) == 2
    assert "cargo build --release --locked -p dualarm-fmi" in capsys.readouterr().err
    assert not (tmp_path / "y.fmu").exists()


def test_the_docs_list_the_variables_the_fmus_describe(tmp_path):
    """docs/fmi.md's tables are `python -m dualarm.fmu`'s, read from the model descriptions."""
    from dualarm.fmu import documentation_tables

    doc = (Path(__file__).resolve().parent.parent / "docs" / "fmi.md").read_text()
    section = doc.split("<!-- generated by python -m dualarm.fmu -->\n")[1]
    section = section.split("<!-- end of generated tables -->")[0]
    assert section.strip() == documentation_tables(tmp_path).strip()
