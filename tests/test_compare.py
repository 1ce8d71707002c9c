"""The comparison over many objects: the built-in variant set spans what it promises, every
variant is a valid scenario, the summary statistics are right on a hand-made table, a short
comparison runs the right scenarios and writes its four files, and `dualarm compare` runs."""

import csv
import math
import statistics
import tomllib

import numpy as np
import pytest

import dualarm
from dualarm.cli import main
from dualarm.comparison import METRICS, NOISE, Comparison, RunSummary, Variant, variants

PAPER_MASS = 402.726
PAPER_INERTIA = [6.23, 22.34, 26.85, 0.0, 0.0, 0.0]  # paper.toml's [object]


def test_the_variant_set_spans_the_required_ranges():
    vs = variants()
    assert len(vs) >= 24
    assert len({v.name for v in vs}) == len(vs)
    masses = [v.mass_kg for v in vs]
    assert min(masses) == 200.0 and max(masses) == 600.0
    assert len(set(masses)) >= 6
    offsets = [math.hypot(*v.com_m) for v in vs]
    assert max(offsets) <= 0.05 + 1e-12
    assert sum(o > 0.04 for o in offsets) >= 12 and sum(o == 0.0 for o in offsets) >= 3
    ratios = [v.guess_ratio for v in vs]
    assert all(0.5 <= r <= 1.5 for r in ratios)
    assert min(ratios) == 0.5 and max(ratios) == 1.5 and len(set(ratios)) >= 5
    seeds = [v.noise_seed for v in vs if v.noise]
    assert len(seeds) >= 8 and len(set(seeds)) == len(seeds)
    assert sum(not v.noise for v in vs) >= 8
    for v in vs[1:]:
        o = v.overrides
        scale = v.mass_kg / PAPER_MASS
        assert o["object.mass"] == v.mass_kg
        assert o["object.com"] == list(v.com_m)
        np.testing.assert_allclose(o["object.inertia"], np.multiply(PAPER_INERTIA, scale))
        assert o["controller.object_initial.mass"] == pytest.approx(v.guess_ratio * v.mass_kg)
        np.testing.assert_allclose(
            o["controller.object_initial.inertia"],
            np.multiply(PAPER_INERTIA, v.guess_ratio * scale),
        )
        assert o["controller.object_initial.com"] == [0.0, 0.0, 0.0]
        for key, sigma in NOISE.items():
            assert o[key] == (sigma if v.noise else 0.0), (v.name, key)
        assert o.get("sensors.seed") == v.noise_seed
    # The noise levels are the documented ones (docs/tuning.md: 1e-5 rad, 1e-5 m, 0.2 bar).
    assert NOISE["sensors.encoder_noise"] == 1e-5 and NOISE["sensors.pressure_noise"] == 2e4
    # Deterministic: the same set every call.
    assert [(v.name, v.overrides) for v in variants()] == [(v.name, v.overrides) for v in vs]
    # The first is Table II's experiment itself: paper's object and guess (80 %), quiet sensors.
    ref = vs[0]
    assert ref.overrides == dict.fromkeys(NOISE, 0.0) and not ref.noise
    assert ref.mass_kg == PAPER_MASS and ref.guess_ratio == pytest.approx(0.8, abs=1e-12)
    assert ref.inertia == tuple(PAPER_INERTIA) and ref.guess_mass_kg == 322.1808
    for v in vs:
        assert v.guess_mass_kg == pytest.approx(v.guess_ratio * v.mass_kg, rel=1e-12)
        assert v.guess_com_m == (0.0, 0.0, 0.0)


