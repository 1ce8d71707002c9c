"""Figures with matplotlib (an optional dependency: ``pip install dualarm[plot]``).

Every function returns the :class:`matplotlib.figure.Figure` it drew and saves it when given a
path. They build figures without pyplot, so they neither switch the caller's backend nor touch
pyplot's global state (they are safe from threads and in notebooks: display the returned figure).
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from dualarm.hydraulics import CylinderRun

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from dualarm.linear import Modes


def _figure(rows: int, size: tuple[float, float], sharex: bool = True) -> tuple[Figure, Any]:
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, layout="constrained")
    return fig, fig.subplots(rows, 1, sharex=sharex)


def _finish(fig: Figure, path: Path | str | None, dpi: int) -> Figure:
    if path is not None:
        fig.savefig(path, dpi=dpi)
    return fig


def plot_cylinder_run(
    run: CylinderRun, command: np.ndarray, path: Path | str | None = None
) -> Figure:
    """Command and spool, stroke, rate and chamber pressures of a cylinder run."""
    fig, ax = _figure(4, (7, 8))
    ax[0].step(run.t[:-1], command, where="post", label="command")
    ax[0].plot(run.t, run.spool, label="spool")
    ax[0].set_ylabel("valve [-]")
    ax[1].plot(run.t, 1e3 * run.x)
    ax[1].set_ylabel("stroke [mm]")
    ax[2].plot(run.t, 1e3 * run.v)
    ax[2].set_ylabel("rate [mm/s]")
    ax[3].plot(run.t, run.pa / 1e5, label="$p_a$ (piston side)")
    ax[3].plot(run.t, run.pb / 1e5, label="$p_b$ (rod side)")
    ax[3].set_ylabel("pressure [bar]")
    ax[3].set_xlabel("time [s]")
    for a in (ax[0], ax[3]):
        a.legend(loc="best")
    for a in ax:
        a.grid(True, alpha=0.3)
    fig.suptitle("Crane lift cylinder (80/45 mm, 100 L/min valve) lifting 500 kg")
    return _finish(fig, path, 110)


def plot_singular_values(report: dict, path: Path | str | None = None) -> Figure:
    """Smallest singular value of each arm's Jacobian along the path."""
    fig, ax = _figure(1, (7, 3.2))
    for side, style in (("left", "-"), ("right", ":")):
        ax.plot(report["times"], report[side]["min_singular_value"], style, label=f"{side} arm")
    ax.axhline(0.15, color="k", lw=0.8, ls="--", label="0.15 m floor")
    ax.set_xlabel("time [s]")
    ax.set_ylabel(r"$\sigma_{min}(J)$ [m]")
    ax.set_ylim(bottom=0.0)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="lower right")
    ax.set_title("Smallest singular value of the 6x7 Jacobian (angular rows x 1 m)")
    return _finish(fig, path, 110)


def _tracking_errors(position: Any, orientation: Any, arrays: dict[str, np.ndarray]) -> None:
    """The x, y, z components of one run's position (mm) and orientation (deg) errors."""
    t = arrays["time"]
    for k, name in enumerate("xyz"):
        position.plot(t, 1e3 * arrays["position_error"][:, k], label=f"$e_{name}$")
        orientation.plot(t, arrays["orientation_error_deg"][:, k], label=f"$\\phi_{name}$")
    position.set_ylabel("position error [mm]")
    orientation.set_ylabel("orientation error [deg]")


