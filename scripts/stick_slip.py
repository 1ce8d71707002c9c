#!/usr/bin/env python3
"""The 28 Hz stick-slip cycle on `paper`, before and after its fix, as docs/results.md shows it.

Runs PC, PC-adaptive and CMC with the friction compensation's states on the filtered measured rate
(``controller.arm.friction_states = "measured"``, the cycle) and on the required rate (the
default), and writes ``stick-slip.png`` and ``stick-slip.json`` into ``--out``: the spectra of the
internal force η − η_opt over [2.5, 12] s, the 20-40 Hz share of every 0.5 s window after 2.5 s,
a joint's true rate through a burst (PC and CMC drawn), and the reversal counts.

    .venv/bin/python scripts/stick_slip.py --out docs/figures
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

import dualarm

DT = 1e-3
BAND = (20.0, 40.0)


def reversals_per_100ms(rate: np.ndarray, t: np.ndarray) -> int:
    """The most sign changes of one joint's rate (|q̇| > 1e-3 rad/s on both sides) that start
    within any 100 ms."""
    keep = np.abs(rate) > 1e-3
    s, tk = np.sign(rate[keep]), t[keep]
    times = tk[1:][s[1:] != s[:-1]]
    if len(times) == 0:
        return 0
    return int((np.searchsorted(times, times + 0.1) - np.arange(len(times))).max())


def band_share(force: np.ndarray) -> float:
    """The 20-40 Hz share of the power of the mean-removed force components."""
    f = np.fft.rfftfreq(len(force), DT)
    power = sum(np.abs(np.fft.rfft(c - c.mean())) ** 2 for c in force.T)
    return float(power[(f >= BAND[0]) & (f <= BAND[1])].sum() / power[f > 0].sum())


def analyse(result: dualarm.Result) -> dict:
    a = result.arrays
    t = a["time"]
    rates = np.gradient(a["joint_angles"].reshape(len(t), -1), DT, axis=0)
    after = t >= 2.5
    force = a["internal_wrench_excess"][:, :3]
    windows = [
        (lo, band_share(force[(t >= lo) & (t < lo + 0.5)])) for lo in np.arange(2.5, 11.99, 0.5)
    ]
    f = np.fft.rfftfreq(int(after.sum()), DT)
    spectrum = sum(np.abs(np.fft.rfft(c - c.mean())) ** 2 for c in force[after].T)
    k = int(np.abs(force).max(axis=1).argmax())
    return {
        "share_2p5_12": band_share(force[after]),
        "windows": windows,
        "reversals_per_100ms_after_2p5": max(
            reversals_per_100ms(rates[after, j], t[after]) for j in range(rates.shape[1])
        ),
        "reversals_per_100ms_hold": max(
            reversals_per_100ms(rates[t < 2.0, j], t[t < 2.0]) for j in range(rates.shape[1])
        ),
        "internal_force_max_n": float(np.abs(force).max()),
        "internal_force_max_at_s": float(t[k]),
        "frequency": f,
        "spectrum": spectrum,
        "time": t,
        "arm1_j1_rate": rates[:, 0],
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, required=True)
    out = parser.parse_args().out
    out.mkdir(parents=True, exist_ok=True)
    base = dualarm.Scenario.load("paper")
    runs = {}
    for kind in ("pc", "pc-adaptive", "cmc"):
        for states in ("measured", "required"):
            scenario = base.with_overrides({"controller.arm.friction_states": states})
            runs[kind, states] = analyse(dualarm.Simulator(scenario).run(kind, progress=False))

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(3, 2, figsize=(11, 9))
    for col, kind in enumerate(("pc", "cmc")):
        for states, style in (("measured", "C3"), ("required", "C0")):
            r = runs[kind, states]
            label = (
                f"states on the {'filtered measured' if states == 'measured' else 'required'} rate"
            )
            # Without the zero-frequency bin, which the mean removal leaves at rounding level.
            ax[0, col].semilogy(r["frequency"][1:], r["spectrum"][1:], style, lw=0.8, label=label)
            lows, shares = zip(*r["windows"], strict=True)
            ax[1, col].step(np.add(lows, 0.5), 100 * np.array(shares), style, where="pre")
            t = r["time"]
            burst = (t >= 3.25) & (t < 3.65)
            ax[2, col].plot(t[burst], r["arm1_j1_rate"][burst], style, lw=0.8)
        ax[0, col].axvspan(*BAND, color="0.9")
        ax[0, col].set_xlim(0, 60)
        ax[0, col].set_title(f"{kind.upper()}: spectrum of η − η_opt (force), 2.5-12 s")
        ax[0, col].set_xlabel("frequency [Hz]")
        ax[0, col].legend(fontsize=7)
        ax[1, col].axhline(5, color="k", ls="--", lw=0.8)
        ax[1, col].set_ylabel("20-40 Hz share of the window [%]")
        ax[1, col].set_xlabel("end of the 0.5 s window [s]")
        ax[2, col].set_ylabel("arm 1, J1 true rate [rad/s]")
        ax[2, col].set_xlabel("time [s]")
    fig.tight_layout()
    fig.savefig(out / "stick-slip.png", dpi=110)
    summary = {
        f"{kind}/{states}": {
            k: v for k, v in r.items() if k not in ("frequency", "spectrum", "time", "arm1_j1_rate")
        }
        for (kind, states), r in runs.items()
    }
    (out / "stick-slip.json").write_text(json.dumps(summary, indent=1) + "\n")
    for name, s in summary.items():
        worst = max(s["windows"], key=lambda w: w[1])
        bad = sum(share >= 0.05 for _, share in s["windows"])
        print(
            f"{name:20s} 20-40 Hz share {100 * s['share_2p5_12']:5.1f} %, windows >= 5 %: "
            f"{bad} of {len(s['windows'])} (worst {100 * worst[1]:.0f} % at {worst[0]:.1f} s), "
            f"reversals per 100 ms {s['reversals_per_100ms_after_2p5']} after 2.5 s "
            f"({s['reversals_per_100ms_hold']} in the hold), internal force max "
            f"{s['internal_force_max_n']:.0f} N at {s['internal_force_max_at_s']:.3f} s"
        )


if __name__ == "__main__":
    main()