def test_every_variant_is_a_valid_scenario_and_a_bad_value_names_its_key():
    for v in variants(validate=False):
        spec = tomllib.loads(v.scenario(controller="pc", duration=0.3).to_toml())
        assert spec["object"]["mass"] == v.mass_kg
        assert spec["object"].get("com", [0.0, 0.0, 0.0]) == list(v.com_m)
        assert spec["controller"]["object_initial"]["mass"] == pytest.approx(v.guess_mass_kg)
        assert spec["controller"]["kind"] == "pc" and spec["trajectory"]["duration"] == 0.3
        assert spec["sensors"]["encoder_noise"] == (1e-5 if v.noise else 0.0)
        if v.noise:
            assert spec["sensors"]["seed"] == v.noise_seed
    good = variants()[1]
    bad = Variant("bad", {**good.overrides, "object.com": [0.0, 0.0]}, 200.0, (0, 0, 0), (), 1, 0)
    with pytest.raises(ValueError, match="object.com"):
        bad.scenario()
    with pytest.raises(ValueError, match="controller.object_initial.mass"):
        variants(guess_ratios=(0.0,))


# A hand-made table: PC and CMC values of every metric for seven variants; the last one's CMC
# run failed, so the summary counts six.
PC = [10.0, 20.0, 40.0, 5.0, 8.0, 100.0, 50.0]
CMC = [5.0, 25.0, 10.0, 5.0, 4.0, 30.0, 60.0]
SWAPPED = "internal_force_max_n"  # this metric takes PC's and CMC's values the other way round


def _hand_made() -> Comparison:
    vs = variants()[:7]
    pc, cmc = [], []
    for i, v in enumerate(vs):
        mp = {m.key: PC[i] * (k + 1) for k, m in enumerate(METRICS)}
        mc = {m.key: CMC[i] * (k + 1) for k, m in enumerate(METRICS)}
        mp[SWAPPED], mc[SWAPPED] = mc[SWAPPED], mp[SWAPPED]
        mp["payload_mass_estimate_final_kg"] = 1.1 * v.mass_kg
        mp["true_mass_kg"] = mc["true_mass_kg"] = v.mass_kg
        mc["mass_estimate_error_pct"] = -float(i)
        pc.append(RunSummary(True, None, mp))
        failed = i == 6
        cmc.append(RunSummary(not failed, "plant diverged" if failed else None, mc))
    return Comparison(vs, ("pc", "cmc"), {"pc": pc, "cmc": cmc}, duration=1.0)


