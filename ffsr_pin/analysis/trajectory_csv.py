"""The CSV of a joint trajectory and its torques: the torques' CSV, and the manoeuvres' with the same columns
(reorient; mission, with its ``phase``)."""

from __future__ import annotations

import csv
from collections.abc import Sequence
from typing import TYPE_CHECKING, TextIO

import numpy as np

if TYPE_CHECKING:
    from ffsr_pin.analysis.dynamics import Trajectory


def write_trajectory_csv(
    stream: TextIO, trajectory: Trajectory, torques: np.ndarray, extra: dict[str, Sequence] | None = None
) -> None:
    """A trajectory and its joint torques τ (K, N) [N m] as CSV on a text stream: time, q, q̇, q̈, quaternion, ⁰ω0, τ,
    end-effector position, one row per sample (the CLI gives the stream of an atomically written file); ``extra``: more
    columns (name → one value per sample, written as text), appended on the right.
    """
    tr = trajectory
    n = tr.joint_angles.shape[1]
    header = (
        ["time_s"]
        + [f"q{i + 1}_rad" for i in range(n)]
        + [f"qdot{i + 1}_rad_s" for i in range(n)]
        + [f"qddot{i + 1}_rad_s2" for i in range(n)]
        + ["e1", "e2", "e3", "n"]
        + ["omega0_x_rad_s", "omega0_y_rad_s", "omega0_z_rad_s"]
        + [f"tau{i + 1}_Nm" for i in range(n)]
        + ["ee_x_m", "ee_y_m", "ee_z_m"]
    )
    extra = extra or {}
    header += list(extra)
    rows = np.column_stack(
        [
            tr.times,
            tr.joint_angles,
            tr.joint_rates,
            tr.joint_accelerations,
            tr.quaternions,
            tr.base_angular_velocity,
            torques,
            tr.ee,
        ]
    )
    writer = csv.writer(stream)
    writer.writerow(header)
    for k, row in enumerate(rows):
        writer.writerow([repr(float(x)) for x in row] + [str(column[k]) for column in extra.values()])
