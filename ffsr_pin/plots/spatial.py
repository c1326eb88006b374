"""Figures of the spatial planner (paper section V, Example 2).

- :func:`scan_figure`: the SO(3) scan, each sampled initial attitude drawn as its rotation vector (a ball of
  radius π) and coloured by min |S| along the path; inadmissible starts in grey.
- :func:`snapshots_figure`: Fig. 8/9-style 3-D snapshots of the base (a box) and the arm along the path, with
  the path AB and, for a singular run, the point C where S = 0.
- :func:`workspace_figure`: the radial profile of the PIW / PDW shells about the CM (Fig. 4a in 3-D), with the
  path's radius |r_E| along σ.
- :func:`motion_figure`: Fig. 10(a)–(e) under the quintic time law: end-effector position, joint angles, base
  attitude as x-y-z Euler angles, joint rates, and the base angular velocity in the inertial frame.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import matplotlib

matplotlib.use("Agg")
import numpy as np  # noqa: E402
import pinocchio as pin  # noqa: E402

from ffsr_pin.model import attitude as att  # noqa: E402
from ffsr_pin.model.so3 import rotation_vectors  # noqa: E402
from ffsr_pin.plots import ADMISSIBLE_CMAP, ADMISSIBLE_COLOR, INADMISSIBLE_COLOR, legend_below, new_figure, plain, save  # noqa: E402

if TYPE_CHECKING:
    from ffsr_pin.problem import Problem


def scan_figure(
    scan, path: str | Path | None = None, title: str = "initial attitudes on SO(3)", boundary: np.ndarray | None = None
):
    """3-D scatter of the sampled attitudes' rotation vectors [rad], coloured by min |measure|.

    ``boundary`` (K×4 quaternions): initial attitudes found by the tangency method (section V), which lie on
    the boundary of the inadmissible set; drawn as black stars. With ``path`` None, the figure is returned.
    """
    quaternions = np.array([s.quaternion for s in scan.samples])
    vectors = rotation_vectors(quaternions)
    admissible = np.array([s.admissible for s in scan.samples])
    values = np.array([s.min_abs_measure for s in scan.samples])
    figure, ax = new_figure(size=(7.0, 6.0), projection="3d")
    bad = ~admissible
    ax.scatter(*vectors[bad].T, s=12, c=INADMISSIBLE_COLOR, alpha=0.8, marker="x", label=f"inadmissible ({bad.sum()})")
    points = ax.scatter(
        *vectors[admissible].T,
        s=6,
        c=values[admissible],
        cmap=ADMISSIBLE_CMAP,
        label=f"admissible ({admissible.sum()})",
    )
    figure.colorbar(points, ax=ax, shrink=0.7, label=f"min |{scan.measure}| along the path")
    if boundary is not None and len(boundary):
        ax.scatter(
            *rotation_vectors(np.asarray(boundary)).T,
            s=40,
            c="k",
            marker="*",
            label=f"tangent starts, section V ({len(boundary)})",
        )
    ax.set(
        xlabel="θ e_x [rad]",
        ylabel="θ e_y [rad]",
        zlabel="θ e_z [rad]",
        title=f"{title}: {len(scan.samples)} samples, margin {scan.margin:g}",
    )
    ax.legend(loc="upper left", fontsize=8)
    return figure if path is None else save(figure, path)  # the CLI writes the figure itself


def _box_edges(centre: np.ndarray, R: np.ndarray, side: float) -> list[np.ndarray]:
    corners = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]) * side / 2.0
    world = centre + corners @ R.T
    return [
        world[[i, j]] for i in range(8) for j in range(i + 1, 8) if np.sum(np.abs(corners[i] - corners[j]) > 0) == 1
    ]


def _skeleton(robot, joint_angles: np.ndarray, quaternion: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(base position, points base CM → joints → end-effector) [m] in the inertial frame, CM at the origin."""
    q = robot.pinocchio_configuration(
        joint_angles, quaternion, robot.base_position_for_fixed_cm(joint_angles, quaternion)
    )
    data = robot.model.createData()
    pin.forwardKinematics(robot.model, data, q)
    pin.updateFramePlacements(robot.model, data)
    joints = [data.oMi[i].translation.copy() for i in range(1, robot.model.njoints)]
    points = np.array(joints + [data.oMf[robot.ee_frame_id].translation.copy()])
    return points[0], points


