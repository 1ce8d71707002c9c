"""The numbers the README and docs/results.md quote from generated files match those files:
Table II against docs/reproduce/metrics.json (`dualarm reproduce`), the many-objects figures against
docs/compare/compare.md (`dualarm compare`). Each printed number must equal the generated value to
its printed rounding (half a unit of its last digit), so regenerating the files (`make docs`) and
leaving a page behind fails here."""

import json
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
RESULTS = ROOT / "docs" / "results.md"
METRICS = json.loads((ROOT / "docs" / "reproduce" / "metrics.json").read_text())
COMPARE = ROOT / "docs" / "compare" / "compare.md"

NUMBER = re.compile(r"[-−]?\d+(?:\.\d+)?(?:e[-−]?\d+)?")


def _numbers(text: str) -> list[str]:
    return NUMBER.findall(text)


def _value(printed: str) -> float:
    return float(printed.replace("−", "-"))


def _tolerance(printed: str) -> float:
    """Half a unit of the printed number's last digit."""
    mantissa, _, exponent = printed.replace("−", "-").partition("e")
    decimals = len(mantissa.partition(".")[2])
    return 0.5 * 10.0 ** (-decimals) * 10.0 ** int(exponent or 0)


def _assert_printed(printed: str, value: float, what: str) -> None:
    assert abs(_value(printed) - value) <= _tolerance(printed) * (1 + 1e-9), (
        f"{what}: the page says {printed}, the generated file {value:.6g}"
    )


def _rows(page: Path, header: str) -> list[list[str]]:
    """The body rows of the markdown table whose header row starts with `header`, as cells."""
    lines = page.read_text().splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith(header))
    rows = []
    for line in lines[start + 2 :]:
        if not line.startswith("|"):
            break
        rows.append([c.strip() for c in line.strip("|").split("|")])
    return rows


# Table II: the metric keys of each row, in order, and the factor from SI to the printed unit.
MM, DEG, N = 1e3, 1.0, 1.0
TABLE_II = [
    ("position", [("position_error_max_m", MM)]),
    ("position", [("position_error_max_excl_step_m", MM), ("position_error_rms_m", MM)]),
    ("orientation", [("orientation_error_max_deg", DEG)]),
    (
        "orientation",
        [("orientation_error_max_excl_step_deg", DEG), ("orientation_error_rms_deg", DEG)],
    ),
    ("internal force", [("internal_force_max_n", N)]),
    ("internal force", [("internal_force_max_excl_step_n", N), ("internal_force_rms_n", N)]),
    ("internal moment", [("internal_moment_max_nm", N)]),
    ("internal moment", [("internal_moment_max_excl_step_nm", N), ("internal_moment_rms_nm", N)]),
]
RESULTS_TABLE_II = [
    [("position_error_max_m", MM)],
    [("position_error_max_excl_step_m", MM)],
    [("position_error_rms_m", MM)],
    [("position_error_z_mean_hold_m", MM)],
    [("position_error_z_mean_motion_m", MM)],
    [("orientation_error_max_deg", DEG)],
    [("orientation_error_max_excl_step_deg", DEG)],
    [("orientation_error_rms_deg", DEG)],
    [("internal_force_max_n", N)],
    [("internal_force_max_excl_step_n", N)],
    [("internal_force_rms_n", N)],
    [("internal_moment_max_nm", N)],
    [("internal_moment_max_excl_step_nm", N)],
    [("internal_moment_rms_nm", N)],
]


def _reduction(key: str, baseline: str = "pc") -> float:
    return 100.0 * (1.0 - METRICS["cmc"][key] / METRICS[baseline][key])


def _check_cell(cell: str, expected: list[float], what: str) -> None:
    printed = _numbers(cell)
    assert len(printed) >= len(expected), f"{what}: {cell!r}"
    for p, v in zip(printed, expected, strict=False):
        _assert_printed(p, v, what)


def test_readme_table_ii_matches_metrics_json():
    rows = _rows(README, "| quantity | PC | PC-adaptive | CMC |")
    runs = ("pc", "pc-adaptive", "cmc")
    for (name, keys), row in zip(TABLE_II, rows, strict=False):
        assert name in row[0] or row[0].startswith("…"), row[0]
        for col, run in enumerate(runs, start=1):
            _check_cell(row[col], [METRICS[run][k] * f for k, f in keys], f"README {row[0]} {run}")
        _check_cell(row[4], [_reduction(k) for k, _ in keys], f"README {row[0]} CMC vs PC")
    z = next(r for r in rows if r[0].startswith("mean z error after the step"))
    for col, run in enumerate(runs, start=1):
        _check_cell(z[col], [METRICS[run]["position_error_z_mean_motion_m"] * MM], f"z {run}")
    mass = next(r for r in rows if r[0].startswith("mass estimate"))
    _check_cell(mass[2], [METRICS["pc-adaptive"]["payload_mass_estimate_final_kg"]], "mass")
    cmc = METRICS["cmc"]
    _check_cell(mass[3], [cmc["mass_estimate_final_kg"], cmc["mass_estimate_error_pct"]], "mass")