def test_the_summary_statistics_are_right_on_a_hand_made_table(tmp_path):
    comparison = _hand_made()
    summary = {s["metric"]: s for s in comparison.summary()}
    assert list(summary) == [m.key for m in METRICS]
    # By hand over the six counted variants: reductions 50, -25, 75, 0, 50, 70 %; CMC lower in 4
    # (5 = 5 is not lower); sorted -25, 0, 50, 50, 70, 75: median 50, quartiles at positions
    # 1.25 and 3.75: 12.5 and 65.
    s = summary["position_error_max_m"]
    assert s["n"] == 6 and s["lower"] == 4
    assert s["median_reduction_pct"] == pytest.approx(50.0, abs=1e-9)
    assert s["reduction_q25_pct"] == pytest.approx(12.5, abs=1e-9)
    assert s["reduction_q75_pct"] == pytest.approx(65.0, abs=1e-9)
    assert s["reduction_iqr_pct"] == pytest.approx(52.5, abs=1e-9)
    # Medians of PC 5, 8, 10, 20, 40, 100 and CMC 4, 5, 5, 10, 25, 30.
    assert s["baseline_median"] == pytest.approx(15.0) and s["median"] == pytest.approx(7.5)
    for key, s in summary.items():
        pc, cmc = (PC[:6], CMC[:6]) if key != SWAPPED else (CMC[:6], PC[:6])
        reductions = [100.0 * (1.0 - c / p) for p, c in zip(pc, cmc, strict=True)]
        q25, q50, q75 = statistics.quantiles(reductions, n=4, method="inclusive")
        assert s["n"] == 6
        assert s["lower"] == sum(c < p for p, c in zip(pc, cmc, strict=True))
        assert s["median_reduction_pct"] == pytest.approx(q50, abs=1e-9)
        assert s["reduction_q25_pct"] == pytest.approx(q25, abs=1e-9)
        assert s["reduction_q75_pct"] == pytest.approx(q75, abs=1e-9)
    # Swapped, by hand: CMC lower only where PC is 20 and CMC 25 (here the other way round).
    assert summary[SWAPPED]["lower"] == 1
    assert summary[SWAPPED]["median_reduction_pct"] == pytest.approx(-100.0, abs=1e-9)

    rows = comparison.rows()
    assert len(rows) == 7 and comparison.excluded == [rows[6]["variant"]]
    assert rows[6]["status"] == "cmc failed: plant diverged" and rows[0]["status"] == "ok"
    assert math.isnan(rows[6]["cmc_reduction_position_error_max_m_pct"])
    assert rows[2]["cmc_reduction_position_error_max_m_pct"] == pytest.approx(75.0)
    assert rows[3]["cmc_mass_estimate_error_pct"] == -3.0
    assert rows[3]["pc_mass_estimate_error_pct"] == pytest.approx(10.0)
    median_cmc, largest_cmc = comparison.mass_error_summary()["cmc"]
    assert median_cmc == pytest.approx(2.5) and largest_cmc == 5.0  # |0..-5|, the failed one out

    text = comparison.to_markdown()
    assert "6 of 7 variants counted" in text and f"{rows[6]['variant']} (cmc failed" in text
    assert "| position error, max | mm | 1.5e+04 | 7.5e+03 | 4 of 6 | **50.0 %** |" in text
    assert "12.5 % to 65.0 %" in text
    # Within ±1.5 % at the end: CMC's 0 and −1 % of the six counted, none of PC's +10 %.
    assert (
        "PC 10 % and 10 %, within ±1.5 % at the end in 0 of 6; "
        "CMC 2.5 % and 5 %, within ±1.5 % at the end in 2 of 6"
    ) in text
    comparison.to_csv(tmp_path / "rows.csv")
    comparison.summary_csv(tmp_path / "summary.csv")
    with (tmp_path / "rows.csv").open() as f:
        read = list(csv.DictReader(f))
    assert len(read) == 7 and float(read[4]["pc_position_error_max_m"]) == 8.0
    with (tmp_path / "summary.csv").open() as f:
        read = list(csv.DictReader(f))
    assert len(read) == len(METRICS) and int(read[0]["lower"]) == 4
    assert float(read[0]["reduction_q75_pct"]) == pytest.approx(65.0)
    assert "4/6" in repr(comparison)


