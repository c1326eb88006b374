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

The viewer server: meshcat's own ``meshcat.servers.zmqserver`` listens on every interface. Here
:class:`LoopbackServer` runs a subclass of its bridge that binds both the zmq socket and the web server to
127.0.0.1, and owns the subprocess: it is killed when the context manager exits (normally, on Ctrl-C or on
an exception), and the kernel kills it (``PR_SET_PDEATHSIG``) if this process dies without cleaning up.
"""

from __future__ import annotations

import os
import subprocess
import sys
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from ffsr_pin.bounds import PLAYBACK_S
from ffsr_pin.errors import ViewerError
from ffsr_pin.follow.accurate import FollowResult
from ffsr_pin.processes import die_with_parent

with warnings.catch_warnings():  # zmq's DeprecationWarning on import
    warnings.simplefilter("ignore", DeprecationWarning)
    import meshcat
    import meshcat.geometry as mg
    import meshcat.transformations as mtf
    import zmq
    from meshcat.animation import Animation
    from meshcat.visualizer import ViewerWindow

LOOPBACK = "127.0.0.1"
DEFAULT_WEB_PORT = 7000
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


# -- the server ---------------------------------------------------------------------------------------------

_BRIDGE_SCRIPT = r"""
import asyncio, errno, os, sys, signal, warnings
warnings.simplefilter("ignore", DeprecationWarning)
signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent owns our lifetime and kills us
parent = int(sys.argv[4])
if os.getppid() != parent:  # the parent died before PR_SET_PDEATHSIG took effect
    sys.exit(1)
asyncio.set_event_loop(asyncio.new_event_loop())
import tornado.httpserver, tornado.ioloop, tornado.netutil, zmq
from meshcat.servers.zmqserver import ZMQWebSocketBridge
from meshcat.servers.tree import SceneTree

class LoopbackBridge(ZMQWebSocketBridge):
    '''meshcat's bridge with the zmq socket and the web server bound to one address only.'''

    def __init__(self, host, web_port, zmq_port):
        self.host = host
        self.websocket_pool = set()
        self.app = self.make_app()
        self.ioloop = tornado.ioloop.IOLoop.current()
        self.tree = SceneTree()
        self.zmq_socket, self.zmq_stream, _ = self.setup_zmq("tcp://%s:%s" % (host, zmq_port or "*"))
        self.zmq_url = self.zmq_socket.getsockopt(zmq.LAST_ENDPOINT).decode()
        sockets = tornado.netutil.bind_sockets(web_port, address=host, family=__import__("socket").AF_INET)
        self.http_server = tornado.httpserver.HTTPServer(self.app)
        self.http_server.add_sockets(sockets)
        self.fileserver_port = sockets[0].getsockname()[1]
        self.web_url = "http://%s:%d/static/" % (host, self.fileserver_port)

try:
    bridge = LoopbackBridge(sys.argv[1], int(sys.argv[2]), int(sys.argv[3]))
except (OSError, zmq.error.ZMQError) as error:
    taken = getattr(error, "errno", None) in (errno.EADDRINUSE, zmq.EADDRINUSE) or "in use" in str(error)
    print("error=%s" % ("port-taken" if taken else "other: %s" % error), flush=True)
    sys.exit(3)
print("zmq_url=" + bridge.zmq_url, flush=True)
print("web_url=" + bridge.web_url, flush=True)
bridge.run()
"""


class _LoopbackWindow(ViewerWindow):
    """meshcat's client window on a server we started, with a reply timeout and no print on connect."""

    def __init__(self, zmq_url: str, timeout_s: float) -> None:  # noqa: D107 (ViewerWindow.__init__ prints)
        self.server_proc = None
        self.zmq_url = zmq_url
        self.timeout_ms = int(timeout_s * 1000)
        self.connect_zmq()
        self.web_url = self._request(lambda: self.zmq_socket.send(b"url")).decode()
        self.connect_zmq()  # as meshcat does: a fresh socket after asking for the URL

    def connect_zmq(self) -> None:
        if getattr(self, "zmq_socket", None) is not None:
            self.zmq_socket.close(linger=0)
        self.zmq_socket = self.context.socket(zmq.REQ)
        self.zmq_socket.setsockopt(zmq.LINGER, 0)
        self.zmq_socket.setsockopt(zmq.RCVTIMEO, self.timeout_ms)
        self.zmq_socket.connect(self.zmq_url)

    def _request(self, send) -> bytes:
        send()
        try:
            return self.zmq_socket.recv()
        except zmq.Again:
            raise ViewerError(
                f"the meshcat server at {self.zmq_url} did not answer within {self.timeout_ms / 1000:g} s"
            ) from None

    def send(self, command) -> None:
        import umsgpack

        data = command.lower()
        self._request(
            lambda: self.zmq_socket.send_multipart([data["type"].encode(), data["path"].encode(), umsgpack.packb(data)])
        )

    def get_scene(self) -> str:
        return self._request(lambda: self.zmq_socket.send(b"get_scene")).decode("utf-8")

    def close(self) -> None:
        self.zmq_socket.close(linger=0)


