"""An animation of a run: the arms, their cylinders, the held object and its path, frame by frame.

A run's plots show how well the object tracked its path; this shows what the machine did to get
there, which is where a wrong grasp, a joint running into an end stop or an elbow flipping
becomes obvious. :func:`animate` writes a ``.gif`` (Pillow) or an ``.mp4`` (ffmpeg) with
matplotlib's 3D axes (an optional dependency: ``pip install dualarm[plot]``), built without
pyplot, so it neither switches the caller's backend nor touches pyplot's global state.

Every picture comes from :func:`machine_frames`: the geometry at the ticks asked for, from the
logged joint angles and object pose through the arm model's own forward kinematics, as plain
arrays that a test can check against the model and that :mod:`dualarm.view` logs to Rerun.
"""

from __future__ import annotations

import tomllib
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

from dualarm._core import ArmModel, Scenario
from dualarm.files import write_new

if TYPE_CHECKING:
    from matplotlib.figure import Figure


class RunRecord(Protocol):
    """What the pictures of a run read of it: a :class:`dualarm.Result` is one. Typed by its
    shape, so that the pictures need nothing of the module that runs and saves results."""

    arrays: dict[str, np.ndarray]
    scenario_toml: str
    scenario_name: str
    controller: str

    @property
    def scenario(self) -> Scenario: ...


DOF = 7
CYLINDERS = 3
#: Arm i of a run's logs (arm 1 is the left one; a single-arm run drives the left arm).
ARMS = ("left", "right")
#: The world's mirror plane x = 0, which takes the left arm and grasp to the right ones.
MIRROR = np.diag([-1.0, 1.0, 1.0, 1.0])
#: The box's corners in {O} in units of its half edges; corner i has bit k set for +x_k.
CORNERS = np.array([[(i >> k & 1) * 2.0 - 1.0 for k in range(3)] for i in range(8)])
#: Its six faces as corner indices, each in order round the face.
FACES = np.array(
    [[0, 1, 3, 2], [4, 5, 7, 6], [0, 1, 5, 4], [2, 3, 7, 6], [0, 2, 6, 4], [1, 3, 7, 5]]
)
#: Length of a frame's axis arrows (m): visible beside a 0.4 m box edge, short of the next frame.
TRIAD = 0.15


def rotation_rpy(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """The scenario's ``rpy_deg`` convention, in radians: R = R_z(yaw) R_y(pitch) R_x(roll)."""
    (cr, cp, cy), (sr, sp, sy) = np.cos([roll, pitch, yaw]), np.sin([roll, pitch, yaw])
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def rotation_quaternion(q: np.ndarray) -> np.ndarray:
    """Rotation matrices (..., 3, 3) of unit quaternions (..., 4) ordered (w, x, y, z) as logged."""
    w, x, y, z = np.moveaxis(np.asarray(q, dtype=float), -1, 0)
    return np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
            np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
            np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
        ],
        -2,
    )


def _pose(spec: dict) -> np.ndarray:
    """The 4×4 pose of a scenario's ``{xyz, rpy_deg}`` table."""
    pose = np.eye(4)
    pose[:3, :3] = rotation_rpy(*np.radians(spec["rpy_deg"]))
    pose[:3, 3] = spec["xyz"]
    return pose


