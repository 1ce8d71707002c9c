"""A Rerun recording of a run: the machine in 3D beside its time series, on one timeline.

Where :func:`dualarm.animate.animate` renders one fixed view, a recording (``rerun run.rrd``)
lets one turn the machine, scrub to any instant and read the tracking errors, the internal
wrench, the grasp wrenches and the mass estimate at that instant beside the picture. The
geometry is :func:`dualarm.animate.machine_frames`, so the two show the same machine.

rerun-sdk is optional (``pip install 'dualarm[rerun]'``) and its API changes from one release to
the next: this is written against rerun-sdk 0.46 (``rr.Scalars``, ``rr.TimeColumn(duration=)``).
"""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Any

import numpy as np

from dualarm.animate import ARMS, TRIAD, RunRecord, machine_frames, tracked_paths
from dualarm.files import write_new

#: The timeline every entity is logged on: simulated time, s.
TIMELINE = "sim_time"
#: Each arm's colour, as in the animation (matplotlib's tab:blue and tab:orange).
COLOURS = ((31, 119, 180), (255, 127, 14))
AXES_RGB = ((230, 0, 0), (0, 170, 0), (0, 0, 230))
XYZ = ["x", "y", "z"]


def _series(frames: dict[str, np.ndarray], result: RunRecord) -> dict[str, tuple[np.ndarray, list]]:
    """The time series at the frames' ticks: entity under ``series/`` → (values (K, m), names)."""
    a, ticks = result.arrays, frames["tick"]
    out = {
        "position_error_mm": (1e3 * a["position_error"][ticks], XYZ),
        "orientation_error_deg": (a["orientation_error_deg"][ticks], XYZ),
    }
    if "internal_wrench_excess" in a:
        excess = a["internal_wrench_excess"][ticks]
        for name, part in (
            ("internal_force_N", excess[:, :3]),
            ("internal_moment_Nm", excess[:, 3:]),
        ):
            out[name] = (np.column_stack([part, np.linalg.norm(part, axis=1)]), [*XYZ, "norm"])
    if "true_grasp_wrenches" in a:
        wrenches = a["true_grasp_wrenches"][ticks]
        for i in range(2):
            out[f"grasp_force_N/T{i + 1}"] = (wrenches[:, i, :3], [f"T{i + 1} {c}" for c in XYZ])
            out[f"grasp_moment_Nm/T{i + 1}"] = (wrenches[:, i, 3:], [f"T{i + 1} {c}" for c in XYZ])
    # One estimate per run kind: the object's (cmc), each arm's half (pc-adaptive), the payload's.
    for key, names in (
        ("mass_estimate", ["object"]),
        ("payload_mass_estimates", ["arm 1", "arm 2"]),
        ("payload_mass_estimate", ["payload"]),
    ):
        if key in a:
            values = a[key][ticks]
            out["mass_estimate_kg"] = (values[:, None] if values.ndim == 1 else values, names)
    return out


