"""The Python surface of the hydraulics: arguments, errors, results, stubs, the GIL."""

import ast
import re
import threading
from pathlib import Path

import numpy as np
import pytest

import dualarm
from dualarm.hydraulics import CylinderParams, CylinderRun, simulate_cylinder

ROOT = Path(__file__).resolve().parents[1]


def test_run_has_one_sample_per_period_plus_the_start():
    run = simulate_cylinder(np.zeros(250), dt=2e-3)
    assert isinstance(run, CylinderRun)
    for name in ("t", "x", "v", "pa", "pb", "spool", "friction"):
        array = getattr(run, name)
        assert array.shape == (251,) and array.dtype == np.float64, name
    np.testing.assert_allclose(np.diff(run.t), 2e-3, rtol=1e-12)
    assert "251 samples" in repr(run)


def test_default_start_is_at_rest_in_equilibrium_at_mid_stroke():
    params = CylinderParams()
    run = simulate_cylinder(np.zeros(1000), load_mass=800.0, gravity=True, load_force=2e3)
    assert run.x[0] == pytest.approx(params.stroke / 2)
    weight = 800.0 * 9.81 + 2e3
    force = params.area_a * run.pa[0] - params.area_b * run.pb[0]
    assert force == pytest.approx(weight, rel=1e-12)
    assert run.pb[0] == pytest.approx(0.25 * params.supply_pressure)
    # It stays there: only the 1e-16 m³/(s·Pa) internal leakage moves it.
    assert np.ptp(run.x) < 1e-7
    assert np.ptp(run.pa) < 50.0


def test_opening_the_valve_extends_and_closing_it_holds():
    command = np.r_[np.full(500, 0.5), np.zeros(500)]
    run = simulate_cylinder(command, load_mass=300.0, gravity=True)
    assert run.v[400] > 0.1
    assert run.x[-1] > run.x[0] + 0.05
    assert abs(run.v[-1]) < 1e-3


def test_explicit_start_and_load_array():
    loads = np.linspace(0.0, 5e3, 100)
    run = simulate_cylinder(np.zeros(100), load_force=loads, x0=0.1, pa0=80e5, pb0=60e5)
    assert run.x[0] == 0.1 and run.pa[0] == 80e5 and run.pb[0] == 60e5


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"command": np.zeros((3, 2))}, "command"),
        ({"command": [0.0, np.nan]}, "command"),
        ({"dt": 0.0}, "dt"),
        ({"substeps": 0}, "substeps"),
        ({"substeps": -3}, "substeps"),
        ({"load_mass": -1.0}, "load_mass"),
        ({"load_force": [1.0, 2.0]}, "load_force"),
        ({"x0": 2.0}, "x0"),
        ({"pa0": -5.0}, "pa0"),
        ({"low_side_fraction": 1.5}, "low_side_fraction"),
    ],
)
def test_bad_arguments_raise_value_error_naming_the_argument(kwargs, field):
    args = {"command": np.zeros(10)} | kwargs
    with pytest.raises(ValueError, match=rf"^{field}\b"):
        simulate_cylinder(**args)


def test_params_by_keyword_and_attribute():
    with pytest.raises(ValueError, match="^relief_pressure: must be finite and exceed supply"):
        CylinderParams(supply_pressure=250e5)
    p = CylinderParams(bore=0.1, rod_diameter=0.05, supply_pressure=250e5, relief_pressure=280e5)
    assert p.bore == 0.1 and p.area_a == pytest.approx(np.pi * 0.1**2 / 4)
    p.stroke = 1.2
    assert p.to_dict()["stroke"] == 1.2
    with pytest.raises(ValueError, match=r"^rod_diameter: must be smaller than bore"):
        p.bore = 0.04
    assert p.bore == 0.1, "a rejected assignment leaves the field unchanged"
    with pytest.raises(ValueError, match="^bore_mm: unknown"):
        CylinderParams(bore_mm=80)
    with pytest.raises(AttributeError):
        _ = p.no_such_field
    assert "supply_pressure=25000000" in repr(p)
    assert CylinderParams() == CylinderParams()


def test_stubs_list_every_field_of_the_bindings():
    tree = ast.parse((ROOT / "python/dualarm/_core.pyi").read_text())
    cls = next(n for n in tree.body if isinstance(n, ast.ClassDef) and n.name == "CylinderParams")
    stub_fields = [n.target.id for n in cls.body if isinstance(n, ast.AnnAssign)]
    assert stub_fields == CylinderParams.fields()


def test_the_gil_is_released_while_a_run_integrates():
    done = threading.Event()
    spins = 0

    def work():
        simulate_cylinder(np.full(40_000, 0.1), substeps=40)
        done.set()

    thread = threading.Thread(target=work)
    thread.start()
    while not done.is_set():
        spins += 1
    thread.join()
    assert spins > 100_000, f"the main thread ran only {spins} times during the run"


def test_readme_quickstart_runs(tmp_path, monkeypatch):
    text = (ROOT / "README.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert blocks, "the README has a Python quickstart"
    monkeypatch.chdir(tmp_path)
    namespace: dict = {}
    for k, block in enumerate(blocks):
        exec(compile(block, f"README quickstart {k}", "exec"), namespace)
    assert isinstance(namespace["run"], CylinderRun)
    assert isinstance(namespace["arm"], dualarm.ArmModel)


def test_version_is_exported():
    assert re.fullmatch(r"\d+\.\d+\.\d+", dualarm.__version__)


@pytest.mark.parametrize("args", [(1.0, 0.0), (0.0, 70e5), (float("nan"), 70e5)])
def test_flow_coefficient_rejects_non_positive_inputs(args):
    with pytest.raises(ValueError, match=r"^nominal_"):
        dualarm.hydraulics.flow_coefficient(*args)
