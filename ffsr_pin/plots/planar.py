"""Figures of Example 1 (paper Figs. 4a, 4b, 5, 6 and 7) for any planar 2-dof problem."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin
from matplotlib.patches import Polygon, Wedge

from ffsr_pin.model import attitude as att
from ffsr_pin.plots import ADMISSIBLE_COLOR, INADMISSIBLE_COLOR, break_wraps, legend_below, new_figure

if TYPE_CHECKING:
    from ffsr_pin.problem import Problem


def draw_path(ax, path, style: str = "k-", label: str = "path", **kwargs) -> None:
    """The path as a curve through its points to draw, with A and B marked."""
    ax.plot(*path.points_to_draw()[:, :2].T, style, label=label, **kwargs)
    ax.annotate("A", path.start[:2], textcoords="offset points", xytext=(6, -12))
    ax.annotate("B", path.end[:2], textcoords="offset points", xytext=(6, 4))


def workspace_figure(problem: Problem, workspace):
    """Fig. 4a: the PDW and PIW annuli about the CM, with the path A→B drawn on them."""
    figure, ax = new_figure(size=(6.0, 6.0))
    for a, b in workspace.pdw:
        ax.add_patch(
            Wedge(
                (0, 0), b, 0, 360, width=b - a, facecolor=INADMISSIBLE_COLOR, alpha=0.25, edgecolor=INADMISSIBLE_COLOR
            )
        )
    for a, b in workspace.piw:
        ax.add_patch(
            Wedge((0, 0), b, 0, 360, width=b - a, facecolor=ADMISSIBLE_COLOR, alpha=0.25, edgecolor=ADMISSIBLE_COLOR)
        )
    draw_path(ax, problem.path, "k-", label="path A→B", lw=2)
    ax.plot([0], [0], "k+", ms=12, label="system CM")
    ax.plot([], [], "s", color=INADMISSIBLE_COLOR, alpha=0.4, label="PDW (S = 0 possible)")
    ax.plot([], [], "s", color=ADMISSIBLE_COLOR, alpha=0.4, label="PIW (no dynamic singularity)")
    limit = 1.08 * workspace.reach[1]
    ax.set(
        xlim=(-limit, limit),
        ylim=(-limit, limit),
        aspect="equal",
        xlabel="x [m]",
        ylabel="y [m]",
        title="Path independent / dependent workspace",
    )
    ax.legend(loc="upper right", fontsize=8)
    return figure


def singularity_curves_figure(problem: Problem, function, runs: dict):
    """Fig. 4b: S = 0 and S = ±S0 in (q1, q2), with the configuration curves of the given runs (label -> FollowResult)."""
    figure, ax = new_figure(size=(6.4, 5.6))
    grid = np.linspace(-np.pi, np.pi, 721)
    Q1, Q2 = np.meshgrid(grid, grid)
    S = function(Q1, Q2)
    margin = abs(problem.follower.margin)
    ax.contour(Q1, Q2, S, levels=[0.0], colors="k", linewidths=2.0)
    ax.contour(Q1, Q2, S, levels=[-margin, margin], colors="tab:orange", linestyles="--", linewidths=1.2)
    ax.plot([], [], "k-", lw=2, label="singularity curves S = 0")
    ax.plot([], [], "--", color="tab:orange", label=f"margin curves S = ±{margin:g}")
    for (label, result), color in zip(runs.items(), ("tab:blue", "tab:red", "tab:green", "tab:purple")):
        q = break_wraps(result.joint_angles)
        ax.plot(q[:, 0], q[:, 1], color=color, lw=1.8, label=label)
        ax.plot(*result.joint_angles[0], "o", color=color)
        if result.singular_point is not None:
            ax.plot(*break_wraps(result.joint_angles[-1:])[0], "x", color=color, ms=10, mew=2)
    ax.set(
        xlim=(-np.pi, np.pi),
        ylim=(-np.pi, np.pi),
        xlabel="q1 [rad]",
        ylabel="q2 [rad]",
        title="S = 0, S = ±S0 and configuration curves\n(o: start at A, x: dynamic singularity)",
    )
    ax.legend(loc="lower left", fontsize=8)
    return figure


def _body_points(problem: Problem, joint_angles: np.ndarray, quaternion: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(base origin, [joint 1, …, end-effector]) in the inertial plane [m], with the CM at the origin."""
    robot = problem.robot
    q = robot.pinocchio_configuration(joint_angles, quaternion)
    q[:3] = robot.base_position_for_fixed_cm(joint_angles, quaternion)
    data = robot.model.createData()
    pin.forwardKinematics(robot.model, data, q)
    pin.updateFramePlacements(robot.model, data)
    chain = [data.oMi[j].translation[:2] for j in range(2, robot.model.njoints)]
    chain.append(data.oMf[robot.ee_frame_id].translation[:2])
    return data.oMi[1].translation[:2].copy(), np.array(chain)


