"""The figure of ``ffsr search``: the line A→B, where it meets a DS, the path found, and the DS locus.

Planar robots: in the plane, on the PDW / PIW annuli (Fig. 4a, :mod:`ffsr_pin.analysis.workspace`: where S = 0
can occur), with the body's box at the start. Spatial robots: the radial profile |r_E(σ)| of both paths over the
PDW / PIW shells about the CM (:mod:`ffsr_pin.analysis.workspace_spatial`). The caller computes the workspace and
the box; this module only draws.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from matplotlib.patches import Polygon, Wedge

from ffsr_pin.model import attitude as att
from ffsr_pin.plots import ADMISSIBLE_COLOR, INADMISSIBLE_COLOR, legend_below, new_figure, plain

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from ffsr_pin.analysis.workspace import Workspace as PlanarWorkspace
    from ffsr_pin.analysis.workspace_spatial import SpatialWorkspace
    from ffsr_pin.planners.keepout import BodyBox
    from ffsr_pin.planners.search import SearchResult
    from ffsr_pin.problem import Problem

FOUND_COLOR = "tab:blue"


def _verdict(result) -> str:
    return "admissible" if result.admissible else "not admissible"


def _configured(problem: Problem, result) -> str:
    """The legend of the configured path from the start."""
    name = "line A→B" if problem.path.kind == "line" else f"configured {problem.path.kind}"
    return f"{name} ({'admissible' if result.baseline['admissible'] else 'not admissible'})"


def search_figure(
    problem: Problem, result: SearchResult, workspace: PlanarWorkspace | SpatialWorkspace, body: BodyBox | None = None
) -> Figure:
    """The figure for a :class:`~ffsr_pin.planners.search.SearchResult` on ``problem`` (the configured line), over
    the robot's ``workspace`` (planar or spatial, as the robot), with the base ``body``'s box at the start (planar)."""
    if problem.robot.planar:
        return _planar(problem, result, workspace, body)
    return _spatial(problem, result, workspace)


def _planar(problem: Problem, result, workspace, body):
    figure, ax = new_figure(size=(6.4, 7.0))
    for a, b in workspace.pdw:
        ax.add_patch(
            Wedge(
                (0, 0),
                b,
                0,
                360,
                width=b - a,
                facecolor=INADMISSIBLE_COLOR,
                alpha=0.18,
                edgecolor="none",
                label="DS locus: PDW (S = 0 possible)",
            )
        )
    for a, b in workspace.piw:
        ax.add_patch(
            Wedge(
                (0, 0),
                b,
                0,
                360,
                width=b - a,
                facecolor=ADMISSIBLE_COLOR,
                alpha=0.18,
                edgecolor="none",
                label="PIW (no DS from any start)",
            )
        )
    line = problem.path.points_to_draw()
    ax.plot(*line.T, "k--", lw=1.5, label=_configured(problem, result))
    point = result.baseline.get("singular_point")
    if point is not None:
        ax.plot(point[0], point[1], "x", color=INADMISSIBLE_COLOR, ms=11, mew=2.5, label="C: it meets S = 0")
        ax.annotate("C", point[:2], textcoords="offset points", xytext=(6, -12))
    found = result.path.points_to_draw()
    ax.plot(*found.T, "-", color=FOUND_COLOR, lw=2.4, label=f"found {result.path.kind} ({_verdict(result)})")
    waypoints = np.array(result.path.describe()["points"])
    ax.plot(*waypoints[1:-1].T, "o", color=FOUND_COLOR, ms=5, label="free waypoints")
    ax.plot(*waypoints[[0, -1]].T, "ks", ms=6)
    ax.annotate("A", waypoints[0], textcoords="offset points", xytext=(6, -12))
    ax.annotate("B", waypoints[-1], textcoords="offset points", xytext=(-14, 6))
    _draw_body(ax, problem, result, body)
    ax.plot([0], [0], "k+", ms=12, label="system CM")
    limit = 1.08 * workspace.reach[1]
    ax.set(xlim=(-limit, limit), ylim=(-limit, limit), aspect="equal", xlabel="x [m]", ylabel="y [m]")
    start = result.start_json()
    ax.set_title(
        plain(
            f"Searching the path from θ0 = {start['theta0_deg']:.1f}°: length {result.path.length / result.line_length:.2f} × |AB|,\n"
            f"min |S| {result.min_abs_measure:.3g} (margin S0 = {abs(result.margin_value):g})"
        ),
        fontsize=10,
    )
    legend_below(ax, columns=2)
    return figure


def _draw_body(ax, problem: Problem, result: SearchResult, box: BodyBox | None) -> None:
    """The body's box at the start (its footprint in the plane), when the search had one."""
    if box is None or not np.all(np.isfinite(result.joint_angles)):
        return
    corners = box.centre[:2] + box.half[:2] * np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]])
    R = att.rotation_matrix(result.quaternion)[:2, :2]
    base = problem.robot.base_position_for_fixed_cm(result.joint_angles, result.quaternion)[:2]
    ax.add_patch(
        Polygon(
            base + corners @ R.T, closed=True, facecolor="0.6", edgecolor="0.3", alpha=0.6, label="body at the start"
        )
    )


def _spatial(problem: Problem, result, workspace):
    figure, ax = new_figure(size=(7.0, 5.0))
    for a, b in workspace.pdw:
        ax.axhspan(a, b, color=INADMISSIBLE_COLOR, alpha=0.22, lw=0, label="DS locus: PDW shell (S = 0 possible)")
    for a, b in workspace.piw:
        ax.axhspan(a, b, color=ADMISSIBLE_COLOR, alpha=0.22, lw=0, label="PIW shell (no DS from any start)")
    for r in workspace.reach:
        ax.axhline(r, color="0.3", ls=":", lw=1.0, label="reach")
    sigma = np.linspace(0.0, 1.0, 401)
    ax.plot(
        sigma, np.linalg.norm(problem.path.position(sigma), axis=1), "k--", lw=1.5, label=_configured(problem, result)
    )
    point = result.baseline.get("singular_point")
    if point is not None:
        s_c, _ = problem.path.closest(np.asarray(point))
        ax.plot(s_c, np.linalg.norm(point), "x", color=INADMISSIBLE_COLOR, ms=11, mew=2.5, label="C: it meets S = 0")
    ax.plot(
        sigma,
        np.linalg.norm(result.path.position(sigma), axis=1),
        "-",
        color=FOUND_COLOR,
        lw=2.4,
        label=f"found {result.path.kind} ({_verdict(result)})",
    )
    span = workspace.reach[1] - workspace.reach[0]
    ax.set(
        xlim=(0.0, 1.0),
        ylim=(max(0.0, workspace.reach[0] - 0.05 * span), workspace.reach[1] + 0.05 * span),
        xlabel="σ (fraction of each path)",
        ylabel="|r_E| distance from the system CM [m]",
    )
    ax.set_title(
        plain(
            f"Searching the path: length {result.path.length / result.line_length:.2f} × |AB|, "
            f"min |S| {result.min_abs_measure:.3g} (|S0| = {abs(result.margin_value):g})"
        ),
        fontsize=10,
    )
    legend_below(ax, columns=2)
    return figure