def snapshot_samples(times: np.ndarray, count: int) -> np.ndarray:
    """The indices of the samples nearest to ``count`` instants evenly spread over ``times`` [s] (the integrator's
    steps, which crowd where the rates grow: evenly spread indices bunched there, near a DS, under one label)."""
    targets = np.linspace(times[0], times[-1], count)
    return np.unique([int(np.argmin(np.abs(times - t))) for t in targets])


def time_labels(times: np.ndarray) -> list[str]:
    """``t = … s`` for each time [s], with the fewest decimals (up to 3) that tell them apart."""
    for digits in range(4):
        labels = [f"t = {t:.{digits}f} s" for t in times]
        if len(set(labels)) == len(labels):
            break
    return labels


def snapshots_figure(
    problem: Problem, result, path: str | Path | None, title: str, snapshots: int = 6, base_side: float = 1.0
) -> Path:
    """System snapshots along ``result`` (a FollowResult): base box, arm links, the path, and C if singular."""
    robot = problem.robot
    figure, ax = new_figure(size=(7.0, 6.0), projection="3d")
    picks = snapshot_samples(result.times, snapshots)
    colours = matplotlib.colormaps["plasma"](np.linspace(0.0, 0.85, len(picks)))
    for colour, k, label in zip(colours, picks, time_labels(result.times[picks])):
        base, points = _skeleton(robot, result.joint_angles[k], result.quaternions[k])
        for edge in _box_edges(base, att.rotation_matrix(result.quaternions[k]), base_side):
            ax.plot(*edge.T, color=colour, lw=0.6, alpha=0.6)
        ax.plot(*points.T, "-o", color=colour, lw=2.0, ms=3, label=label)
    A, B = problem.path.start, problem.path.end
    ax.plot(*problem.path.points_to_draw().T, "k--", lw=1.0)
    ax.text(*A, " A")
    ax.text(*B, " B")
    ee = np.array([problem.follower.ee_inertial(q, e) for q, e in zip(result.joint_angles, result.quaternions)])
    ax.plot(*ee.T, "k-", lw=1.5)
    if result.singular_point is not None:
        C = result.singular_point
        ax.scatter(*C, s=60, c="red", marker="x", depthshade=False)
        ax.text(*C, f"  C ({C[0]:.3f}, {C[1]:.3f}, {C[2]:.3f})", color="red")
    ax.scatter(0, 0, 0, c="k", s=10)
    ax.set(xlabel="x [m]", ylabel="y [m]", zlabel="z [m]", title=title)
    ax.set_box_aspect((1, 1, 1))
    lo, hi = ax.get_xlim3d(), ax.get_ylim3d()
    span = max(hi[1] - hi[0], lo[1] - lo[0], np.ptp(ax.get_zlim3d()))
    for setter, lim in ((ax.set_xlim3d, lo), (ax.set_ylim3d, hi), (ax.set_zlim3d, ax.get_zlim3d())):
        mid = 0.5 * (lim[0] + lim[1])
        setter(mid - span / 2, mid + span / 2)
    ax.legend(loc="upper left", fontsize=7)
    return save(figure, path)


def motion_curves(problem: Problem, result) -> dict[str, np.ndarray]:
    """Time histories of Fig. 10(a)–(e) under the path's time law (zero momentum: rates = d/dσ · dσ/dt)."""
    from ffsr_pin.dynamics import rates_in_time

    follower = problem.follower
    times = result.times
    ee, qdot, omega = [], [], []
    for t, q, e in zip(times, result.joint_angles, result.quaternions):
        ee.append(follower.ee_inertial(q, e))
        rate_q, rate_w = rates_in_time(follower, float(t), q, e, orientation=result.orientation)  # per second
        qdot.append(rate_q)
        omega.append(att.rotation_matrix(e) @ rate_w)
    return {
        "t": times,
        "ee": np.array(ee),
        "q": result.joint_angles,
        "euler": np.unwrap(np.array([att.xyz_euler_angles(e) for e in result.quaternions]), axis=0),
        "qdot": np.array(qdot),
        "omega_inertial": np.array(omega),
    }


