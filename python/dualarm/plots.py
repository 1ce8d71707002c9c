"""Figures with matplotlib (an optional dependency: ``pip install dualarm[plot]``)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from dualarm.hydraulics import CylinderRun


def plot_cylinder_run(run: CylinderRun, command: np.ndarray, path: Path) -> None:
    """Plot command and spool, stroke, rate and chamber pressures of a run to ``path``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(4, 1, sharex=True, figsize=(7, 8), constrained_layout=True)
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
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_singular_values(report: dict, path: Path) -> None:
    """Smallest singular value of each arm's Jacobian along the path, saved to ``path``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 3.2), constrained_layout=True)
    for side, style in (("left", "-"), ("right", ":")):
        ax.plot(report["times"], report[side]["min_singular_value"], style, label=f"{side} arm")
    ax.axhline(0.15, color="k", lw=0.8, ls="--", label="0.15 m floor")
    ax.set_xlabel("time [s]")
    ax.set_ylabel(r"$\sigma_{min}(J)$ [m]")
    ax.set_ylim(bottom=0.0)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="lower right")
    ax.set_title("Smallest singular value of the 6x7 Jacobian (angular rows x 1 m)")
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_single_arm(arrays: dict[str, np.ndarray], payload_mass: float, path: Path) -> None:
    """Flange position and orientation errors, valve commands and the payload mass estimate of a
    single-arm run, with the 0–2 s hold and the velocity-step window shaded."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = arrays["time"]
    fig, ax = plt.subplots(4, 1, sharex=True, figsize=(7, 9), constrained_layout=True)
    for a in ax:
        a.axvspan(0.0, 2.0, color="0.92", lw=0)
        a.axvspan(2.0, 2.5, color="0.82", lw=0)
    for k, name in enumerate("xyz"):
        ax[0].plot(t, 1e3 * arrays["position_error"][:, k], label=f"$e_{name}$")
        ax[1].plot(t, arrays["orientation_error_deg"][:, k], label=f"$\\phi_{name}$")
    ax[0].set_ylabel("position error [mm]")
    ax[1].set_ylabel("orientation error [deg]")
    for j in range(arrays["valve_commands"].shape[1]):
        ax[2].plot(t, arrays["valve_commands"][:, j], lw=0.8, label=f"J{j + 1}")
    ax[2].set_ylabel("valve command [-]")
    ax[3].plot(t, arrays["payload_mass_estimate"], label="estimate")
    ax[3].axhline(payload_mass, color="k", ls="--", lw=0.8, label="truth")
    ax[3].set_ylabel("payload mass [kg]")
    ax[3].set_xlabel("time [s]")
    for a in ax:
        a.legend(loc="upper right", fontsize=7, ncol=4)
    fig.savefig(path, dpi=120)
    plt.close(fig)
