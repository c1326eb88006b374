"""The page of ``ffsr capture``: a self-contained meshcat page of the capture, the robot and the target moving together.

The robot plays its whole timeline (:class:`~ffsr_pin.capture.timeline.Timeline`: the approach, then the braking);
the target is a box of its inertia (the uniform box with its principal moments, along its principal axes:
:meth:`~ffsr_pin.capture.target.TargetSpec.box_size`), translucent, with its grasp frame as three short rods (x red,
y green, z blue) that the end-effector meets at the grasp. The grasp point's track over the approach is drawn in
cyan, the end-effector's planned path in yellow, the inertial frame at the chaser's CM. The scene and its viewer
come from :mod:`ffsr_pin.viz` (a private loopback server, its static page).
"""

from __future__ import annotations

import numpy as np

TARGET_COLOR = 0xB0B0C8
GRASP_TRACK_COLOR = 0x00E0FF
FRAMES_PER_S = 30
CURVE_RODS = 80
"""Rods per drawn curve at most: each is an object of the page (example1_capture's approach of 801 samples, drawn
rod by rod, made a page of 3.7 MB and took 6 s; with 80, 1.3 MB, of which meshcat's viewer is about 0.9 MB, and 0.8 s)."""


def _decimated(curve: np.ndarray, rods: int = CURVE_RODS) -> np.ndarray:
    """At most ``rods`` + 1 of the curve's points, evenly by index, its two ends kept."""
    if len(curve) <= rods + 1:
        return curve
    return curve[np.unique(np.linspace(0, len(curve) - 1, rods + 1).round().astype(int))]


def _box_pose(spec) -> np.ndarray:
    """The box's placement in the target's body frame: its edges along the principal axes (a proper rotation)."""
    _, axes = np.linalg.eigh(spec.inertia)
    if np.linalg.det(axes) < 0:
        axes[:, 2] *= -1
    pose = np.eye(4)
    pose[:3, :3] = axes
    return pose


def _frames(timeline, count: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(times, robot configurations, target positions, target quaternions) at ``count`` even times."""
    t = timeline.times
    times = np.linspace(t[0], t[-1], count)
    keep = np.concatenate([[True], np.diff(t) > 0.0])  # the grasp's two rows share a configuration
    t = t[keep]

    def columns(values: np.ndarray) -> np.ndarray:
        values = values[keep]
        return np.column_stack([np.interp(times, t, column) for column in values.T])

    quaternions = np.array(timeline.target_quaternion, dtype=float)[keep]
    for k in range(1, len(quaternions)):  # one hemisphere, so that interpolation does not flip
        if quaternions[k] @ quaternions[k - 1] < 0:
            quaternions[k:] *= -1
    target_q = np.column_stack([np.interp(times, t, column) for column in quaternions.T])
    configurations = columns(timeline.configurations)
    configurations[:, 3:7] /= np.linalg.norm(configurations[:, 3:7], axis=1)[:, None]
    return (
        times,
        configurations,
        columns(timeline.target_position),
        target_q / np.linalg.norm(target_q, axis=1)[:, None],
    )


def capture_scene_html(plan, timeline, playback: float = 10.0) -> tuple[str, dict]:
    """The page (HTML text) and what it shows (a dict for the JSON)."""
    import meshcat.geometry as mg
    from meshcat.animation import Animation
    from pinocchio.visualize import MeshcatVisualizer

    from ffsr_pin.model import attitude as att
    from ffsr_pin.viz.motion import task_point
    from ffsr_pin.viz.scene import (
        AXIS_COLORS,
        PATH_COLOR,
        _animate,
        _camera,
        _rod,
        _sphere,
        _translation,
        drawn_polyline,
    )
    from ffsr_pin.viz.server import LoopbackServer

    robot = plan.setup.problem.robot
    spec = plan.setup.problem.config.target
    lift = task_point(robot, np.zeros(2))[2] if robot.planar else 0.0  # a planar robot moves in its EE's plane
    count = max(int(playback * FRAMES_PER_S) + 1, 2)
    times, configurations, positions, quaternions = _frames(timeline, count)
    positions = positions + np.array([0.0, 0.0, lift])
    approach = timeline.phase == "approach"
    grasp_track = plan.setup.motion.grasp_positions(timeline.times[approach]) + np.array([0.0, 0.0, lift])
    ee = np.array([task_point(robot, p[: robot.task_dimension]) for p in timeline.ee[approach]])
    size = spec.box_size()
    points = np.vstack([ee, grasp_track, positions, np.zeros((1, 3))])
    low, high = points.min(axis=0) - 0.6 * size.max(), points.max(axis=0) + 0.6 * size.max()
    centre, scale = (low + high) / 2, float(np.max(high - low))
    info = {"frames": count, "playback_s": playback, "timeline_s": float(times[-1] - times[0]), "target": spec.name}
    with LoopbackServer(web_port=0) as server:
        vis = server.visualizer
        vis.delete()
        vis["/Axes"].set_property("visible", False)
        root = vis["ffsr"]
        root.set_transform(_translation(-centre))
        _camera(vis, (high - low) / 2, robot.planar)
        for name, curve, color in (("path", ee, PATH_COLOR), ("grasp_track", grasp_track, GRASP_TRACK_COLOR)):
            curve = _decimated(drawn_polyline(curve))
            for i, (a, b) in enumerate(zip(curve[:-1], curve[1:])):
                if np.linalg.norm(b - a) > 1e-9:
                    _rod(root[f"{name}/{i}"], a, b, 0.004 * scale, color)
        _sphere(root["cm"], np.zeros(3), 0.012 * scale, 0xFFFFFF)
        for axis, color in enumerate(AXIS_COLORS):
            _rod(
                root[f"inertial_frame/{'xyz'[axis]}"], np.zeros(3), 0.2 * scale * np.eye(3)[axis], 0.003 * scale, color
            )
        target = root["target"]
        material = mg.MeshLambertMaterial(color=TARGET_COLOR, opacity=0.55, transparent=True)
        target["box"].set_object(mg.Box(size), material)
        target["box"].set_transform(_box_pose(spec))
        grasp = np.eye(4)
        grasp[:3, :3], grasp[:3, 3] = spec.grasp_rotation, spec.grasp_position
        target["grasp"].set_transform(grasp)
        for axis, color in enumerate(AXIS_COLORS):
            _rod(target[f"grasp/{'xyz'[axis]}"], np.zeros(3), 0.12 * scale * np.eye(3)[axis], 0.004 * scale, color)
        viewer = MeshcatVisualizer(robot.model, None, robot.visual_model)
        viewer.initViewer(viewer=vis)
        viewer.loadViewerModel(rootNodeName="ffsr/robot")
        viewer.display(configurations[0])
        animation = Animation(default_framerate=FRAMES_PER_S)
        _animate(animation, vis, viewer, configurations, 0)
        for i, (p, e) in enumerate(zip(positions, quaternions)):
            pose = np.eye(4)
            pose[:3, :3], pose[:3, 3] = att.rotation_matrix(e), p
            with animation.at_frame(vis, i) as frame:
                frame["ffsr/target"].set_transform(pose)
        vis.set_animation(animation, play=True, repetitions=1)
        return vis.static_html(), info