def test_results_table_ii_matches_metrics_json():
    rows = _rows(RESULTS, "| quantity | PC | PC-adaptive | PC, no object model | CMC |")
    runs = ("pc", "pc-adaptive", "pc_no_model", "cmc")
    assert len(rows) == len(RESULTS_TABLE_II) + 1
    for keys, row in zip(RESULTS_TABLE_II, rows, strict=False):
        for col, run in enumerate(runs, start=1):
            _check_cell(row[col], [METRICS[run][k] * f for k, f in keys], f"{row[0]} {run}")
        for col, baseline in ((5, "pc"), (6, "pc-adaptive")):
            if row[col]:
                _check_cell(row[col], [_reduction(k, baseline) for k, _ in keys], row[0])
    mass = rows[-1]
    assert mass[0].startswith("mass estimate")
    _check_cell(mass[2], [METRICS["pc-adaptive"]["payload_mass_estimate_final_kg"]], "mass")
    cmc = METRICS["cmc"]
    _check_cell(mass[4], [cmc["mass_estimate_final_kg"], cmc["mass_estimate_error_pct"]], "mass")


def _find(page: Path, pattern: str) -> list[str]:
    text = re.sub(r"\s+", " ", page.read_text())
    m = re.search(pattern, text)
    assert m, f"{page.name} no longer says: {pattern}"
    return list(m.groups())


def test_results_prose_matches_metrics_json():
    (orientation,) = _find(RESULTS, r"orientation maximum's reduction \(([\d.]+) %\)")
    _assert_printed(orientation, METRICS["reduction_pct"]["orientation"], "orientation reduction")
    pc, cmc = _find(
        RESULTS, r"PC's object rides ([\d.]+) mm below the path on average, CMC's ([\d.]+) mm above"
    )
    _assert_printed(pc, METRICS["pc"]["position_error_z_mean_motion_m"] * MM, "PC z")
    _assert_printed(cmc, -METRICS["cmc"]["position_error_z_mean_motion_m"] * MM, "CMC z")
    pc, cmc = _find(RESULTS, r"sit at the path in z \(([\d.]+) mm on average, CMC ([\d.]+) mm\)")
    _assert_printed(pc, METRICS["pc"]["position_error_z_mean_hold_m"] * MM, "PC z, hold")
    _assert_printed(cmc, METRICS["cmc"]["position_error_z_mean_hold_m"] * MM, "CMC z, hold")


def _compare_summary() -> dict[str, dict[str, float]]:
    """compare.md's summary: metric -> CMC lower in k (of n) and the median reduction (%)."""
    out = {}
    for row in _rows(COMPARE, "| metric (over the run) |"):
        k, n = _numbers(row[4])
        out[row[0]] = {"lower": float(k), "of": float(n), "median": _value(_numbers(row[5])[0])}
    return out


Claim = tuple[str, list[tuple[str, str]]]

# Each quoted sentence and, in order, the (compare.md metric, field) of every number it captures.
RMS = ("position error, RMS", "orientation error, RMS", "internal force, RMS")
README_CLAIMS: list[Claim] = [
    (
        r"on the RMS of position and orientation in (\d+) of (\d+) \(median reductions (\d+) % and"
        r" (\d+) %\), on the internal force's RMS in (\d+) \((\d+) %\)",
        [
            (RMS[0], "lower"),
            (RMS[0], "of"),
            (RMS[0], "median"),
            (RMS[1], "median"),
            (RMS[2], "lower"),
            (RMS[2], "median"),
        ],
    ),
]
RESULTS_CLAIMS: list[Claim] = [
    (
        r"RMS of position and orientation in (\d+) of (\d+) variants \(median reductions"
        r" ([\d.]+) % and ([\d.]+) %\), on the internal force's RMS in (\d+) \(([\d.]+) %\) and"
        r" on the internal moment's in (\d+) \(([\d.]+) %\)",
        [
            (RMS[0], "lower"),
            (RMS[0], "of"),
            (RMS[0], "median"),
            (RMS[1], "median"),
            (RMS[2], "lower"),
            (RMS[2], "median"),
            ("internal moment, RMS", "lower"),
            ("internal moment, RMS", "median"),
        ],
    ),
    (
        r"CMC is lower in (\d+) and (\d+) of 25 with median reductions of ([\d.]+) % and"
        r" ([\d.]+) %",
        [
            ("position error, max", "lower"),
            ("internal force, max", "lower"),
            ("position error, max", "median"),
            ("internal force, max", "median"),
        ],
    ),
]


@pytest.mark.parametrize(
    ("page", "claim"),
    [(README, c) for c in README_CLAIMS] + [(RESULTS, c) for c in RESULTS_CLAIMS],
    ids=lambda x: x.name if isinstance(x, Path) else None,
)
def test_many_objects_figures_match_compare_md(page: Path, claim: Claim):
    summary = _compare_summary()
    pattern, fields = claim
    printed = _find(page, pattern)
    assert len(printed) == len(fields)
    for p, (metric, field) in zip(printed, fields, strict=True):
        _assert_printed(p, summary[metric][field], f"{page.name}: {metric} {field}")


def test_results_range_of_maxima_outside_the_step_matches_compare_md():
    summary = _compare_summary()
    low, high = _find(RESULTS, r"on every maximum outside the step window in (\d+) to (\d+)")
    outside = [v["lower"] for m, v in summary.items() if m.endswith("max outside the step")]
    assert len(outside) == 4
    assert (float(low), float(high)) == (min(outside), max(outside))


def test_the_checks_reject_a_wrong_number():
    # The rounding rule the tests above rely on.
    _assert_printed("56.5", 56.549, "in")
    with pytest.raises(AssertionError):
        _assert_printed("56.6", 56.549, "out")
    with pytest.raises(AssertionError):
        _assert_printed("3.0", 2.9, "out")
    assert _tolerance("1.89e-4") == pytest.approx(0.005e-4)