def plot_single_arm(
    arrays: dict[str, np.ndarray],
    payload_mass: float,
    path: Path | str | None = None,
    hold: float = 2.0,
) -> Figure:
    """Flange position and orientation errors, valve commands and the payload mass estimate of a
    single-arm run, with the hold and the half second after it (the velocity step) shaded."""
    t = arrays["time"]
    fig, ax = _figure(4, (7, 9))
    for a in ax:
        a.axvspan(0.0, hold, color="0.92", lw=0)
        a.axvspan(hold, hold + 0.5, color="0.82", lw=0)
    _tracking_errors(ax[0], ax[1], arrays)
    for j in range(arrays["valve_commands"].shape[1]):
        ax[2].plot(t, arrays["valve_commands"][:, j], lw=0.8, label=f"J{j + 1}")
    ax[2].set_ylabel("valve command [-]")
    ax[3].plot(t, arrays["payload_mass_estimate"], label="estimate")
    ax[3].axhline(payload_mass, color="k", ls="--", lw=0.8, label="truth")
    ax[3].set_ylabel("payload mass [kg]")
    ax[3].set_xlabel("time [s]")
    for a in ax:
        a.legend(loc="upper right", fontsize=7, ncol=4)
    return _finish(fig, path, 120)


def _shade(ax: Any, hold: float, end: float) -> None:
    """The hold shaded, the velocity step at its end marked, and the step window after it."""
    for a in np.atleast_1d(ax):
        a.axvspan(0.0, hold, color="0.93", lw=0)
        a.axvspan(hold, min(hold + 0.5, end), color="0.97", lw=0)
        a.axvline(hold, color="0.4", lw=0.8, ls="-.", gid="velocity step")


