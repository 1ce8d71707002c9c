"""The metrics a comparison compares, and how its reports show them."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

from dualarm._core import metric_info
from dualarm.comparison.objects import controller_kind


@dataclass(frozen=True)
class MetricSpec:
    """A metric of the comparison: its key in ``Result.metrics()``, a label, and the scale and
    unit it is shown in (by default its own). Its own ``unit``, which the CSV files keep, is the
    one the core declares (``dualarm.metric_info()``); empty for a metric this core lacks."""

    key: str
    label: str
    scale: float = 1.0
    shown_unit: str = ""
    unit: str = field(init=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "unit", metric_info().get(self.key, {}).get("unit", ""))
        if not self.shown_unit:
            object.__setattr__(self, "shown_unit", self.unit)


#: The metrics compared, in the order of the tables and the figure's panels: Table II's four
#: maxima, each also outside the step window after the motion starts, and their RMS. A run
#: compares those its core declares (``dualarm.metric_info()``), see :func:`available_metrics`.
METRICS: tuple[MetricSpec, ...] = (
    MetricSpec("position_error_max_m", "position error, max", 1e3, "mm"),
    MetricSpec("position_error_max_excl_step_m", "position error, max outside the step", 1e3, "mm"),
    MetricSpec("position_error_rms_m", "position error, RMS", 1e3, "mm"),
    MetricSpec("orientation_error_max_deg", "orientation error, max"),
    MetricSpec("orientation_error_max_excl_step_deg", "orientation error, max outside the step"),
    MetricSpec("orientation_error_rms_deg", "orientation error, RMS"),
    MetricSpec("internal_force_max_n", "internal force, max"),
    MetricSpec("internal_force_max_excl_step_n", "internal force, max outside the step"),
    MetricSpec("internal_force_rms_n", "internal force, RMS"),
    MetricSpec("internal_moment_max_nm", "internal moment, max"),
    MetricSpec("internal_moment_max_excl_step_nm", "internal moment, max outside the step"),
    MetricSpec("internal_moment_rms_nm", "internal moment, RMS"),
)


def available_metrics(controllers: Sequence[str] = ("pc", "cmc")) -> tuple[MetricSpec, ...]:
    """The :data:`METRICS` that ``dualarm.metric_info()`` declares for every one of
    `controllers` (an older core lacks some of the "outside the step" maxima)."""
    info = metric_info()
    kinds = [controller_kind(c) for c in controllers]
    return tuple(
        m for m in METRICS if m.key in info and all(c in info[m.key]["runs"] for c in kinds)
    )
