"""Figures of a motion and its joint torques, in the style of the paper's Fig. 7 and Fig. 10(f).

- Fig. 7 (planar, Example 1): (a) the base attitude θ0 and the joint angles against time, (b) their rates.
  For a spatial system the attitude is drawn as x-y-z Euler angles (Fig. 10(c)) and the base angular velocity
  in the inertial frame (Fig. 10(e)).
- Fig. 10(f): the manipulator joint torques τ of eq (3) against time.

Self-contained: it selects matplotlib's Agg backend and writes PNG files.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ffsr_pin.model import attitude as att  # noqa: E402


def _attitude_curves(result) -> tuple[list[tuple[str, np.ndarray]], list[tuple[str, np.ndarray]]]:
    """(attitude angles [rad], base angular rates [rad/s]) with their labels."""
    tr = result.trajectory
    if result.planar:
        theta0 = np.unwrap([att.planar_angle(quat) for quat in tr.quaternions])
        return [("θ0", theta0)], [("dθ0/dt", tr.base_angular_velocity[:, 2])]
    euler = np.unwrap(np.array([att.xyz_euler_angles(quat) for quat in tr.quaternions]), axis=0)
    omega_inertial = np.array(
        [att.rotation_matrix(quat) @ w for quat, w in zip(tr.quaternions, tr.base_angular_velocity)]
    )
    angles = [(f"base {axis}", euler[:, i]) for i, axis in enumerate("xyz")]
    rates = [(f"ω0,{axis}", omega_inertial[:, i]) for i, axis in enumerate("xyz")]
    return angles, rates


def _bound_lines(ax, limits: dict, key: str, source: str, peak: float) -> None:
    """Dotted lines at ± each joint's bound (``limits[key]``, from the JSON's ``limits``) that lies within 1.5 times
    the panel's largest |value| ``peak``: the bounds the motion was held to, where they bind (a far bound would only
    flatten the curves)."""
    bounds = sorted({float(b) for b in limits.get(key) or [] if b is not None and b <= 1.5 * peak})
    for k, bound in enumerate(bounds):
        label = f"bound ({'URDF' if limits.get(source) == 'urdf' else 'flag'})" if k == 0 else None
        ax.axhline(bound, color="0.35", ls=":", lw=0.9, label=label)
        ax.axhline(-bound, color="0.35", ls=":", lw=0.9)


def torque_figure(result, title: str | None = None) -> plt.Figure:
    """Three panels: attitude and joint angles, their rates (Fig. 7 a, b), and the joint torques (Fig. 10 f)."""
    tr = result.trajectory
    t = tr.times
    n = tr.joint_angles.shape[1]
    names = [f"q{i + 1}" for i in range(n)]
    angles, rates = _attitude_curves(result)
    fig, axes = plt.subplots(3, 1, figsize=(7.5, 9.0), sharex=True)
    ax = axes[0]
    for label, curve in angles:
        ax.plot(t, curve, "--", label=label)
    for i, name in enumerate(names):
        ax.plot(t, tr.joint_angles[:, i], label=name)
    ax.set_ylabel("angle [rad]")
    ax.set_title("(a) base attitude and joint angles" + (" (x-y-z Euler angles)" if not result.planar else ""))
    ax.legend(loc="best", fontsize=8, ncol=2)
    ax = axes[1]
    for label, curve in rates:
        ax.plot(t, curve, "--", label=label)
    for i, name in enumerate(names):
        ax.plot(t, tr.joint_rates[:, i], label=f"{name} rate")
    limits = getattr(result, "limits", None) or {}
    _bound_lines(ax, limits, "max_joint_rate", "rate_source", float(np.max(np.abs(tr.joint_rates), initial=0.0)))
    ax.set_ylabel("rate [rad/s]")
    ax.set_title("(b) base angular velocity" + (" (inertial frame)" if not result.planar else "") + " and joint rates")
    ax.legend(loc="best", fontsize=8, ncol=2)
    ax = axes[2]
    for i in range(len(names)):
        ax.plot(t, result.torques[:, i], label=f"τ{i + 1}")
    ax.axhline(0.0, color="0.7", lw=0.6)
    _bound_lines(ax, limits, "max_joint_torque", "torque_source", float(np.max(np.abs(result.torques), initial=0.0)))
    ax.set_ylabel("joint torque [N m]")
    ax.set_xlabel("time [s]")
    ax.set_title("(c) joint torques of eq (3), by RNEA on the free-floating model")
    ax.legend(loc="best", fontsize=8)
    for ax in axes:
        ax.grid(True, lw=0.3)
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return fig


def save_torque_figure(result, path: str | Path, title: str | None = None) -> Path:
    """Write :func:`torque_figure` to a PNG file."""
    path = Path(path)
    fig = torque_figure(result, title)
    try:
        fig.savefig(path, dpi=110)
    finally:
        plt.close(fig)
    return path


def mark_time(figure: plt.Figure, time: float, label: str) -> None:
    """A vertical dashed line at ``time`` [s] on every panel of ``figure``, labelled on the first (e.g. a join)."""
    for k, ax in enumerate(figure.axes):
        ax.axvline(time, color="k", ls="--", lw=0.9)
        if k == 0:
            ax.annotate(
                label,
                xy=(time, 1.0),
                xycoords=("data", "axes fraction"),
                xytext=(3, -10),
                textcoords="offset points",
                fontsize=8,
                ha="left",
                va="top",
            )


def mission_figure(result, name: str) -> plt.Figure:
    """:func:`torque_figure` of a mission's whole timeline (a :class:`~ffsr_pin.manoeuvre.mission.MissionResult`),
    with the join of the reorientation and the path marked on every panel."""
    figure = torque_figure(
        result,
        title=f"{name}: reorientation ({result.reorient.turn_deg:.1f}° in {result.join_time:.4g} s), "
        f"then the path ({result.duration - result.join_time:.4g} s)",
    )
    mark_time(figure, result.join_time, "join: path starts")
    return figure
