"""Rotation angle between quaternion series, written from the definition (no SciPy)."""

from __future__ import annotations

import numpy as np


def angle_deg(q_desired: np.ndarray, q_actual: np.ndarray) -> np.ndarray:
    """Angle of R_d R^T for (w, x, y, z) unit quaternions, row by row, in degrees."""
    dot = np.abs(np.sum(q_desired * q_actual, axis=1)).clip(0.0, 1.0)
    return np.degrees(2.0 * np.arccos(dot))
