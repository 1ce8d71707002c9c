"""The reports of a comparison: its summary and per-variant tables in markdown, and its figure
(one panel per metric, PC against CMC per variant with the diagonal)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from dualarm.comparison.objects import label
from dualarm.comparison.runs import ComparisonRuns

if TYPE_CHECKING:
    from matplotlib.figure import Figure


def _fmt(x: float, digits: int = 3) -> str:
    if not math.isfinite(x):
        return "—"
    return f"{x:.{digits}g}"


def _pct(x: float) -> str:
    if not math.isfinite(x):
        return "—"
    return f"{x:.1f} %".replace("-", "−")


class Comparison(ComparisonRuns):
    """A comparison's runs (:class:`ComparisonRuns`) with their reports: markdown and a figure."""

    def summary_markdown(self) -> str:
        """The summary table in markdown, with the variants left out and the mass errors."""
        names = {c: label(c) for c in self.controllers}
        lines = []
        for c in self.controllers[1:]:
            b, o = names[self.baseline], names[c]
            lines += [
                f"| metric (over the run) | unit | {b} median | {o} median | {o} lower in "
                f"| median reduction 1 − {o}/{b} | 25th–75th percentile |",
                "|---|---|---|---|---|---|---|",
            ]
            specs = {m.key: m for m in self.metrics}
            for s in self.summary():
                if s["controller"] != c:
                    continue
                m = specs[str(s["metric"])]
                lines.append(
                    f"| {m.label} | {m.shown_unit} | {_fmt(m.scale * float(s['baseline_median']))}"
                    f" | {_fmt(m.scale * float(s['median']))} | {s['lower']} of {s['n']} "
                    f"| **{_pct(float(s['median_reduction_pct']))}** "
                    f"| {_pct(float(s['reduction_q25_pct']))} to "
                    f"{_pct(float(s['reduction_q75_pct']))} |"
                )
            lines.append("")
        mass = self.mass_error_summary()
        estimating = self.estimating()
        parts = []
        for c in estimating:
            part = f"{names[c]} {_fmt(mass[c][0], 2)} % and {_fmt(mass[c][1], 2)} %"
            errors = [self.runs[c][i].mass_error_pct() for i in self.counted()]
            within = sum(abs(e) <= 1.5 for e in errors if math.isfinite(e))
            part += f", within ±1.5 % at the end in {within} of {len(errors)}"
            flags = [self.runs[c][i].metrics.get("mass_converged") for i in self.counted()]
            if any(f is not None for f in flags):
                part += (
                    f", over the last 2 s (mass_converged) in "
                    f"{sum(f is True for f in flags)} of {len(flags)}"
                )
            parts.append(part)
        parts += [f"{names[c]} has none" for c in self.controllers if c not in estimating]
        payload = any(
            math.isnan(r.value("mass_estimate_final_kg"))
            and math.isfinite(r.value("payload_mass_estimate_final_kg"))
            for c in estimating
            for r in self.runs[c]
        )
        lines.append(
            "Final mass estimate error, median and largest |error| over the variants: "
            + "; ".join(parts)
            + (" (a PC run's estimate: its two arms' half payloads summed)" if payload else "")
            + "."
        )
        n = len(self.variants)
        bad = [
            f"{v.name} ({self.status(i)})" for i, v in enumerate(self.variants) if not self.ok(i)
        ]
        length = "each scenario's duration" if self.duration is None else f"{self.duration:g} s"
        lines.append(
            f"{n - len(bad)} of {n} variants counted ({length} per run); "
            + (
                "left out, a run did not complete: " + ", ".join(bad)
                if bad
                else "every run completed"
            )
            + "."
        )
        return "\n".join(lines) + "\n"

    def to_markdown(self) -> str:
        """The summary table, then one row per variant (each metric as baseline / other)."""
        names = [label(c) for c in self.controllers]
        head = ["variant", "mass (kg)", "com (mm)", "guess", "noise seed"]
        head += [f"{m.label} ({m.shown_unit}) {' / '.join(names)}" for m in self.metrics]
        estimating = self.estimating()
        head += [f"{label(c)} mass error (%)" for c in estimating] + ["status"]
        lines = [
            "## Summary",
            "",
            self.summary_markdown(),
            "## Per variant",
            "",
            "| " + " | ".join(head) + " |",
            "|" + "---|" * len(head),
        ]
        for i, v in enumerate(self.variants):
            com = ", ".join(f"{1e3 * x:g}" for x in v.com_m)
            cells = [
                v.name,
                f"{v.mass_kg:g}",
                f"({com})",
                f"{100 * v.guess_ratio:g} %",
                "off" if v.noise_seed is None else str(v.noise_seed),
            ]
            for m in self.metrics:
                cells.append(
                    " / ".join(
                        _fmt(m.scale * self.runs[c][i].value(m.key)) for c in self.controllers
                    )
                )
            cells += [_fmt(self.runs[c][i].mass_error_pct(), 2) for c in estimating]
            cells.append(self.status(i))
            lines.append("| " + " | ".join(cells) + " |")
        return "\n".join(lines) + "\n"

    def plot(self, path: Path | str | None = None) -> Figure:
        """One panel per metric: the baseline (PC) on x, the other controller (CMC) on y, one
        point per counted variant (colour: mass; triangles: noisy sensors), the diagonal drawn
        (below it the other controller is lower). Log axes where the values span more than a
        factor of three. Saved to `path` when given; needs matplotlib (the ``plot`` extra)."""
        from matplotlib import colormaps
        from matplotlib.cm import ScalarMappable
        from matplotlib.colors import Normalize
        from matplotlib.figure import Figure
        from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

        other = self.controllers[1]
        cols = 3
        rows = math.ceil(len(self.metrics) / cols)
        fig = Figure(figsize=(4.0 * cols, 3.7 * rows), layout="constrained")
        axes = np.atleast_1d(fig.subplots(rows, cols)).ravel()
        masses = np.array([v.mass_kg for v in self.variants])
        norm = Normalize(masses.min(), masses.max() if masses.max() > masses.min() else None)
        cmap = colormaps["viridis"]
        ok = np.array([self.ok(i) for i in range(len(self.variants))], dtype=bool)
        noisy = np.array([v.noise for v in self.variants], dtype=bool)
        summary = {s["metric"]: s for s in self.summary() if s["controller"] == other}
        for ax, m in zip(axes, self.metrics, strict=False):
            x = np.array([m.scale * r.value(m.key) for r in self.runs[self.baseline]])
            y = np.array([m.scale * r.value(m.key) for r in self.runs[other]])
            keep = ok & np.isfinite(x) & np.isfinite(y)
            for marker, sel in (("o", keep & ~noisy), ("^", keep & noisy)):
                ax.scatter(x[sel], y[sel], c=cmap(norm(masses[sel])), marker=marker, s=28, zorder=3)
            values = np.concatenate([x[keep], y[keep]])
            if values.size:
                lo, hi = float(values.min()), float(values.max())
                log = lo > 0.0 and hi / lo > 3.0
                if log:
                    lo, hi = lo / 1.25, hi * 1.25
                    ax.set_xscale("log")
                    ax.set_yscale("log")
                    for axis in (ax.xaxis, ax.yaxis):
                        axis.set_major_locator(LogLocator(subs=(1.0, 2.0, 5.0)))
                        axis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
                        axis.set_minor_formatter(NullFormatter())
                else:
                    pad = 0.08 * (hi - lo) if hi > lo else max(abs(hi), 1.0) * 0.1
                    lo, hi = lo - pad, hi + pad
                ax.plot([lo, hi], [lo, hi], color="0.4", lw=1.0, ls="--", zorder=2)
                ax.set_xlim(lo, hi)
                ax.set_ylim(lo, hi)
                ax.set_aspect("equal", adjustable="box")
            s = summary[m.key]
            ax.set_title(
                f"{m.label}\n{label(other)} lower in {s['lower']} of {s['n']}, median "
                f"{_pct(float(s['median_reduction_pct']))}",
                fontsize=9,
            )
            ax.set_xlabel(f"{label(self.baseline)} [{m.shown_unit}]")
            ax.set_ylabel(f"{label(other)} [{m.shown_unit}]")
            ax.grid(True, alpha=0.3, which="both")
        for ax in axes[len(self.metrics) :]:
            ax.set_visible(False)
        fig.colorbar(
            ScalarMappable(norm=norm, cmap=cmap),
            ax=list(axes[: len(self.metrics)]),
            label="object mass [kg] (triangles: noisy sensors)",
            shrink=0.6,
        )
        fig.suptitle(
            f"{label(other)} against {label(self.baseline)} over {int(ok.sum())} variants "
            "(below the diagonal: lower)"
        )
        if path is not None:
            fig.savefig(path, dpi=110)
        return fig

    def __repr__(self) -> str:
        other = self.controllers[1]
        lower = ", ".join(
            f"{s['metric']} {s['lower']}/{s['n']}"
            for s in self.summary()
            if s["controller"] == other
        )
        return (
            f"Comparison({len(self.variants)} variants, {' vs '.join(self.controllers)}, "
            f"{len(self.excluded)} excluded; {other} lower in: {lower})"
        )
