"""The figures of a study's report, as matplotlib Figures (the toolkit's plots, plus the report's own few).

Admissible and inadmissible are drawn in :data:`~ffsr_pin.plots.ADMISSIBLE_COLOR` and
:data:`~ffsr_pin.plots.INADMISSIBLE_COLOR`, the colours of the page's text as well.
"""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from ffsr_pin.plots import ADMISSIBLE_COLOR, INADMISSIBLE_COLOR, legend_below, new_figure, plain


def measure_axis_label(measure: str, prefix: str = "S") -> str:
    """A measure has the scale (and units) of its margin S0; say so on the axis."""
    return f"{prefix} ({measure}) [scale of S0]"


def robot_and_path(study) -> Figure:
    """The system at instants along the recommended motion, with the path A→B (Figs. 5/6 or 8/9 style)."""
    problem, run = study.problem, study.recommended_run
    title = "the recommended motion along the path A→B"
    if study.planar:
        from ffsr_pin.plots.planar import snapshots_figure

        return snapshots_figure(problem, run, title=title)
    from ffsr_pin.plots.spatial import snapshots_figure

    return snapshots_figure(problem, run, None, title)


def verdict(study) -> Figure:
    """Planar: min |S| against θ0 with the plan's inadmissible intervals shaded. Spatial: the SO(3) scan."""
    scan, plan_json = study.scan, study.plan_json
    if study.planar:
        from ffsr_pin.plots.planar import scan_figure
        from ffsr_pin.report.study import scan_intervals

        figure = scan_figure(scan, title="initial base angle θ0 at A")
        ax = figure.axes[0]
        band, source = (
            (plan_json["inadmissible_deg"], "ffsr plan")
            if "inadmissible_deg" in plan_json
            else (scan_intervals(scan)[1], "scan")
        )
        for k, (lo, hi) in enumerate(band):
            spans = [(lo, hi)] if lo <= hi else [(lo, 360.0), (0.0, hi)]
            for a, b in spans:
                ax.axvspan(
                    a,
                    b,
                    color=INADMISSIBLE_COLOR,
                    alpha=0.12,
                    lw=0,
                    label=f"inadmissible, {source}" if k == 0 and a == spans[0][0] else None,
                )
        ax.axvline(study.recommended.theta0_deg, color=ADMISSIBLE_COLOR, lw=1.5, ls=":", label="recommended start")
        ax.set_ylabel(measure_axis_label(scan.measure, "min |S| on the path"))
        legend_below(ax, columns=3)
        return figure
    from ffsr_pin.plots.spatial import scan_figure as spatial_scan_figure

    boundary = [
        s["initial_quaternion"]
        for s in plan_json.get("solutions", [])
        if s.get("initial_quaternion") is not None and s.get("on_branch")
    ]
    figure = spatial_scan_figure(
        scan, None, title="initial attitudes on SO(3)", boundary=np.array(boundary) if boundary else None
    )
    from ffsr_pin.model.so3 import rotation_vectors

    ax = figure.axes[0]
    ax.scatter(
        *rotation_vectors(study.recommended.quaternion).T,
        s=120,
        c=ADMISSIBLE_COLOR,
        marker="P",
        edgecolors="k",
        label="recommended start",
    )
    # A dense scan hides what matters behind the admissible cloud: draw the inadmissible samples, the tangent
    # starts and the recommended start over it (the plot's artists: inadmissible, admissible, tangent, ours).
    ax.computed_zorder = False
    inadmissible, admissible, *marks = ax.collections
    admissible.set_alpha(0.45)
    inadmissible.set_zorder(3)
    for k, mark in enumerate(marks):
        mark.set_zorder(4 + k)
    ax.legend(loc="upper left", fontsize=8)
    figure.axes[-1].set_ylabel(measure_axis_label(scan.measure, "min |S| along the path"))
    return figure


def measure_along_path(study) -> Figure:
    """S against the path fraction σ for the recommended start and the worst sampled one; |S| < |S0| shaded."""
    figure, ax = new_figure(size=(7.0, 4.0))
    margin = abs(study.problem.follower.margin)
    runs = [("recommended start", study.recommended_run, ADMISSIBLE_COLOR, "-")]
    if study.worst_run is not None:  # drawn in the verdict's colour, like its row in the table
        runs.append(
            (
                "worst sampled start",
                study.worst_run,
                ADMISSIBLE_COLOR if study.worst_run.admissible else INADMISSIBLE_COLOR,
                "--",
            )
        )
    for label, run, colour, style in runs:
        ax.plot(
            run.fractions,
            run.measures,
            style,
            color=colour,
            lw=1.8,
            label=f"{label} (min |S| = {run.min_abs_measure:.3g})",
        )
        if run.singular_point is not None:
            ax.plot(
                run.fractions[-1],
                run.measures[-1],
                "x",
                color=colour,
                ms=10,
                mew=2.5,
                label=f"dynamic singularity at σ = {run.fractions[-1]:.3f}",
            )
    ax.axhspan(
        -margin, margin, color=INADMISSIBLE_COLOR, alpha=0.10, lw=0, label=f"|S| < |S0| = {margin:g} (inadmissible)"
    )
    ax.axhline(0.0, color="0.3", lw=0.8)
    ax.set(
        xlim=(0.0, 1.0),
        xlabel="path fraction σ from A (0) to B (1) [-]",
        ylabel=measure_axis_label(study.scan.measure),
        title="the measure along the path",
    )
    ax.grid(alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    return figure


def motion(study) -> Figure:
    """Joint angles, rates and base attitude of the recommended motion (Fig. 7 planar, Fig. 10(a)–(e) spatial)."""
    problem, run = study.problem, study.recommended_run
    if study.planar:
        from ffsr_pin.plots.planar import time_histories_figure

        return time_histories_figure(problem, run)
    from ffsr_pin.plots.spatial import motion_figure

    figure = motion_figure(problem, run, None, title="the recommended motion")
    figure.axes[5].set_ylabel(measure_axis_label(study.scan.measure))
    return figure


def torques(study) -> Figure:
    """The joint torques τ of eq (3) against time, by RNEA on the free-floating model (Fig. 10(f) style)."""
    result = study.torques
    figure, ax = new_figure(size=(7.0, 3.6))
    t = result.trajectory.times
    for i, name in enumerate(result.joint_names or [f"q{i + 1}" for i in range(result.torques.shape[1])]):
        ax.plot(t, result.torques[:, i], label=f"τ{i + 1} ({plain(name)})")
    ax.axhline(0.0, color="0.7", lw=0.6)
    ax.set(xlabel="t [s]", ylabel="joint torque τ [N m]", title="joint torques of the recommended motion (eq 3)")
    ax.grid(alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    return figure


def mission(study) -> Figure:
    """The mission's whole timeline: the mission command's figure, the join marked."""
    from ffsr_pin.plots.dynamics import mission_figure

    return mission_figure(study.mission, plain(study.config_path.name))
