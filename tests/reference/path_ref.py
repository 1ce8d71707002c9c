"""The waypoint path of {O}, written from its formula (independent of the Rust code)."""

from __future__ import annotations

import numpy as np


def minimum_jerk(points: list[list[float]], t: np.ndarray) -> np.ndarray:
    """Rest-to-rest x(t) = p_i + (p_{i+1} − p_i)(10τ³ − 15τ⁴ + 6τ⁵), τ = (t − t_i)/(t_{i+1} − t_i),
    held at the first point before its time and at the last after its time; `points` are
    [t, x, y, z] rows."""
    w = np.asarray(points)
    out = np.empty((len(t), 3))
    for k, tk in enumerate(t):
        i = np.clip(np.searchsorted(w[:, 0], tk, side="right") - 1, 0, len(w) - 2)
        tau = np.clip((tk - w[i, 0]) / (w[i + 1, 0] - w[i, 0]), 0.0, 1.0)
        out[k] = w[i, 1:] + (w[i + 1, 1:] - w[i, 1:]) * (10 * tau**3 - 15 * tau**4 + 6 * tau**5)
    return out