def motion_figure(
    problem: Problem, result, path: str | Path | None = None, title: str = "Example 2: admissible motion"
):
    """Fig. 10(a)–(e): r_E [m], q [rad], x-y-z Euler angles [rad], q̇ [rad/s], ω0 (inertial) [rad/s] vs t [s]."""
    curves = motion_curves(problem, result)
    joints = problem.robot.dof
    figure, axes = new_figure(3, 2, size=(10.0, 10.0))
    t = curves["t"]
    panels = [
        ("(a) end-effector position", "[m]", curves["ee"], ["x_E", "y_E", "z_E"]),
        ("(b) joint angles", "[rad]", curves["q"], [f"q{k + 1}" for k in range(joints)]),
        ("(c) base attitude, x-y-z Euler angles", "[rad]", curves["euler"], ["α (x)", "β (y)", "γ (z)"]),
        ("(d) joint rates", "[rad/s]", curves["qdot"], [f"dq{k + 1}/dt" for k in range(joints)]),
        ("(e) base angular velocity, inertial frame", "[rad/s]", curves["omega_inertial"], ["ω_x", "ω_y", "ω_z"]),
    ]
    for ax, (name, unit, values, labels) in zip(axes.flat, panels):
        for column, label in zip(values.T, labels):
            ax.plot(t, column, label=label)
        ax.set(title=name, xlabel="t [s]", ylabel=unit)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    ax = axes.flat[5]
    ax.plot(t, result.measures, "k-")
    ax.axhline(problem.follower.margin, color="r", ls="--", label=f"S0 = {problem.follower.margin:g}")
    ax.set(title=f"{problem.follower.measure_name} measure S along the path", xlabel="t [s]", ylabel="S")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    figure.suptitle(title)
    return figure if path is None else save(figure, path)  # the CLI writes the figure itself


def workspace_figure(problem: Problem, workspace):
    """The shells of a :class:`SpatialWorkspace` as bands of radius [m] (PIW green, PDW orange, the reach's
    bounds dashed) and the path's radius |r_E(σ)| [m] along σ ∈ [0, 1], drawn orange where it lies in the PDW."""
    figure, ax = new_figure(size=(7.0, 4.8))
    locus = f"{workspace.measure} = {workspace.level:g}"
    for a, b in workspace.pdw:
        ax.axhspan(a, b, color=INADMISSIBLE_COLOR, alpha=0.25, lw=0, label=f"PDW ({locus} possible)")
    for a, b in workspace.piw:
        ax.axhspan(a, b, color=ADMISSIBLE_COLOR, alpha=0.25, lw=0, label=f"PIW (no {locus})")
    for r in workspace.reach:
        ax.axhline(r, color="0.3", ls="--", lw=1.0, label="reach")
    sigma, radii = workspace.path_sigma, workspace.path_radii
    in_pdw = np.zeros(radii.shape, dtype=bool)
    for a, b in workspace.pdw:
        in_pdw |= (radii >= a) & (radii <= b)
    ax.plot(sigma, radii, "k-", lw=2.0, label="path |r_E(σ)|")
    ax.plot(sigma, np.where(in_pdw, radii, np.nan), "-", color=INADMISSIBLE_COLOR, lw=3.0, label="path in the PDW")
    ax.annotate("A", (0.0, radii[0]), textcoords="offset points", xytext=(4, 6))
    ax.annotate("B", (1.0, radii[-1]), textcoords="offset points", xytext=(-12, 6))
    span = workspace.reach[1] - workspace.reach[0]
    ax.set(
        xlim=(0.0, 1.0),
        ylim=(max(0.0, workspace.reach[0] - 0.05 * span), workspace.reach[1] + 0.05 * span),
        xlabel="σ (fraction of the path)",
        ylabel="distance from the system CM [m]",
        title=plain(
            f"Shells about the CM, any base attitude: {Path(problem.robot.source).name}\n"
            + (
                "the path enters the PDW: meeting the locus depends on the start attitude"
                if workspace.path_in_pdw and "inside the margin" not in workspace.statement
                else workspace.statement  # the PIW, or a redundant arm's shells inside the margin
            )
        ),
    )
    ax.title.set_fontsize(10)
    spots = np.linspace(0.12, 0.88, 9)  # each band's radii [m] at its middle, where the path is farthest from it
    for a, b in workspace.pdw + workspace.piw:
        middle = 0.5 * (a + b)
        x = spots[int(np.argmax(np.abs(np.interp(spots, sigma, radii) - middle)))]
        ax.annotate(f"[{a:.3f}, {b:.3f}] m", (x, middle), ha="center", va="center", fontsize=8, color="0.25")
    legend_below(ax, columns=3)
    return figure