def machine_frames(result: RunRecord, ticks: Sequence[int] | np.ndarray) -> dict[str, np.ndarray]:
    """The machine's geometry at the given ticks of `result` (K of them, A arms), world axes, m:

    - ``tick`` (K,), ``time`` (K,) s;
    - ``joints`` (K, A, 9, 3): each arm's base origin, its seven joint origins, its flange;
    - ``flanges`` (K, A, 4, 4): each flange's pose;
    - ``pins`` (K, A, 3, 2, 3): barrel and rod pin of each cylinder (their distance is the
      cylinder's length);
    - ``pivots`` (K, A, 3, 3): the origin of each cylinder's joint, the third corner of its
      triangle (the pins are fixed to the links at constant distances from it);
    - ``barrel_ends`` (K, A, 3, 3): where each barrel ends when drawn as long as the closed
      cylinder, so that the rod shows beyond it as long as the stroke;

    and for a dual-arm run the held object: ``object`` (K, 4, 4) the pose of {O}, ``box``
    (K, 8, 3) the box's corners (corner i has bit k set for the + side of axis k of {O}) and
    ``grasps`` (K, 2, 4, 4) the poses of {T1} and {T2}.
    """
    arrays = result.arrays
    ticks = np.asarray(ticks, dtype=int)
    n = len(arrays["time"])
    if ticks.ndim != 1 or ticks.size == 0 or ticks.min() < 0 or ticks.max() >= n:
        raise ValueError(f"ticks: must be a non-empty list of ticks in [0, {n}) of the run")
    count = len(ticks)
    q = arrays["joint_angles"][ticks]
    if q.ndim == 2:  # one arm's run: (K, 7), without the arms' axis of a dual-arm one
        q = q[:, None]
    arms = q.shape[1]
    scenario = result.scenario
    joints = np.empty((count, arms, DOF + 2, 3))
    flanges = np.empty((count, arms, 4, 4))
    pins = np.empty((count, arms, CYLINDERS, 2, 3))
    pivots = np.empty((count, arms, CYLINDERS, 3))
    closed = np.empty((arms, CYLINDERS))
    for a in range(arms):
        model = ArmModel.from_scenario(scenario, arm=ARMS[a])
        d = model.description()
        closed[a] = d["lengths_at_zero_stroke"]
        joints[:, a, 0] = d["base"][:3, 3]
        for k in range(count):
            poses = model.body_poses(q[k, a])
            joints[k, a, 1 : DOF + 1] = poses[:DOF, :3, 3]
            flanges[k, a] = poses[DOF - 1] @ d["flange"]
            # The barrel's frame sits at its pin, the rod's at the rod pin (x along the cylinder).
            pins[k, a] = poses[DOF:, :3, 3].reshape(CYLINDERS, 2, 3)
        joints[:, a, -1] = flanges[:, a, :3, 3]
        pivots[:, a] = joints[:, a, 1 + np.asarray(d["cylinder_joints"])]
    axis = pins[..., 1, :] - pins[..., 0, :]
    length = np.linalg.norm(axis, axis=-1, keepdims=True)
    # An end stop is a stiff spring, so a cylinder can sit a hair shorter than closed.
    barrel = np.minimum(closed[..., None], length)
    frames = {
        "tick": ticks,
        "time": arrays["time"][ticks],
        "joints": joints,
        "flanges": flanges,
        "pins": pins,
        "pivots": pivots,
        "barrel_ends": pins[..., 0, :] + axis / length * barrel,
    }
    if arms == 2:
        table = tomllib.loads(result.scenario_toml)["object"]
        obj = np.tile(np.eye(4), (count, 1, 1))
        obj[:, :3, :3] = rotation_quaternion(arrays["object_quaternion"][ticks])
        obj[:, :3, 3] = arrays["object_position"][ticks]
        half = CORNERS * np.asarray(table["size"]) / 2
        left = _pose(table["grasp_left"])
        frames["object"] = obj
        frames["box"] = obj[:, None, :3, 3] + half @ obj[:, :3, :3].transpose(0, 2, 1)
        frames["grasps"] = obj[:, None] @ np.stack([left, MIRROR @ left @ MIRROR])
    return frames


def tracked_paths(result: RunRecord) -> tuple[np.ndarray, np.ndarray]:
    """Desired and actual path (N, 3) of what the run tracks: {O} with two arms, else the flange."""
    a = result.arrays
    if "object_position" in a:
        return a["desired_object_position"], a["object_position"]
    return a["desired_flange_position"], a["flange_position"]


def _row_period(result: RunRecord) -> float:
    """Simulated time between the log's rows: the control period × ``log.every``."""
    table = tomllib.loads(result.scenario_toml)
    every = table.get("log", {}).get("every", 1)
    return float(table["plant"]["control_period"]) * every