def _log(
    rr: Any,
    rec: Any,
    result: RunRecord,
    frames: dict[str, np.ndarray],
    series: dict[str, tuple[np.ndarray, list]],
) -> None:
    """Logs everything column-wise, one call per entity: a call per tick and entity costs
    seconds on a whole run. The styles are static, the geometry on the timeline."""
    times = [rr.TimeColumn(TIMELINE, duration=frames["time"])]
    count = len(frames["tick"])

    def strips(entity: str, lines: np.ndarray, radius: float, colour: tuple) -> None:
        """`lines` (K, S, P, 3): S strips of P points at each tick."""
        style = rr.LineStrips3D.from_fields(radii=radius, colors=colour)
        rec.log(entity, style, static=True)
        columns = rr.LineStrips3D.columns(strips=list(lines.reshape(-1, *lines.shape[2:])))
        rec.send_columns(entity, indexes=times, columns=columns.partition([lines.shape[1]] * count))

    desired, actual = tracked_paths(result)
    rec.log(
        "world/path/desired", rr.LineStrips3D([desired], radii=0.004, colors=(0, 0, 0)), static=True
    )
    rec.log(
        "world/path/actual",
        rr.LineStrips3D([actual], radii=0.004, colors=(44, 160, 44)),
        static=True,
    )
    for a in range(frames["joints"].shape[1]):
        arm = f"world/arms/{ARMS[a]}"
        pins = frames["pins"][:, a]
        pivots = np.broadcast_to(frames["pivots"][:, a, :, None], pins.shape)
        barrels = np.stack([pins[:, :, 0], frames["barrel_ends"][:, a]], 2)
        strips(f"{arm}/links", frames["joints"][:, a, None], 0.04, COLOURS[a])
        # The levers from each cylinder's joint to its pins, which sit off the links.
        strips(
            f"{arm}/levers", np.stack([pivots, pins], 3).reshape(count, -1, 2, 3), 0.008, COLOURS[a]
        )
        strips(f"{arm}/barrels", barrels, 0.035, (64, 64, 64))
        strips(f"{arm}/rods", pins, 0.015, (153, 153, 153))
    if "object" in frames:
        size = np.asarray(tomllib.loads(result.scenario_toml)["object"]["size"])
        style = rr.Boxes3D.from_fields(
            half_sizes=size / 2,
            colors=(204, 153, 76),
            fill_mode=rr.components.FillMode.TransparentFillMajorWireframe,
        )
        rec.log("world/object", style, static=True)
        # Rerun's quaternions are (x, y, z, w), the log's (w, x, y, z).
        xyzw = result.arrays["object_quaternion"][frames["tick"]][:, [1, 2, 3, 0]]
        columns = rr.Boxes3D.columns(centers=frames["object"][:, :3, 3], quaternions=xyzw)
        rec.send_columns("world/object", indexes=times, columns=columns)
    poses = frames.get("grasps", frames["flanges"])
    rec.log("world/frames", rr.Arrows3D.from_fields(colors=AXES_RGB, radii=0.006), static=True)
    columns = rr.Arrows3D.columns(
        origins=np.repeat(poses[:, :, :3, 3], 3, axis=1).reshape(-1, 3),
        vectors=TRIAD * poses[:, :, :3, :3].transpose(0, 1, 3, 2).reshape(-1, 3),
    )
    rec.send_columns(
        "world/frames", indexes=times, columns=columns.partition([3 * poses.shape[1]] * count)
    )
    for name, (values, names) in series.items():
        rec.log(f"series/{name}", rr.SeriesLines(names=names), static=True)
        rec.send_columns(
            f"series/{name}", indexes=times, columns=rr.Scalars.columns(scalars=values)
        )


def write_recording(
    result: RunRecord, out: Path | str, *, every: int = 10, overwrite: bool = False
) -> Path:
    """Writes a Rerun recording of `result` to `out` (``.rrd``) and returns its path: the arms
    with their cylinders, the object box and the grasp frames {T1}, {T2} (the flange's frame
    for a single-arm run), the desired and the actual path, and the time series (position and
    orientation error, internal force and moment, grasp wrenches, the mass estimate where the
    controller has one), all every `every` ticks on the timeline ``sim_time`` (s).

    The file is written beside `out` and renamed over it; an existing `out` is replaced only
    with `overwrite`, else :class:`~dualarm.errors.ResultFileError`."""
    try:
        import rerun as rr
    except ImportError as e:
        raise ImportError("write_recording needs rerun-sdk: pip install 'dualarm[rerun]'") from e
    import rerun.blueprint as rrb

    out = Path(out)
    if out.suffix.lower() != ".rrd":
        raise ValueError(f"{out}: a Rerun recording is a .rrd, not {out.suffix or 'no suffix'!r}")
    if every < 1:
        raise ValueError(f"every: must be at least 1 tick, got {every}")
    n = len(result.arrays["time"])
    if n == 0:
        raise ValueError("the run has no ticks to record")
    frames = machine_frames(result, np.arange(0, n, every))
    series = _series(frames, result)
    # One plot per quantity: a common one would squeeze millimetres under kilonewtons.
    plots = dict.fromkeys(name.split("/")[0] for name in series)
    blueprint = rrb.Blueprint(
        rrb.Horizontal(
            rrb.Spatial3DView(origin="world", name="machine"),
            rrb.Grid(*(rrb.TimeSeriesView(origin=f"series/{p}", name=p) for p in plots)),
            column_shares=[3, 2],
        ),
        collapse_panels=True,
    )

    def write(tmp: Path) -> None:
        rec = rr.RecordingStream("dualarm")
        # Wall-clock time of the logging calls means nothing here; sim_time is the only timeline.
        rec.set_log_time_enabled(False)
        rec.save(tmp, default_blueprint=blueprint)
        try:
            rec.send_recording_name(f"{result.scenario_name} ({result.controller})")
            _log(rr, rec, result, frames, series)
            rec.flush()
        finally:
            rec.disconnect()

    return write_new(out, write, overwrite)
