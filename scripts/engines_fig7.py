#!/usr/bin/env python3
"""Fig. 7 (position and orientation errors of {O}) of `paper` on both engines, PC and CMC, on the
machine both simulate (the cylinders lumped), and the engines' difference in the position error,
as the README and docs/engines.md show it.

Writes ``engines-fig7.png`` and ``engines-fig7.json`` (how far apart the engines' {O} runs: RMS and
largest over the run) into ``--out``:

    .venv/bin/python scripts/engines_fig7.py --out docs/figures
"""

from __future__ import annotations

import numpy as np
from figure_output import arguments, write_figure

import dualarm


def main() -> None:
    args = arguments(__doc__)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    runs = {}
    for engine in ("exact", "rapier"):
        scenario = dualarm.Scenario.load("paper").with_overrides(
            {"plant.engine": engine, "plant.lumped_cylinders": True}
        )
        for kind in ("pc", "cmc"):
            runs[engine, kind] = dualarm.Simulator(scenario).run(kind, progress=False).arrays
    fig, ax = plt.subplots(3, 2, figsize=(11, 8), sharex=True)
    summary: dict[str, dict[str, float]] = {}
    for col, kind in enumerate(("pc", "cmc")):
        for engine, style in (("exact", "-"), ("rapier", "--")):
            a = runs[engine, kind]
            for k, name in enumerate("xyz"):
                ax[0, col].plot(
                    a["time"],
                    1e3 * a["position_error"][:, k],
                    f"C{k}",
                    ls=style,
                    lw=0.9,
                    label=f"{engine} $e_{name}$",
                )
                ax[1, col].plot(
                    a["time"], a["orientation_error_deg"][:, k], f"C{k}", ls=style, lw=0.9
                )
        diff = runs["rapier", kind]["position_error"] - runs["exact", kind]["position_error"]
        for k in range(3):
            ax[2, col].plot(runs["exact", kind]["time"], 1e6 * diff[:, k], f"C{k}", lw=0.8)
        ax[2, col].set_ylabel("rapier − exact [µm]")
        apart = np.linalg.norm(
            runs["exact", kind]["object_position"] - runs["rapier", kind]["object_position"],
            axis=1,
        )
        summary[kind] = {
            "object_apart_rms_m": float(np.sqrt(np.mean(apart**2))),
            "object_apart_max_m": float(apart.max()),
        }
        ax[0, col].set_title(f"{kind.upper()}: exact (solid) and rapier (dashed)")
        ax[0, col].set_ylabel("position error [mm]")
        ax[1, col].set_ylabel("orientation error [deg]")
        ax[2, col].set_xlabel("time [s]")
    ax[0, 0].legend(fontsize=7, ncol=2)
    fig.tight_layout()
    write_figure(args.out, "engines-fig7", fig, summary, args.force)


if __name__ == "__main__":
    main()
