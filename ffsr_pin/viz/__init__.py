"""The meshcat scene of a free-floating motion (paper section V, Figs. 5–8), and its viewer server.

``scene`` draws the robot, the path and the motions and exports meshcat's self-contained HTML page (:func:`scene_html`);
``motion`` resamples the follower's runs on the animation's frames; ``server`` runs meshcat's viewer bound to
127.0.0.1 (:class:`LoopbackServer`).
"""

from __future__ import annotations

from ffsr_pin.errors import ViewerError
from ffsr_pin.viz.motion import Motion, Run, configurations, resample, task_point
from ffsr_pin.viz.scene import LAYOUTS, SceneInfo, build_scene, drawn_polyline, scene_html
from ffsr_pin.viz.server import DEFAULT_WEB_PORT, LOOPBACK, LoopbackServer

__all__ = [
    "DEFAULT_WEB_PORT",
    "LAYOUTS",
    "LOOPBACK",
    "LoopbackServer",
    "Motion",
    "Run",
    "SceneInfo",
    "ViewerError",
    "build_scene",
    "configurations",
    "drawn_polyline",
    "resample",
    "scene_html",
    "task_point",
]