class LoopbackServer:
    """meshcat's zmq/web bridge in a subprocess, listening on 127.0.0.1 only; a context manager.

    Args:
        web_port: port of the web viewer; 0 picks a free one. A port already in use is an error.
        zmq_port: port of the zmq socket; 0 picks a free one.
        timeout_s: how long to wait for the server to start or to answer one command [s].

    Inside ``with LoopbackServer() as server:``, ``server.visualizer`` is a connected
    ``meshcat.Visualizer``, ``server.web_url`` the page to open and ``server.pid`` the subprocess.
    """

    def __init__(self, web_port: int = DEFAULT_WEB_PORT, zmq_port: int = 0, timeout_s: float = 120.0) -> None:
        self.web_port = web_port
        self.zmq_port = zmq_port
        self.timeout_s = timeout_s
        self.process: subprocess.Popen | None = None
        self.window: _LoopbackWindow | None = None
        self.visualizer: meshcat.Visualizer | None = None
        self.zmq_url = self.web_url = ""

    @property
    def pid(self) -> int | None:
        return None if self.process is None else self.process.pid

    def start(self) -> LoopbackServer:
        command = [
            sys.executable,
            "-u",
            "-c",
            _BRIDGE_SCRIPT,
            LOOPBACK,
            str(self.web_port),
            str(self.zmq_port),
            str(os.getpid()),
        ]
        self.process = subprocess.Popen(
            command,
            stdout=subprocess.PIPE,
            stderr=subprocess.DEVNULL,
            stdin=subprocess.DEVNULL,
            preexec_fn=die_with_parent,
        )
        try:
            lines = {}
            while "web_url" not in lines:
                line = self.process.stdout.readline().decode().strip()
                if not line:
                    raise ViewerError(f"the meshcat server exited at start (status {self.process.wait()})")
                key, _, value = line.partition("=")
                if key == "error":
                    if value == "port-taken":
                        raise ViewerError(
                            f"port {self.web_port} on {LOOPBACK} is already in use (another viewer?); "
                            "stop it or choose another port",
                            option="port",
                        )
                    raise ViewerError(f"the meshcat server cannot start: {value}")
                lines[key] = value
            self.zmq_url, self.web_url = lines["zmq_url"], lines["web_url"]
            self.window = _LoopbackWindow(self.zmq_url, self.timeout_s)
            self.visualizer = meshcat.Visualizer(window=self.window)
        except BaseException:
            self.stop()
            raise
        return self

    def alive(self) -> bool:
        return self.process is not None and self.process.poll() is None

    def stop(self) -> None:
        """Kill the server subprocess and wait for it (idempotent)."""
        if self.window is not None:
            self.window.close()
            self.window = None
        if self.process is not None:
            if self.process.poll() is None:
                self.process.kill()
            self.process.wait()
            if self.process.stdout is not None:
                self.process.stdout.close()
        self.visualizer = None

    def __enter__(self) -> LoopbackServer:
        return self.start()

    def __exit__(self, *exc_info) -> None:
        self.stop()


# -- the motion ---------------------------------------------------------------------------------------------


@dataclass
class Run:
    """One motion to show: a label and the integration result of :meth:`PathFollower.follow`."""

    label: str
    result: FollowResult

    @property
    def duration(self) -> float:
        """Motion time [s] on the quintic law, to B or to the point where it stopped."""
        return float(self.result.times[-1] - self.result.times[0])


@dataclass
class Motion:
    """A sampled motion that is not a path following (an arm-only reorientation): what :class:`Run` reads of a
    :class:`~ffsr_pin.follow.accurate.FollowResult`. ``times`` [s], ``joint_angles`` [rad] (K×N), ``quaternions`` (K×4)."""

    times: np.ndarray
    joint_angles: np.ndarray
    quaternions: np.ndarray
    reached: bool = True
    singular_point: np.ndarray | None = None


def resample(result: FollowResult, times: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Joint angles and unit quaternions at ``times`` [s] (clamped to the run), by interpolation of the samples."""
    t = result.times
    joint_angles = np.column_stack([np.interp(times, t, column) for column in result.joint_angles.T])
    quaternions = np.array(result.quaternions, dtype=float)
    for k in range(1, len(quaternions)):  # same hemisphere, so that interpolation does not flip
        if quaternions[k] @ quaternions[k - 1] < 0:
            quaternions[k:] *= -1
    quaternions = np.column_stack([np.interp(times, t, column) for column in quaternions.T])
    return joint_angles, quaternions / np.linalg.norm(quaternions, axis=1, keepdims=True)


def configurations(robot, joint_angles: np.ndarray, quaternions: np.ndarray) -> np.ndarray:
    """Pinocchio configurations with the base placed so that the system CM stays at the origin."""
    return np.array(
        [
            robot.pinocchio_configuration(q, e, robot.base_position_for_fixed_cm(q, e))
            for q, e in zip(joint_angles, quaternions)
        ]
    )


def task_point(robot, point: np.ndarray) -> np.ndarray:
    """A path point in 3-D [m]: a planar robot's 2-D points are put at the end-effector's height z."""
    point = np.asarray(point, dtype=float)
    if point.size == 3:
        return point
    import pinocchio as pin

    q = robot.pinocchio_configuration(np.zeros(robot.dof), np.array([0.0, 0.0, 0.0, 1.0]))
    pin.framesForwardKinematics(robot.model, robot.data, q)
    return np.array([point[0], point[1], robot.data.oMf[robot.ee_frame_id].translation[2]])


# -- the scene ----------------------------------------------------------------------------------------------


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
