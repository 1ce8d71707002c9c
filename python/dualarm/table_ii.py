"""Table II of the paper, as ``dualarm reproduce`` measures it: the paper's maxima, the
maxima outside the velocity step's window, the RMS of each, the mean z error over the hold and
over the motion, and the mass estimate, for the paper's PC, a stronger adaptive PC, PC with no
object model, and CMC; CMC's reductions against both PC baselines beside the paper's."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

#: Table II of the paper as printed, our reading of its typo, and the reductions its text
#: states (its 54.1 % is 54.0 % from the table).
PAPER: dict[str, Any] = {
    "table_ii_as_printed": {
        "pc": {
            "position_error_max_m": 2.71e-3,
            "orientation_error_max_deg": 4.11e-4,
            "internal_force_max_n": 115.81,
            "internal_moment_max_nm": 279.28,
        },
        "cmc": {
            "position_error_max_m": 0.547e-4,
            "orientation_error_max_deg": 1.89e-4,
            "internal_force_max_n": 41.81,
            "internal_moment_max_nm": 29.60,
        },
    },
    "cmc_position_error_max_m_as_read": 0.547e-3,
    "typo_note": (
        "only 0.547e-3 m gives the text's 79.8 % against 2.71e-3 m; the exponent is an inference "
        "(0.547e-4 against 2.71e-4 would give it too)"
    ),
    "reduction_pct_as_stated": {
        "position": 79.8,
        "orientation": 54.1,
        "internal_force": 63.9,
        "internal_moment": 89.4,
    },
}

#: The paper's four maxima by the name its text gives their reductions.
REDUCTION_KEYS = {
    "position": "position_error_max_m",
    "orientation": "orientation_error_max_deg",
    "internal_force": "internal_force_max_n",
    "internal_moment": "internal_moment_max_nm",
}


@dataclass(frozen=True)
class Variant:
    """One column of the table: a controller of the registry and the overrides it runs with."""

    key: str
    controller: str
    overrides: dict[str, Any]
    label: str
    description: str


#: The columns, baselines first.
VARIANTS = (
    Variant(
        "pc",
        "pc",
        {},
        "PC",
        "the paper's PC: each arm's adaptive VDC, half the initial object estimate held fixed",
    ),
    Variant(
        "pc-adaptive",
        "pc-adaptive",
        {},
        "PC-adaptive",
        "stronger than the paper's PC: each arm adapts its half of the object",
    ),
    Variant(
        "pc_no_model",
        "pc",
        {"controller.pc.payload": "none"},
        "PC, no object model",
        "the paper's PC with no object model at all",
    ),
    Variant("cmc", "cmc", {}, "CMC", "compliance motion control, the paper's method"),
    Variant(
        "cmc_wrist",
        "cmc",
        {"controller.object.estimator": "wrist"},
        "CMC, wrist estimator",
        "CMC with the wrist-sensor estimator beside the paper's adaptation (docs/theory.md §5.8; "
        "not the paper's method, and not in the reductions)",
    ),
)

#: The rows: (metric, label, unit shown, factor from the metric's unit, reduced). Reductions are
#: given for magnitudes only; a mean z error is signed.
ROWS = (
    ("position_error_max_m", "position, max", "mm", 1e3, True),
    ("position_error_max_excl_step_m", "position, max outside the step window", "mm", 1e3, True),
    ("position_error_rms_m", "position, RMS", "mm", 1e3, True),
    ("position_error_z_mean_hold_m", "z error, mean over the hold's last 1 s", "mm", 1e3, False),
    ("position_error_z_mean_motion_m", "z error, mean after the step window", "mm", 1e3, False),
    ("orientation_error_max_deg", "orientation, max", "deg", 1.0, True),
    ("orientation_error_max_excl_step_deg", "orientation, max outside the step", "deg", 1.0, True),
    ("orientation_error_rms_deg", "orientation, RMS", "deg", 1.0, True),
    ("internal_force_max_n", "internal force, max", "N", 1.0, True),
    ("internal_force_max_excl_step_n", "internal force, max outside the step", "N", 1.0, True),
    ("internal_force_rms_n", "internal force, RMS", "N", 1.0, True),
    ("internal_moment_max_nm", "internal moment, max", "N·m", 1.0, True),
    ("internal_moment_max_excl_step_nm", "internal moment, max outside the step", "N·m", 1.0, True),
    ("internal_moment_rms_nm", "internal moment, RMS", "N·m", 1.0, True),
)


def paper_values() -> tuple[dict[str, float], dict[str, float]]:
    """The paper's PC and CMC maxima, CMC's position maximum as read (see ``PAPER``)."""
    pc = dict(PAPER["table_ii_as_printed"]["pc"])
    cmc = dict(PAPER["table_ii_as_printed"]["cmc"])
    cmc["position_error_max_m"] = PAPER["cmc_position_error_max_m_as_read"]
    return pc, cmc


def reduction(baseline: float, value: float) -> float:
    """1 − value / baseline, in percent."""
    return 100.0 * (1.0 - value / baseline)


def rows(metrics: dict[str, dict[str, Any]]) -> list[dict[str, Any]]:
    """The table's rows from each variant's metrics (keyed as ``VARIANTS``), in display units."""
    paper_pc, paper_cmc = paper_values()
    stated = {key: PAPER["reduction_pct_as_stated"][name] for name, key in REDUCTION_KEYS.items()}
    out = []
    for key, label, unit, factor, reduced in ROWS:
        row: dict[str, Any] = {"metric": key, "label": label, "unit": unit}
        for v in VARIANTS:
            row[v.key] = factor * metrics[v.key][key]
        cmc = metrics["cmc"][key]
        row["reduction_vs_pc_pct"] = reduction(metrics["pc"][key], cmc) if reduced else None
        row["reduction_vs_pc-adaptive_pct"] = (
            reduction(metrics["pc-adaptive"][key], cmc) if reduced else None
        )
        row["paper_pc"] = factor * paper_pc[key] if key in paper_pc else None
        row["paper_cmc"] = factor * paper_cmc[key] if key in paper_cmc else None
        row["paper_reduction_pct"] = stated.get(key)
        out.append(row)
    mass = {"metric": "mass_estimate_final_kg", "label": "mass estimate at the end", "unit": "kg"}
    for v in VARIANTS:
        m = metrics[v.key]
        mass[v.key] = m.get("mass_estimate_final_kg", m.get("payload_mass_estimate_final_kg"))
    out.append(mass)
    return out


def _cell(value: Any, digits: int = 4) -> str:
    if value is None:
        return "–"
    if isinstance(value, float):
        return f"{value:.{digits}g}"
    return str(value)


def _pct(value: Any) -> str:
    return "–" if value is None else f"{value:+.1f} %"


def markdown(table: list[dict[str, Any]], true_mass: float) -> str:
    """The table as GitHub markdown, with a legend of its columns."""
    head = [v.label for v in VARIANTS] + [
        "CMC vs PC",
        "CMC vs PC-adaptive",
        "paper PC",
        "paper CMC",
        "paper reduction",
    ]
    lines = [
        "| quantity | unit | " + " | ".join(head) + " |",
        "|---|---|" + "---:|" * len(head),
    ]
    for row in table:
        cells = [_cell(row.get(v.key)) for v in VARIANTS]
        cells += [
            _pct(row.get("reduction_vs_pc_pct")),
            _pct(row.get("reduction_vs_pc-adaptive_pct")),
            _cell(row.get("paper_pc")),
            _cell(row.get("paper_cmc")),
            "–" if row.get("paper_reduction_pct") is None else f"{row['paper_reduction_pct']} %",
        ]
        lines.append(f"| {row['label']} | {row['unit']} | " + " | ".join(cells) + " |")
    legend = [
        "",
        f"True object mass {true_mass:.3f} kg. Reductions are 1 − CMC / baseline (positive: CMC "
        "lower). The step window is the half second after the motion starts; the z errors are "
        "means of x_d − x (positive: below the path). PC-adaptive's mass is its two half "
        "payloads summed; the paper's PC holds its half payloads fixed.",
        "",
    ]
    legend += [f"- **{v.label}** (`{v.controller}`): {v.description}." for v in VARIANTS]
    return "\n".join(lines + legend) + "\n"