def _frame_ticks(
    result: RunRecord, fps: float, every: int | None, seconds: float | None
) -> np.ndarray:
    """Every `every`-th tick (by default those of real time at `fps`), of the first `seconds`."""
    if not fps > 0:
        raise ValueError(f"fps: must be > 0, got {fps}")
    dt = _row_period(result)
    if every is None:
        every = max(1, round(1.0 / (fps * dt)))
    if every < 1:
        raise ValueError(f"every: must be at least 1 tick, got {every}")
    n = len(result.arrays["time"])
    if seconds is not None:
        if not seconds > 0:
            raise ValueError(f"seconds: must be > 0, got {seconds}")
        n = min(n, round(seconds / dt))
    if n == 0:
        raise ValueError("the run has no ticks to draw")
    return np.arange(0, n, every)


def _scene(result: RunRecord, frames: dict[str, np.ndarray], dpi: int) -> tuple[Figure, Callable]:
    """The figure with every artist made once, and a function that moves them to frame k: setting
    data on existing artists is several times faster than drawing the axes anew."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.ticker import MultipleLocator
    from mpl_toolkits.mplot3d.art3d import Line3DCollection, Poly3DCollection

    desired, actual = tracked_paths(result)
    arrays = result.arrays
    fig = Figure(figsize=(8, 6), dpi=dpi)
    # mplot3d leaves a wide margin round its box: the axes take the whole figure.
    fig.subplots_adjust(left=0, right=1, bottom=0.02, top=0.95)
    FigureCanvasAgg(fig)
    ax: Any = fig.add_subplot(projection="3d")
    ax.set_title(f"{result.scenario_name}: {result.controller}")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    points = [frames["joints"].reshape(-1, 3), frames["pins"].reshape(-1, 3), desired, actual]
    if "box" in frames:
        points.append(frames["box"].reshape(-1, 3))
    points = np.concatenate(points)
    low, high = points.min(axis=0) - 0.1, points.max(axis=0) + 0.1
    ax.set_xlim(low[0], high[0])
    ax.set_ylim(low[1], high[1])
    ax.set_zlim(low[2], high[2])
    ax.set_box_aspect(high - low)
    # Half-metre ticks: the default crowds the labels of a short axis.
    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        axis.set_major_locator(MultipleLocator(0.5))
    # From behind and above the bases, left arm on the left: both arms and the object between
    # them stay in view along the whole path.
    ax.view_init(elev=25, azim=-60)

    ax.plot(*desired.T, "k--", lw=1, label="desired path")
    (path,) = ax.plot([], [], [], color="tab:green", lw=1.5, label="actual path")
    ax.legend(loc="upper left", fontsize="small")
    colours = ("tab:blue", "tab:orange")
    links, brackets, barrels, rods = [], [], [], []
    for a in range(frames["joints"].shape[1]):
        (line,) = ax.plot([], [], [], "-o", color=colours[a], lw=7, ms=5, solid_capstyle="round")
        links.append(line)
        # The levers from a cylinder's joint to its pins: without them the pins float off the
        # links, some of them most of a metre away.
        brackets.append(Line3DCollection([], colors=colours[a], linewidths=1.5, alpha=0.7))
        barrels.append(Line3DCollection([], colors="0.25", linewidths=5))
        rods.append(Line3DCollection([], colors="0.6", linewidths=2.5))
        for collection in (brackets[a], barrels[a], rods[a]):
            ax.add_collection3d(collection, autolim=False)
    box = None
    if "box" in frames:
        box = Poly3DCollection([], facecolors=(0.8, 0.6, 0.3, 0.35), edgecolors="0.3", lw=0.8)
        ax.add_collection3d(box, autolim=False)
    # The grasp frames where there is an object; else the flange, where the payload is welded.
    triad_poses = frames.get("grasps", frames["flanges"])
    triads = ax.add_collection3d(
        Line3DCollection([], colors=["r", "g", "b"] * triad_poses.shape[1], linewidths=2),
        autolim=False,
    )
    text = fig.text(0.02, 0.02, "", family="monospace")

    def update(k: int) -> None:
        tick = frames["tick"][k]
        for a, line in enumerate(links):
            line.set_data_3d(*frames["joints"][k, a].T)
            barrels[a].set_segments(
                np.stack([frames["pins"][k, a, :, 0], frames["barrel_ends"][k, a]], 1)
            )
            rods[a].set_segments(frames["pins"][k, a])
            pivot = np.broadcast_to(frames["pivots"][k, a, :, None], (CYLINDERS, 2, 3))
            brackets[a].set_segments(np.stack([pivot, frames["pins"][k, a]], 2).reshape(-1, 2, 3))
        if box is not None:
            box.set_verts(frames["box"][k][FACES])
        origins = triad_poses[k, :, None, :3, 3]
        tips = origins + TRIAD * triad_poses[k, :, :3, :3].transpose(0, 2, 1)
        triads.set_segments(np.stack(np.broadcast_arrays(origins, tips), 2).reshape(-1, 2, 3))
        path.set_data_3d(*actual[: tick + 1].T)
        error = 1e3 * np.linalg.norm(arrays["position_error"][tick])
        caption = f"t = {frames['time'][k]:6.2f} s   position error {error:6.2f} mm"
        if "internal_wrench_excess" in arrays:
            force = np.linalg.norm(arrays["internal_wrench_excess"][tick, :3])
            caption += f"   internal force {force:7.1f} N"
        text.set_text(caption)

    return fig, update


def frame(result: RunRecord, tick: int, dpi: int = 80) -> np.ndarray:
    """The picture :func:`animate` draws at `tick`, as an RGB array (height, width, 3) of
    uint8: what a Gymnasium environment's ``render()`` returns."""
    fig, update = _scene(result, machine_frames(result, [tick]), dpi)
    update(0)
    fig.canvas.draw()
    return np.asarray(fig.canvas.buffer_rgba())[..., :3].copy()


