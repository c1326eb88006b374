"""meshcat scene of a free-floating motion (paper section V, Figs. 5–8).

The scene shows, in the inertial frame whose origin is the system CM:

* the robot with its URDF visuals, base included, moved by the integrated motion of eqs (8)–(9): joint
  angles q(t), base attitude ε(t), and the base position that keeps the CM at the origin;
* the path (a chain of thin rods through ``Path.points_to_draw``), markers at its start A and end B, and a
  marker at the dynamic singularity
  when the motion meets one (``FollowResult.singular_point``);
* the system CM and the inertial frame axes.

The motion is animated with :class:`meshcat.animation.Animation` on the quintic time law (eq 31) of
``FollowResult.times``, scaled so that the longest run plays in ``playback`` seconds. Two runs (such as
Fig. 5's singular θ0 = 150° and Fig. 6's admissible θ0 = 10°) are shown side by side (the second copy
offset along the inertial x axis) or one after the other.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from ffsr_pin.bounds import PLAYBACK_S
from ffsr_pin.errors import ViewerError
from ffsr_pin.viz.motion import Run, configurations, resample, task_point
from ffsr_pin.viz.server import LoopbackServer

with warnings.catch_warnings():  # zmq's DeprecationWarning on import
    warnings.simplefilter("ignore", DeprecationWarning)
    import meshcat
    import meshcat.geometry as mg
    import meshcat.transformations as mtf
    from meshcat.animation import Animation

LAYOUTS = ("side-by-side", "sequence")

# Scene colours (0xRRGGBB): chosen apart from the paper robots' gold base, blue links and red end-effector.
PATH_COLOR = 0xFFFF00
START_COLOR = 0x00FF66
END_COLOR = 0xFF00FF
SINGULAR_COLOR = 0xFF2020
CM_COLOR = 0xFFFFFF
AXIS_COLORS = (0xFF3030, 0x30FF30, 0x3080FF)  # inertial x, y, z
PHASE_COLORS = (0xFF8C00, 0x00C0FF)  # the phase marker of a sequence: orange while the first run plays, then blue
HIDDEN_SCALE = 1e-6
"""A phase marker that is not shown is scaled down to this (meshcat animates transforms, not visibility)."""


@dataclass
class SceneInfo:
    """What :func:`build_scene` drew: per-run offsets [m], animation length [s], scene size [m]."""

    layout: str
    runs: list[dict] = field(default_factory=list)
    playback: float = 0.0
    radius: float = 0.0

    def to_json(self) -> dict:
        return {"layout": self.layout, "playback_s": self.playback, "scene_radius_m": self.radius, "runs": self.runs}


def drawn_polyline(points: np.ndarray, tolerance: float = 1e-9) -> np.ndarray:
    """The points to draw without those where the direction does not change (a straight run is one rod)."""
    keep = [0]
    for k in range(1, len(points) - 1):
        u, v = points[k] - points[keep[-1]], points[k + 1] - points[k]
        if np.linalg.norm(np.cross(u, v)) > tolerance * np.linalg.norm(u) * np.linalg.norm(v) or u @ v < 0:
            keep.append(k)
    keep.append(len(points) - 1)
    return points[keep]


def _translation(p: Sequence[float]) -> np.ndarray:
    return mtf.translation_matrix(np.asarray(p, dtype=float))


def _rod(vis, start: np.ndarray, end: np.ndarray, radius: float, color: int) -> None:
    """A cylinder from ``start`` to ``end`` (meshcat's cylinders lie along their local y axis)."""
    axis = end - start
    length = float(np.linalg.norm(axis))
    vis.set_object(mg.Cylinder(length, radius), mg.MeshLambertMaterial(color=color))
    y = axis / length
    helper = np.array([0.0, 0.0, 1.0]) if abs(y[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    x = np.cross(y, helper)
    x /= np.linalg.norm(x)
    T = np.eye(4)
    T[:3, :3] = np.column_stack([x, y, np.cross(x, y)])
    T[:3, 3] = (start + end) / 2
    vis.set_transform(T)


def _sphere(vis, center: np.ndarray, radius: float, color: int, opacity: float = 1.0) -> None:
    material = mg.MeshLambertMaterial(color=color, opacity=opacity, transparent=opacity < 1.0)
    vis.set_object(mg.Sphere(radius), material)
    vis.set_transform(_translation(center))


def _reach(robot, configuration_list: np.ndarray, every: int = 10) -> tuple[np.ndarray, np.ndarray]:
    """Bounding box [m] of the robot's visuals over (every ``every``-th of) the configurations.

    Each visual is bounded by the sphere of its local axis-aligned box (coal's ``aabb_radius``).
    """
    import pinocchio as pin

    geometry_model = robot.visual_model
    geometry_data = geometry_model.createData()
    spheres = []
    for geometry in geometry_model.geometryObjects:
        shape = geometry.geometry
        shape.computeLocalAABB()
        scale = float(np.max(geometry.meshScale))
        spheres.append((np.asarray(shape.aabb_center) * geometry.meshScale, scale * float(shape.aabb_radius)))
    low, high = np.full(3, np.inf), np.full(3, -np.inf)
    for q in list(configuration_list[::every]) + [configuration_list[-1]]:
        pin.forwardKinematics(robot.model, robot.data, q)
        pin.updateGeometryPlacements(robot.model, robot.data, geometry_model, geometry_data)
        for placement, (center, radius) in zip(geometry_data.oMg, spheres):
            point = placement.act(center)
            low, high = np.minimum(low, point - radius), np.maximum(high, point + radius)
    return low, high


def build_scene(
    vis: meshcat.Visualizer,
    robot,
    path,
    runs: Sequence[Run],
    layout: str = "side-by-side",
    playback: float = 6.0,
    fps: int = 30,
    pause: float = 1.0,
    phase_markers: bool = False,
) -> SceneInfo:
    """Draw the path, markers, CM, inertial frame and robot(s), and send the animation of ``runs``.

    Args:
        vis: a connected meshcat visualizer (see :class:`LoopbackServer`).
        robot: the :class:`~ffsr_pin.model.robot.FreeFloatingRobot`, loaded with its visual model.
        path: any :class:`~ffsr_pin.paths.Path` (drawn as a chain of rods through its points to draw).
        runs: one or two motions.
        layout: ``"side-by-side"`` (one robot per run, the second offset along x) or ``"sequence"`` (one
            robot plays the runs one after the other, ``pause`` [s] apart).
        phase_markers: with ``"sequence"``, a sphere beside the scene shows which run plays (:data:`PHASE_COLORS`:
            orange for the first, blue for the second); it changes at the join, after the pause.
        playback: the longest run (side by side) or all runs (sequence) play in this many seconds [s];
            the quintic law keeps its shape.
    """
    from pinocchio.visualize import MeshcatVisualizer

    playback = PLAYBACK_S.check(playback, "playback")
    if robot.visual_model is None:
        raise ViewerError("the robot has no visual model: build the Problem with load_visuals=True")
    if layout not in LAYOUTS:
        raise ViewerError(f"layout {layout!r} is not one of {', '.join(LAYOUTS)}")
    if not 1 <= len(runs) <= 2:
        raise ViewerError(f"give one or two runs to show, not {len(runs)}")

    # Time scale: motion seconds -> playback seconds.
    if layout == "sequence":
        scale = (playback - pause * (len(runs) - 1)) / sum(max(run.duration, 1e-9) for run in runs)
        scale = max(scale, 1e-9)
    else:
        scale = playback / max(max(run.duration for run in runs), 1e-9)

    # Sample every run at the frame rate of the playback.
    samples = []
    for run in runs:
        n_frames = max(int(np.ceil(run.duration * scale * fps)) + 1, 2)
        times = run.result.times[0] + np.arange(n_frames) / (fps * scale)
        samples.append(configurations(robot, *resample(run.result, np.minimum(times, run.result.times[-1]))))

    curve = drawn_polyline(np.array([task_point(robot, p) for p in path.points_to_draw()]))
    a, b = curve[0], curve[-1]
    boxes = [_reach(robot, qs) for qs in samples]
    low = np.minimum.reduce([box[0] for box in boxes] + [curve.min(axis=0)])
    high = np.maximum.reduce([box[1] for box in boxes] + [curve.max(axis=0)])
    gap = 0.25 * float(np.max(high - low))
    offsets = [np.zeros(3)]
    if layout == "side-by-side" and len(runs) == 2:
        offsets.append(np.array([high[0] - low[0] + gap, 0.0, 0.0]))
    else:
        offsets = offsets * len(runs)
    scene_low, scene_high = low, high + offsets[-1]
    center = (scene_low + scene_high) / 2
    radius = float(np.linalg.norm(scene_high - scene_low) / 2)
    size = float(np.max(high - low))

    vis.delete()
    vis["/Axes"].set_property("visible", False)  # we draw the inertial frame at the CM ourselves
    root = vis["ffsr"]
    root.set_transform(_translation(-center))  # the viewer orbits its origin: put the scene's centre there
    _camera(vis, (scene_high - scene_low) / 2, robot.planar)

    info = SceneInfo(layout=layout, playback=0.0, radius=radius)
    copies = len(runs) if layout == "side-by-side" else 1
    for k in range(copies):
        scene = root[f"scene_{k}"]
        scene.set_transform(_translation(offsets[k]))
        for i, (p, q) in enumerate(zip(curve[:-1], curve[1:])):
            _rod(scene[f"path/{i}"], p, q, 0.006 * size, PATH_COLOR)
        _sphere(scene["A"], a, 0.02 * size, START_COLOR)
        _sphere(scene["B"], b, 0.02 * size, END_COLOR)
        _sphere(scene["cm"], np.zeros(3), 0.015 * size, CM_COLOR)
        for axis, color in enumerate(AXIS_COLORS):  # the inertial frame, from the CM; long enough to leave the base
            _rod(scene[f"inertial_frame/{'xyz'[axis]}"], np.zeros(3), 0.3 * size * np.eye(3)[axis], 0.004 * size, color)
        for j, run in enumerate(runs if layout == "sequence" else [runs[k]]):
            if run.result.singular_point is not None:
                point = task_point(robot, np.asarray(run.result.singular_point)[: robot.task_dimension])
                _sphere(scene[f"singular_{j}"], point, 0.035 * size, SINGULAR_COLOR, opacity=0.85)

    animation = Animation(default_framerate=fps)
    start_frame = 0
    for k, (run, qs) in enumerate(zip(runs, samples)):
        copy = k if layout == "side-by-side" else 0
        viewer = MeshcatVisualizer(robot.model, None, robot.visual_model)
        viewer.initViewer(viewer=vis)
        node = f"ffsr/scene_{copy}/robot"
        if k == 0 or layout == "side-by-side":
            viewer.loadViewerModel(rootNodeName=node)
        else:
            viewer.viewerRootNodeName = node
            viewer.viewerVisualGroupName = node + "/visuals"
        if layout == "sequence" and k > 0:
            start_frame += int(round(pause * fps))
            _animate(animation, vis, viewer, samples[k - 1][-1:], start_frame - 1)  # hold, then jump to the next start
        else:
            viewer.display(qs[0])
        _animate(animation, vis, viewer, qs, start_frame)
        info.runs.append(
            {
                "label": run.label,
                "offset_m": offsets[copy].tolist(),
                "motion_s": run.duration,
                "plays_from_s": start_frame / fps,
                "plays_for_s": (len(qs) - 1) / fps,
                "reached": run.result.reached,
                "singular_point": None
                if run.result.singular_point is None
                else task_point(robot, np.asarray(run.result.singular_point)[: robot.task_dimension]).tolist(),
            }
        )
        if layout == "sequence":
            start_frame += len(qs)
    info.playback = max(r["plays_from_s"] + r["plays_for_s"] for r in info.runs)
    if phase_markers and layout == "sequence":
        corner = np.array(
            [scene_high[0] + 0.08 * size, scene_high[1], center[2]]
        )  # beside the scene, seen from above or obliquely
        _phase_markers(animation, vis, root, info, corner, 0.04 * size, fps)
    vis.set_animation(animation, play=True, repetitions=1)
    return info


def _animate(animation: Animation, vis, viewer, configuration_list: np.ndarray, start_frame: int) -> None:
    """Key frames of every visual geometry's placement (rigid part: a mesh scale stays in the static transform)."""
    import pinocchio as pin

    model, data, geometry_model, geometry_data = viewer.model, viewer.data, viewer.visual_model, viewer.visual_data
    names = [viewer.getViewerNodeName(g, pin.GeometryType.VISUAL) for g in geometry_model.geometryObjects]
    for i, q in enumerate(configuration_list):
        pin.forwardKinematics(model, data, q)
        pin.updateGeometryPlacements(model, data, geometry_model, geometry_data)
        with animation.at_frame(vis, start_frame + i) as frame:
            for g, name in enumerate(names):
                frame[name].set_transform(geometry_data.oMg[g].homogeneous)


def _phase_markers(
    animation: Animation, vis, root, info: SceneInfo, position: np.ndarray, radius: float, fps: int
) -> None:
    """One sphere per run at ``position`` [m], full size while its run plays (and during the pause before the next
    one), scaled to :data:`HIDDEN_SCALE` otherwise (a ``scale`` track: meshcat's animated ``set_transform`` keeps
    only position and rotation); each run's entry of ``info`` gets its ``phase_color``."""
    firsts = [int(round(entry["plays_from_s"] * fps)) for entry in info.runs]
    for k, entry in enumerate(info.runs):
        color = PHASE_COLORS[k % len(PHASE_COLORS)]
        entry["phase_color"] = f"#{color:06x}"
        node = root[f"phase_{k}"]
        _sphere(node, position, radius, color)
        if k > 0:  # hidden until its run starts, also where the animation does not play (a printed page)
            node.set_transform(_translation(position) @ mtf.scale_matrix(HIDDEN_SCALE))
        keys = [(0, k == 0)]
        if k > 0:
            keys += [(firsts[k] - 1, False), (firsts[k], True)]
        if k + 1 < len(firsts):
            keys += [(firsts[k + 1] - 1, True), (firsts[k + 1], False)]
        for frame_number, shown in keys:
            scale = 1.0 if shown else HIDDEN_SCALE
            with animation.at_frame(vis, max(frame_number, 0)) as frame:
                frame[f"ffsr/phase_{k}"].set_property("scale", "vector3", [scale, scale, scale])


def _camera(vis, half_extent: np.ndarray, planar: bool) -> None:
    """Place the default camera so that a box of ``half_extent`` [m] around the origin fills a 4:3 view.

    A planar system is seen from above (slightly tilted), a spatial one from an oblique direction.
    Positions are given in meshcat's rotated camera frame (y up): world (x, y, z) is (x, z, -y) there.
    """
    tangent, aspect = np.tan(np.radians(75.0 / 2)), 4.0 / 3.0  # three.js default vertical field of view 75°
    hx, hy, hz = half_extent
    if planar:
        distance = 1.1 * max(hx / (tangent * aspect), hy / tangent) + hz
        direction = np.array([0.0, -0.3, 1.0])
    else:
        distance = 1.2 * float(np.linalg.norm(half_extent)) / tangent
        direction = np.array([0.9, 0.7, 0.6])
    x, y, z = distance * direction / np.linalg.norm(direction)
    vis["/Cameras/default/rotated/<object>"].set_property("position", [float(x), float(z), float(-y)])


def scene_html(
    robot, path, runs: Sequence[Run], layout: str = "side-by-side", playback: float = 6.0, phase_markers: bool = False
) -> tuple[str, SceneInfo]:
    """One self-contained HTML page (meshcat's viewer, the scene and its animation), from a private server."""
    PLAYBACK_S.check(playback, "playback")  # before a server starts
    with LoopbackServer(web_port=0) as server:
        info = build_scene(
            server.visualizer, robot, path, runs, layout=layout, playback=playback, phase_markers=phase_markers
        )
        return server.visualizer.static_html(), info