def _internal(arrays: dict[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """‖force‖ and ‖moment‖ of η − η_opt per tick."""
    d = arrays["internal_wrench_excess"]
    return np.linalg.norm(d[:, :3], axis=1), np.linalg.norm(d[:, 3:], axis=1)


def plot_fig7(
    pc: dict[str, np.ndarray],
    cmc: dict[str, np.ndarray],
    path: Path | str | None = None,
    hold: float = 2.0,
) -> Figure:
    """The paper's Fig. 7: position and orientation errors of {O}, PC solid, CMC dashed; the
    hold shaded, the velocity step marked (dash-dot) and the half-second step window after it."""
    fig, ax = _figure(2, (7, 6))
    _shade(ax, hold, float(pc["time"][-1]))
    colors = ("C0", "C1", "C2")
    for k, name in enumerate("xyz"):
        ax[0].plot(pc["time"], 1e3 * pc["position_error"][:, k], colors[k], label=f"PC $e_{name}$")
        ax[0].plot(
            cmc["time"],
            1e3 * cmc["position_error"][:, k],
            colors[k],
            ls="--",
            label=f"CMC $e_{name}$",
        )
        ax[1].plot(pc["time"], pc["orientation_error_deg"][:, k], colors[k])
        ax[1].plot(cmc["time"], cmc["orientation_error_deg"][:, k], colors[k], ls="--")
    ax[0].set_ylabel("position error [mm]")
    ax[1].set_ylabel("orientation error [deg]")
    ax[1].set_xlabel(f"time [s] (0-{hold:g} s hold, velocity step at {hold:g} s, then the path)")
    ax[0].legend(fontsize=7, ncol=3)
    return _finish(fig, path, 120)


def plot_fig8(
    pc: dict[str, np.ndarray],
    cmc: dict[str, np.ndarray],
    path: Path | str | None = None,
    hold: float = 2.0,
) -> Figure:
    """The paper's Fig. 8: internal force and moment beyond the minimum-contact share."""
    fig, ax = _figure(2, (7, 6))
    _shade(ax, hold, float(pc["time"][-1]))
    for arrays, style, label in ((pc, "-", "PC"), (cmc, "--", "CMC")):
        f, m = _internal(arrays)
        ax[0].plot(arrays["time"], f, "k", ls=style, label=label)
        ax[1].plot(arrays["time"], m, "k", ls=style, label=label)
    ax[0].set_ylabel(r"$\|\eta - \eta_{opt}\|$ force [N]")
    ax[1].set_ylabel(r"$\|\eta - \eta_{opt}\|$ moment [N m]")
    ax[1].set_xlabel("time [s]")
    ax[0].legend()
    return _finish(fig, path, 120)


def plot_fig9(
    cmc: dict[str, np.ndarray],
    true_mass: float,
    path: Path | str | None = None,
    hold: float = 2.0,
    wrist: dict[str, np.ndarray] | None = None,
) -> Figure:
    """The paper's Fig. 9: the estimated object mass against the true mass; with `wrist`, the
    wrist-sensor estimator's too (CMC with ``controller.object.estimator = "wrist"``)."""
    fig, ax = _figure(1, (7, 3.5))
    _shade(ax, hold, float(cmc["time"][-1]))
    ax.plot(cmc["time"], cmc["mass_estimate"], label="estimate (CMC)")
    if wrist is not None:
        ax.plot(wrist["time"], wrist["mass_estimate"], label="estimate (CMC, wrist estimator)")
    ax.axhline(true_mass, color="k", ls="--", lw=0.8, label=f"true {true_mass:.3f} kg")
    ax.fill_between(
        cmc["time"], 0.985 * true_mass, 1.015 * true_mass, color="C2", alpha=0.15, label="±1.5 %"
    )
    ax.set_ylabel("object mass [kg]")
    ax.set_xlabel("time [s]")
    ax.legend()
    return _finish(fig, path, 120)


def plot_dual_arm(
    arrays: dict[str, np.ndarray],
    true_mass: float,
    controller: str,
    path: Path | str | None = None,
    hold: float = 2.0,
) -> Figure:
    """One dual-arm run: {O}'s position and orientation errors, the internal force and moment
    beyond the minimum-contact share, and the mass estimate the controller logs, if any (CMC:
    θ̂_O's; PC: the two arms' payload estimates summed); `controller` labels the figure."""
    t = arrays["time"]
    fig, ax = _figure(4, (7, 9))
    _shade(ax, hold, float(t[-1]))
    _tracking_errors(ax[0], ax[1], arrays)
    f, m = _internal(arrays)
    ax[2].plot(t, f, "k", label="force [N]")
    ax[2].plot(t, m, "k", ls=":", label="moment [N m]")
    ax[2].set_ylabel(r"$\|\eta - \eta_{opt}\|$")
    # Whichever mass estimate the run's controller logs (CMC: θ̂_O's; PC: its arms' payloads).
    if "mass_estimate" in arrays:
        ax[3].plot(t, arrays["mass_estimate"], label="estimate")
    elif "payload_mass_estimates" in arrays:
        ax[3].plot(t, arrays["payload_mass_estimates"].sum(1), label="payload estimates summed")
    ax[3].axhline(true_mass, color="k", ls="--", lw=0.8, label=f"true {true_mass:.3f} kg")
    ax[3].set_ylabel("object mass [kg]")
    ax[3].set_xlabel("time [s]")
    for a in ax:
        a.legend(loc="upper right", fontsize=7, ncol=3)
    fig.suptitle(f"{controller.upper()}: the object held by both arms")
    return _finish(fig, path, 120)


def plot_contact(
    pc: dict[str, np.ndarray],
    cmc: dict[str, np.ndarray],
    true_mass: float,
    path: Path | str | None = None,
) -> Figure:
    """A run with supports (``pick-carry-place``), PC in the left column and CMC in the right:
    the supports' normal and friction force on the object, its gap to the nearest support, the
    internal force and moment beyond the minimum-contact share, and CMC's mass estimate."""
    fig = _figure(5, (11, 11))[0]
    fig.clear()
    ax = fig.subplots(5, 2, sharex=True)
    for col, (arrays, name) in enumerate(((pc, "PC"), (cmc, "CMC"))):
        t = arrays["time"]
        forces = arrays["support_forces"]
        ax[0, col].plot(t, 1e-3 * forces[:, 0], "C0", lw=0.8, label="normal")
        ax[0, col].plot(t, 1e-3 * forces[:, 1], "C3", lw=0.8, label="friction")
        ax[0, col].set_ylabel("support force [kN]")
        ax[0, col].set_title(name)
        ax[0, col].legend(fontsize=7)
        ax[1, col].plot(t, 1e3 * arrays["support_gap"], "k", lw=0.8)
        ax[1, col].set_ylabel("gap to support [mm]")
        ax[1, col].set_yscale("symlog", linthresh=0.01)
        f, m = _internal(arrays)
        ax[2, col].plot(t, f, "k", lw=0.8)
        ax[2, col].set_ylabel(r"$\|\eta - \eta_{opt}\|$ [N]")
        ax[3, col].plot(t, m, "k", lw=0.8)
        ax[3, col].set_ylabel(r"$\|\eta - \eta_{opt}\|$ [N m]")
        if "mass_estimate" in arrays:
            ax[4, col].plot(t, arrays["mass_estimate"], label="estimate")
        ax[4, col].axhline(true_mass, color="k", ls="--", lw=0.8, label=f"true {true_mass:.1f} kg")
        ax[4, col].set_ylabel("object mass [kg]")
        ax[4, col].set_xlabel("time [s]")
        ax[4, col].legend(fontsize=7)
    return _finish(fig, path, 110)


def plot_modes(
    modes: Modes, top: int | None = None, path: Path | str | None = None, labels: int = 5
) -> Figure:
    """The poles of a linearised loop: frequency (Hz) against damping ratio, one colour per
    dominant subsystem, the `labels` least damped numbered as in :meth:`Modes.table`. Only the
    `top` least damped modes when given, else all; integrators (no damping) and closure modes
    (:meth:`Modes.least_damped` leaves both out) are counted in the title. A real mode sits at
    0 Hz and damping 1; a negative one (an alternation from tick to tick) at the Nyquist
    frequency, the dashed line. The frequency axis is linear up to 1 Hz and logarithmic above."""
    from matplotlib import colormaps

    shown = modes.least_damped(len(modes) if top is None else top)
    fig, ax = _figure(1, (7, 4.5))
    groups: dict[str, list[int]] = {}
    for k, mode in enumerate(shown):
        groups.setdefault(mode.dominant, []).append(k)
    # A loop has a few dozen subsystems: 20 colours, then the same colours with other markers.
    palette = colormaps["tab20"]
    for g, (name, members) in enumerate(sorted(groups.items())):
        ax.scatter(
            [shown[k].damping for k in members],
            [shown[k].frequency_hz for k in members],
            s=18,
            color=palette(g % 20),
            marker="os^D"[g // 20 % 4],
            label=name,
        )
    for k, mode in enumerate(shown[:labels]):
        ax.annotate(
            str(k + 1),
            (mode.damping, mode.frequency_hz),
            xytext=(4, 4),
            textcoords="offset points",
            fontsize=8,
        )
    m = modes.model
    ax.axhline(0.5 / m.period, color="0.5", lw=0.8, ls="--")
    ax.text(
        0.99, 0.5 / m.period, "Nyquist", transform=ax.get_yaxis_transform(), ha="right", va="top"
    )
    ax.set_xlabel("damping ratio [-]")
    # Logarithmic above 1 Hz, where the pairs spread over decades, linear below to keep 0 Hz.
    ax.set_yscale("symlog", linthresh=1.0)
    ax.set_ylim(bottom=0.0)
    ax.set_ylabel("frequency [Hz]")
    ax.grid(True, alpha=0.3)
    if groups:
        ax.legend(
            title="dominant",
            fontsize=7,
            ncol=1 + len(groups) // 16,
            loc="upper left",
            bbox_to_anchor=(1.01, 1.0),
        )
    ax.set_title(
        f"{m.controller} at {m.at:.3f} s: {len(shown)} of {len(modes)} modes "
        f"({modes.integrators} integrators, {modes.closure_modes} closure modes not shown)",
        fontsize=10,
    )
    return _finish(fig, path, 120)