def test_a_short_comparison_runs_the_right_scenarios_and_writes_four_files(tmp_path, capsys):
    chosen = variants()[:3]
    comparison = dualarm.compare(chosen, workers=2, duration=0.3, progress=True)
    # The progress bar: three runs per variant, PC, CMC and CMC with the wrist estimator.
    assert "9/9" in capsys.readouterr().err
    assert comparison.excluded == [] and comparison.duration == 0.3
    # Every metric the core declares for both controllers; at least Table II's and the RMS.
    keys = [m.key for m in comparison.metrics]
    assert set(keys) <= set(dualarm.metric_info()) and len(keys) >= 9
    for key in ("internal_moment_max_nm", "internal_force_rms_n", "position_error_max_excl_step_m"):
        assert key in keys
    # The first variant is the paper itself: the same metrics as a run of its own, per controller.
    for label, kind, overrides in (
        ("pc", "pc", {}),
        ("cmc", "cmc", {}),
        ("cmc-wrist", "cmc", {"controller.object.estimator": "wrist"}),
    ):
        alone = dualarm.Simulator(
            dualarm.Scenario.load("paper").with_overrides({"trajectory.duration": 0.3, **overrides})
        ).run(controller=kind, progress=False)
        got = comparison.runs[label][0]
        assert got.completed
        for m in comparison.metrics:
            assert got.metrics[m.key] == alone.metrics()[m.key], (kind, m.key)
    # The wrist sensors weigh the object within the hold; the paper's law has barely moved.
    wrist, paper = (comparison.runs[c][0].mass_error_pct() for c in ("cmc-wrist", "cmc"))
    assert abs(wrist) < 0.5 * abs(paper)
    for i, v in enumerate(chosen):
        assert comparison.runs["cmc"][i].value("true_mass_kg") == v.mass_kg
        assert "mass_estimate_final_kg" in comparison.runs["cmc"][i].metrics
        assert "mass_estimate_final_kg" not in comparison.runs["pc"][i].metrics
    comparison.to_csv(tmp_path / "compare.csv")
    comparison.summary_csv(tmp_path / "compare-summary.csv")
    (tmp_path / "compare.md").write_text(comparison.to_markdown())
    comparison.plot(tmp_path / "compare.png")
    for name in ("compare.csv", "compare-summary.csv", "compare.md", "compare.png"):
        assert (tmp_path / name).stat().st_size > 200, name
    rows = comparison.rows()
    summary = comparison.summary()
    assert {s["controller"] for s in summary} == {"cmc", "cmc-wrist"}
    for s in summary:
        key, c = s["metric"], s["controller"]
        lower = sum(r[f"{c}_{key}"] < r[f"pc_{key}"] for r in rows)
        assert s["n"] == 3 and s["lower"] == lower
        reductions = [100 * (1 - r[f"{c}_{key}"] / r[f"pc_{key}"]) for r in rows]
        assert s["median_reduction_pct"] == pytest.approx(statistics.median(reductions))
    # 0.3 s in the hold: the estimate has barely left its guess (80 %, 50 %, 75 %).
    for row, v in zip(rows, chosen, strict=True):
        assert row["cmc_mass_converged"] is False
        assert row["cmc_mass_estimate_error_pct"] == pytest.approx(
            100 * (v.guess_ratio - 1), abs=8.0
        )


def test_run_many_reports_each_run_as_it_finishes():
    base = dualarm.Scenario.load("paper").with_overrides({"trajectory.duration": 0.2})
    scenarios = [base.with_overrides({"object.mass": m}) for m in (300.0, 350.0, 400.0)]
    seen: list[int] = []
    results = dualarm.run_many(scenarios, controller="pc", workers=2, on_done=seen.append)
    assert sorted(seen) == [0, 1, 2]
    assert [r.metrics()["true_mass_kg"] for r in results] == [300.0, 350.0, 400.0]
    alone = dualarm.run_many(scenarios, controller="pc", workers=2)
    for a, b in zip(results, alone, strict=True):
        np.testing.assert_array_equal(a.arrays["object_position"], b.arrays["object_position"])

    def boom(i: int) -> None:
        raise RuntimeError("from the callback")

    with pytest.raises(RuntimeError, match="from the callback"):
        dualarm.run_many(scenarios, controller="pc", workers=1, on_done=boom)


def test_the_compare_command_writes_its_files(tmp_path, capsys):
    out = tmp_path / "c"
    assert main(["compare", "--out", str(out), "--duration", "0.2", "--workers", "2"]) == 0
    printed = capsys.readouterr().out
    n = len(variants())
    assert f"{n} of {n} variants counted (0.2 s per run)" in printed
    assert "| position error, max | mm |" in printed and f"wrote {out}/" in printed
    for name in ("compare.csv", "compare-summary.csv", "compare.md", "compare.png"):
        assert (out / name).stat().st_size > 200, name
    with (out / "compare.csv").open() as f:
        assert len(list(csv.DictReader(f))) == n
    assert main(["compare", "--out", str(tmp_path / "w"), "--workers", "0"]) == 2
    assert "workers" in capsys.readouterr().err


def test_the_metrics_take_their_units_from_the_core_and_show_them_scaled():
    info = dualarm.metric_info()
    assert [m.unit for m in METRICS] == [info[m.key]["unit"] for m in METRICS]
    shown = {m.key: (m.scale, m.shown_unit) for m in METRICS}
    assert shown["position_error_rms_m"] == (1e3, "mm")
    assert shown["internal_moment_max_nm"] == (1.0, "N·m")
    assert shown["orientation_error_max_deg"] == (1.0, "deg")