def _ffmpeg() -> str | None:
    """The ffmpeg an .mp4 is written with: the one matplotlib finds (a system install), else
    the binary the imageio-ffmpeg package ships, else None."""
    import matplotlib
    from matplotlib import animation

    if animation.writers.is_available("ffmpeg"):
        return str(matplotlib.rcParams["animation.ffmpeg_path"])
    try:
        import imageio_ffmpeg
    except ImportError:
        return None
    return imageio_ffmpeg.get_ffmpeg_exe()


def animate(
    result: RunRecord,
    out: Path | str,
    *,
    fps: float = 25,
    every: int | None = None,
    dpi: int = 80,
    seconds: float | None = None,
    overwrite: bool = False,
) -> Path:
    """Writes an animation of `result` to `out` (``.gif``, or ``.mp4`` where matplotlib finds
    ffmpeg) and returns its path: the arms with their cylinders, the object box with {T1} and
    {T2} (the flange's frame for a single-arm run), the desired and the actual path so far, the
    time, the position error and the internal force.

    One frame every `every` ticks (by default the ticks that play at real time at `fps`), of the
    first `seconds` of simulated time when given. The file is written beside `out` and renamed
    over it; an existing `out` is replaced only with `overwrite`, else
    :class:`~dualarm.errors.ResultFileError`."""
    import matplotlib
    from matplotlib import animation

    out = Path(out)
    suffix = out.suffix.lower()
    settings = {}
    if suffix == ".gif":
        writer = animation.PillowWriter(fps=fps)
    elif suffix == ".mp4":
        ffmpeg = _ffmpeg()
        if ffmpeg is None:
            raise ValueError(
                f"{out}: an .mp4 needs ffmpeg, which neither matplotlib nor imageio-ffmpeg "
                "provides here; install ffmpeg (or pip install imageio-ffmpeg) or write a .gif"
            )
        writer = animation.FFMpegWriter(fps=fps)
        settings["animation.ffmpeg_path"] = ffmpeg
    else:
        raise ValueError(f"{out}: cannot write {out.suffix or 'no suffix'!r}; use .gif or .mp4")
    ticks = _frame_ticks(result, fps, every, seconds)

    def write(tmp: Path) -> None:
        fig, update = _scene(result, machine_frames(result, ticks), dpi)
        # The ffmpeg found is set for this animation only: the caller's settings stay theirs.
        with matplotlib.rc_context(settings), writer.saving(fig, str(tmp), dpi):
            for k in range(len(ticks)):
                update(k)
                writer.grab_frame()

    return write_new(out, write, overwrite)
