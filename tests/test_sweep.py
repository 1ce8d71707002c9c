"""Sweeps: a grid's every combination, validated before any run, each run bit-identical to the
variant alone whatever the workers, here, in a process pool or on a Dask cluster of two worker
processes; scenarios and results pickle; the table comes out as CSV and parquet."""

from __future__ import annotations

import csv
import pickle
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pandas as pd
import pytest
from distributed import Client, LocalCluster

import dualarm
from dualarm.cli import main

SHORT = {"trajectory.duration": 0.3}
GRID = {"object.mass": [300.0, 450.0], "controller.object.adaptation_bounds": [[0.5, 2.0]]}


def base() -> dualarm.Scenario:
    return dualarm.Scenario.load("paper").with_overrides(SHORT)


def without_wall(metrics: dict) -> dict:
    return {k: v for k, v in metrics.items() if k != "wall_s"}


@pytest.fixture(scope="module")
def alone() -> list[dict]:
    """The metrics of each variant run on its own."""
    variants = dualarm.sweeps.grid_variants(GRID)
    return [
        without_wall(dualarm.Simulator(base().with_overrides(v)).run("cmc").metrics())
        for v in variants
    ]


def test_the_grid_is_every_combination_first_key_slowest() -> None:
    grid = {"a": [1, 2], "b": ["x", "y", "z"]}
    variants = dualarm.sweeps.grid_variants(grid)
    assert variants[:4] == [
        {"a": 1, "b": "x"},
        {"a": 1, "b": "y"},
        {"a": 1, "b": "z"},
        {"a": 2, "b": "x"},
    ]
    assert len(variants) == 6
    with pytest.raises(ValueError, match=r"grid\['a'\]"):
        dualarm.sweeps.grid_variants({"a": []})


def test_a_bad_variant_is_refused_before_any_run() -> None:
    with pytest.raises(dualarm.ScenarioError, match="object.mass"):
        dualarm.sweep(base(), grid={"object.mass": [400.0, -1.0]}, controller="cmc")
    with pytest.raises(ValueError, match="exactly one"):
        dualarm.sweep(base(), controller="cmc")


def test_a_local_sweep_is_bit_identical_to_each_variant_alone(alone) -> None:
    for workers in (1, 2):
        s = dualarm.sweep(base(), grid=GRID, controller="cmc", workers=workers)
        assert [without_wall(r.metrics) for r in s.runs] == alone
        assert all(r.ok for r in s.runs) and s.results == []
    rows = s.rows()
    assert [r["object.mass"] for r in rows] == [300.0, 450.0]
    assert rows[1]["controller.object.adaptation_bounds"] == [0.5, 2.0]
    assert rows[1]["position_error_rms_m"] == alone[1]["position_error_rms_m"]
    assert "2/2 runs ok" in repr(s)


def test_scenarios_and_results_pickle() -> None:
    s = base().with_overrides({"object.mass": 333.0})
    back = pickle.loads(pickle.dumps(s))
    assert back.to_toml() == s.to_toml() and back.name == "paper"
    result = dualarm.Simulator(s).run("pc")
    again = pickle.loads(pickle.dumps(result))
    np.testing.assert_array_equal(again.arrays["object_position"], result.arrays["object_position"])
    assert again.metrics() == result.metrics()


def test_a_process_pool_and_a_dask_cluster_give_the_local_sweep(alone) -> None:
    with ProcessPoolExecutor(max_workers=2) as pool:
        s = dualarm.sweep(base(), grid=GRID, controller="cmc", executor=pool, keep_logs=True)
    assert [without_wall(r.metrics) for r in s.runs] == alone
    assert [r.scenario.to_toml() for r in s.results] == [
        base().with_overrides(v).to_toml() for v in s.variants
    ]
    cluster = LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    )
    with cluster, Client(cluster) as client:
        assert len(client.scheduler_info()["workers"]) == 2
        s = dualarm.sweep(base(), grid=GRID, controller="cmc", executor=client.get_executor())
    assert [without_wall(r.metrics) for r in s.runs] == alone


def test_the_table_as_csv_parquet_and_dataframe(tmp_path, alone) -> None:
    s = dualarm.sweep(base(), grid=GRID, controller="cmc", workers=2)
    s.to_csv(tmp_path / "s.csv")
    with (tmp_path / "s.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert [float(r["object.mass"]) for r in rows] == [300.0, 450.0]
    assert float(rows[0]["mass_estimate_final_kg"]) == alone[0]["mass_estimate_final_kg"]
    s.to_parquet(tmp_path / "s.parquet")
    frame = pd.read_parquet(tmp_path / "s.parquet")
    assert list(frame["object.mass"]) == [300.0, 450.0]
    assert frame["position_error_rms_m"].tolist() == [a["position_error_rms_m"] for a in alone]
    assert s.to_dataframe().shape[0] == 2


def test_the_cli_sweeps_a_grid(tmp_path, capsys, alone) -> None:
    out = tmp_path / "sw"
    args = [
        "sweep",
        "paper",
        "--grid",
        "object.mass=300.0,450.0",
        "--grid",
        "controller.object.adaptation_bounds=[0.5, 2.0]",
        "--grid",
        "trajectory.duration=0.3",
        "--controller",
        "cmc",
        "--out",
        str(out),
        "--logs",
    ]
    assert main(args) == 0
    with (out / "sweep.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert [float(r["position_error_rms_m"]) for r in rows] == [
        a["position_error_rms_m"] for a in alone
    ]
    assert (out / "sweep.parquet").is_file()
    assert sorted(p.name for p in (out / "logs").iterdir()) == [
        "variant-0000.json",
        "variant-0000.npz",
        "variant-0001.json",
        "variant-0001.npz",
    ]
    assert "2/2 runs ok" in capsys.readouterr().out
    assert main(["sweep", "paper", "--grid", "object.mass", "--out", str(tmp_path / "b")]) == 2