def snapshots_figure(problem: Problem, result, count: int = 7, title: str = ""):
    """Figs. 5/6: the arm and base at ``count`` instants along the path; a DS (point C) is marked."""
    figure, ax = new_figure(size=(6.4, 6.0))
    draw_path(ax, problem.path, "k:", label="desired path", lw=1)
    targets = np.linspace(result.fractions[0], result.fractions[-1], count)  # evenly along the path travelled
    indices = np.unique([int(np.argmin(np.abs(result.fractions - f))) for f in targets])
    shades = np.linspace(0.25, 1.0, len(indices))
    for k, shade in zip(indices, shades):
        base, chain = _body_points(problem, result.joint_angles[k], result.quaternions[k])
        half = np.linalg.norm(chain[0] - base) / 1.4142
        R = att.rotation_matrix(result.quaternions[k])[:2, :2]
        corners = base + (R @ (half * np.array([[1, 1], [-1, 1], [-1, -1], [1, -1]]).T)).T
        color = (0.1, 0.2, 0.6, shade)
        ax.add_patch(Polygon(corners, closed=True, facecolor=(0.6, 0.7, 0.9, 0.35 * shade), edgecolor=color))
        ax.plot(*np.vstack([base, chain]).T, "-o", color=color, ms=3, lw=1.6)
    ee = np.array([problem.follower.ee_inertial(q, e)[:2] for q, e in zip(result.joint_angles, result.quaternions)])
    ax.plot(ee[:, 0], ee[:, 1], "g-", lw=1.5, label="end-effector")
    if result.singular_point is not None:
        c = result.singular_point[:2]
        ax.plot(*c, "rx", ms=12, mew=2.5, label=f"C: DS at ({c[0]:.3f}, {c[1]:.3f}) m")
    ax.plot([0], [0], "k+", ms=10, label="system CM")
    ax.set(aspect="equal", xlabel="x [m]", ylabel="y [m]", title=title)
    ax.autoscale_view()
    ax.legend(loc="best", fontsize=8)
    return figure


def time_histories_figure(problem: Problem, result, title: str = ""):
    """Fig. 7: θ0, q1, q2 (a) and their rates (b) against time under the path's time law (eq 31)."""
    from ffsr_pin.dynamics import rates_in_time

    follower = problem.follower
    times = result.times
    theta0 = np.unwrap([att.planar_angle(e) for e in result.quaternions])
    angles = np.column_stack([theta0, np.unwrap(result.joint_angles, axis=0)])
    rates = []
    for t, q, e in zip(times, result.joint_angles, result.quaternions):
        qdot, omega = rates_in_time(follower, t, q, e, orientation=result.orientation)  # per second
        rates.append(np.concatenate([[omega[2]], qdot]))
    rates = np.array(rates)
    figure, (ax_a, ax_b) = new_figure(2, 1, size=(6.4, 6.4))
    labels = ("θ0", "q1", "q2")
    for j, label in enumerate(labels):
        ax_a.plot(times, np.degrees(angles[:, j]), label=label)
        ax_b.plot(times, np.degrees(rates[:, j]), label=f"d{label}/dt")
    ax_a.set(ylabel="angle [deg]", title=title or "(a) base attitude and joint angles")
    ax_b.set(xlabel="t [s]", ylabel="rate [deg/s]", title="(b) rates")
    for ax in (ax_a, ax_b):
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    return figure


def scan_figure(scan, title: str = "initial base angles θ0"):
    """min |S| along the path against the initial θ0 of a planar scan, inadmissible starts marked."""
    figure, ax = new_figure(size=(7.0, 4.2))
    theta0 = np.array([s.theta0_deg for s in scan.samples])
    values = np.array([s.min_abs_measure for s in scan.samples])
    admissible = np.array([s.admissible for s in scan.samples])
    ax.plot(theta0, values, "-", color="0.6", lw=0.8)
    ax.plot(
        theta0[admissible],
        values[admissible],
        ".",
        color=ADMISSIBLE_COLOR,
        ms=4,
        label=f"admissible ({admissible.sum()})",
    )
    ax.plot(
        theta0[~admissible],
        values[~admissible],
        "x",
        color=INADMISSIBLE_COLOR,
        ms=4,
        label=f"inadmissible ({(~admissible).sum()})",
    )
    ax.axhline(abs(scan.margin), color="0.2", ls="--", lw=1.2, label=f"|S0| = {abs(scan.margin):g}")
    ax.set(
        xlim=(0, 360),
        xlabel="θ0 at A [deg]",
        ylabel=f"min |{scan.measure}| along the path",
        title=f"{title}: {len(scan.samples)} samples",
    )
    legend_below(ax)
    return figure
