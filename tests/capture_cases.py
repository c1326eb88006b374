"""Capture configurations for the tests: the paper's two robots with a target (written to a temporary folder)."""

from __future__ import annotations

from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]

PLANAR = {
    "robot": {"urdf": str(ROOT / "robots" / "planar_2dof.urdf"), "end_effector": "ee"},
    "path": {"start": [2.0, 0.0], "end": [-1.0, 1.5], "duration": 10.0},
    "singularity": {"measure": "augmented", "margin": 5.0},
    "initial": {"theta0_deg": 60.0, "branch": ["q2 > 0"]},
    "target": {
        "name": "client",
        "mass": 200.0,
        "inertia": [60.0, 50.0, 40.0],
        "position": [0.5, 2.0],
        "velocity": [0.0, -0.15],
        "angular_velocity_deg_s": [0.0, 0.0, 3.0],
        "grasp": {"position": [0.0, -0.6, 0.0]},
    },
    "capture": {"window": [4.0, 16.0], "samples": 64},
}
"""Example 1's robot; the grasp point drifts towards the inner PDW, so that some capture times meet the margin."""

SPATIAL = {
    "robot": {"urdf": str(ROOT / "robots" / "spatial_3dof.urdf"), "end_effector": "ee"},
    "path": {"start": [1.0, 0.0, 0.0], "end": [-0.5, 0.8, 0.3317], "duration": 20.0},
    "singularity": {"measure": "in_plane", "margin": -5.0},
    "initial": {
        "quaternion": [0.0431, -0.3657, -0.3598, -0.8573],
        "branch": ["q3 < 0", "cos(q2) + cos(q2 + q3) > 0"],
    },
    "target": {
        "name": "client",
        "mass": 400.0,
        "inertia": [120.0, 100.0, 80.0],
        "position": [1.3, 0.5, 0.4],
        "quaternion": [0.0, 0.0, 0.0, 1.0],
        "velocity": [-0.01, 0.0, 0.0],
        "angular_velocity_deg_s": [0.5, 30.0, 0.5],
        "grasp": {"position": [0.0, 0.0, -0.4]},
    },
    "capture": {"window": [6.0, 12.0], "samples": 8},
}
"""Example 2's robot; the target spins near its intermediate principal axis (y, 100 kg m²), which flips."""


def write(folder: Path, base: dict, name: str = "capture.yaml", **sections) -> Path:
    """``base`` with each ``sections`` entry (a section name, dots for nested keys: ``capture__window``) replaced."""
    import copy

    data = copy.deepcopy(base)
    for key, value in sections.items():
        parts = key.split("__")
        node = data
        for part in parts[:-1]:
            node = node.setdefault(part, {})
        if value is None:
            node.pop(parts[-1], None)
        else:
            node[parts[-1]] = value
    path = Path(folder) / name
    path.write_text(yaml.safe_dump(data))
    return path
