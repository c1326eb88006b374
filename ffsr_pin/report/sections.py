"""The sections of a study's report, in the order a reader looks at them.

1. the robot (``ffsr info`` as tables) and the path, drawn;
2. the verdict: admissible θ0 intervals (planar, section IV) or the admissible fraction of an SO(3) scan with
   its Wilson interval, the SO(3) figure and section V's tangent starts (spatial);
3. the recommended start, its min |measure| and ``robustness_deg`` (— when the result does not carry it);
4. the measure along the path, for the recommended start and for the worst sampled start;
5. the motion figures (joint angles, rates, base attitude);
6. the joint torques and their forward-dynamics replay error (and, given a start, the mission from it; with a
   target, its capture: :mod:`ffsr_pin.report.capture`);
7. the meshcat animation of the recommended motion next to a singular one, where one exists (unless left out);
8. how the page was made: the input configuration verbatim, the command and the package versions.
"""

from __future__ import annotations

import numpy as np

from ffsr_pin.report import figures
from ffsr_pin.report.capture import capture_section
from ffsr_pin.report.page import (
    MISSING,
    Section,
    badge,
    embedded_page,
    escape,
    figure,
    key_values,
    number,
    paragraph,
    preformatted,
    table,
)
from ffsr_pin.report.study import CONFIDENCE, Study, scan_intervals

QUATERNION_HEADERS = ("e1 [-]", "e2 [-]", "e3 [-]", "n [-]")


def _vector(values, digits: int = 4) -> list[str]:
    return [number(x, digits) for x in values]


def _bracket(values, digits: int = 4) -> str:
    return "[" + ", ".join(number(x, digits) for x in values) + "]"


def robot_section(study: Study) -> Section:
    info, problem = study.robot_info, study.problem
    path = problem.path
    summary = key_values(
        [
            ("robot source", info["source"]),
            ("system", "planar (base xy-plane)" if info["planar"] else "spatial"),
            ("arm joints [-]", f"{info['dof']} ({', '.join(info['joints'])})"),
            ("total mass [kg]", number(info["total_mass"], 4)),
            ("end-effector frame", info["end_effector"]),
        ],
        caption="robot (ffsr info)",
        key="robot-summary",
    )
    bodies = table(
        (
            "body of joint",
            "joint type",
            "mass [kg]",
            "CM x [m]",
            "CM y [m]",
            "CM z [m]",
            "Ixx [kg m²]",
            "Iyy [kg m²]",
            "Izz [kg m²]",
        ),
        [
            [b["joint"], b["type"], number(b["mass"], 4), *_vector(b["com"]), *_vector(b["inertia_diagonal"])]
            for b in info["bodies"]
        ],
        caption="bodies (CM in the joint frame; inertia about the CM, diagonal)",
        key="robot-bodies",
    )
    follower = problem.follower
    kind = path.to_json().get("type", "line") if hasattr(path, "to_json") else "line"
    path_table = key_values(
        [
            ("path type", kind),
            *(
                [("points [m]", "; ".join(_bracket(p, 3) for p in path.describe()["points"]))]
                if "points" in getattr(path, "describe", dict)()
                else []
            ),
            ("start A [m]", _bracket(path.start)),
            ("end B [m]", _bracket(path.end)),
            ("length [m]", number(path.length, 4)),
            ("duration [s] (quintic rest-to-rest law)", number(path.duration, 3)),
            ("momentum h_CM [N m s]", _bracket(follower.h_cm, 3)),
            ("singularity measure", follower.measure_name),
            ("margin S0 [scale of the measure]", number(follower.margin, 4)),
        ],
        caption="path and singularity margin (inertial frame, origin at the system CM)",
        key="path-table",
    )
    drawing = figure(
        figures.robot_and_path(study),
        "The system at instants along the recommended motion, and the path A→B [m].",
        "figure-robot",
    )
    return Section("robot", "The robot and the path", summary + bodies + path_table + drawing)


def _intervals(rows: list[list[float]], admissible: bool, source: str) -> str:
    cls = "admissible" if admissible else "inadmissible"
    name = "admissible" if admissible else "inadmissible"
    if not rows:
        return paragraph(f"No {name} interval of θ0.")
    return table(
        ("from θ0 [deg]", "to θ0 [deg]", "width [deg]"),
        [
            [number(a, 2), number(b, 2), number((b - a) % 360.0 if [a, b] != [0.0, 360.0] else 360.0, 2)]
            for a, b in rows
        ],
        caption=f"{name} initial base angles θ0 at A ({source}; counter-clockwise, from > to wraps through 0°)",
        row_classes=[cls] * len(rows),
        key=f"{name}-intervals",
    )


def _pointing_paragraph(study: Study) -> str:
    """One line naming the base's pointing limits and their smallest margins [deg] along the recommended motion."""
    constraints = study.problem.follower.pointing
    if not constraints:
        return ""
    margins = {p.name: p for p in study.recommended_run.pointing}
    parts = []
    for c in constraints:
        m = margins.get(c.name)
        held = m is not None and m.min_margin_deg >= 0.0
        parts.append(
            f"{c.describe()}: smallest margin {number(m.min_margin_deg, 2) if m else MISSING}° at σ = "
            f"{number(m.fraction_at_min, 3) if m else MISSING} ({'kept' if held else 'BROKEN'})"
        )
    return paragraph(
        "Pointing limits of the base, along the recommended motion (every start counted admissible keeps them "
        "all the way): " + "; ".join(parts) + "."
    )


def verdict_section(study: Study) -> Section:
    plan, scan = study.plan_json, study.scan
    n = len(scan.samples)
    admissible = int(sum(s.admissible for s in scan.samples))
    lo, hi = study.fraction_interval
    fraction_table = key_values(
        [
            ("sampled initial attitudes [-]", str(n)),
            ("admissible samples [-]", str(admissible)),
            ("admissible fraction [-]", number(study.admissible_fraction, 4)),
            (f"{CONFIDENCE:.0%} Wilson interval [-]", f"{number(lo, 4)} … {number(hi, 4)}"),
        ],
        caption="scan of initial attitudes (ffsr scan)",
        key="scan-fraction",
    )
    if study.planar and "admissible_deg" in plan:
        tangency = not str(plan.get("method", "")).startswith(
            "edges"
        )  # section IV on a line, else ffsr plan's edge finder
        method = (
            "Section IV of the paper"
            if tangency
            else "The edge finder of ffsr plan (roots of min S − S0 along the path)"
        )
        source = "section IV" if tangency else "edge finder"
        lead = paragraph(
            f"{method} gives the initial base angles θ0 at A from which the path keeps |S| ≥ |S0| = {abs(plan['margin']):g} "
            f"(measure '{plan['measure']}'). In the scan of {n} angles, {number(100 * study.admissible_fraction, 1)} % are admissible.",
        )
        tangents = (
            table(
                ("θ0 [rad]", "q1 [rad]", "q2 [rad]"),
                [_vector(row) for row in plan["tangent_configurations"]],
                caption="configurations where the path is tangent to S = ±S0 (ffsr plan: tangent_configurations)",
                key="tangent-configurations",
            )
            if tangency
            else ""
        )
        body = (
            lead
            + _intervals(plan["admissible_deg"], True, source)
            + _intervals(plan["inadmissible_deg"], False, source)
            + tangents
            + fraction_table
        )
        caption = (
            "min |S| along the path against θ0 at A, for the scan's samples; the plan's inadmissible band is shaded."
        )
    elif study.planar:
        admissible_rows, inadmissible_rows = scan_intervals(scan)
        source = f"scan, edges to ±{180.0 / n:.2f}°"
        note = plan.get("note") or "the plan of section IV did not run"
        lead = paragraph(
            f"{note[:1].upper()}{note[1:]}: the intervals come from the scan of {n} angles, to within half its spacing."
        )
        body = (
            lead
            + _intervals(admissible_rows, True, source)
            + _intervals(inadmissible_rows, False, source)
            + fraction_table
        )
        caption = "min |S| along the path against θ0 at A, for the scan's samples; the scan's inadmissible intervals are shaded."
    else:
        tangency = bool(plan.get("solutions"))
        lead = paragraph(
            f"The admissible fraction of SO(3): {number(study.admissible_fraction, 3)} of {n} attitudes on a uniform grid "
            f"(Wilson {CONFIDENCE:.0%} interval {number(lo, 3)} … {number(hi, 3)})."
            + (" Section V's tangent states, integrated back to A, bound the inadmissible set." if tangency else "")
        )
        rows, classes = [], []
        for s in plan.get("solutions", []):
            initial = s["initial_quaternion"] if s["initial_quaternion"] is not None else [None] * 4
            rows.append(
                [
                    *_vector(s["tangent_q"]),
                    number(s["tangent_fraction"], 3),
                    *_vector(initial),
                    number(s["on_branch"]),
                    ("html", badge(bool(s["admissible"]))),
                    number(s["min_abs_measure"], 4),
                ]
            )
            classes.append("admissible" if s["admissible"] else "inadmissible")
        solutions = (
            table(
                (
                    *(f"tangent q{i + 1} [rad]" for i in range(study.problem.robot.dof)),
                    "tangent σ [-]",
                    *(f"initial {h}" for h in QUATERNION_HEADERS),
                    "on branch",
                    "verdict",
                    "min |S| [scale of S0]",
                ),
                rows,
                caption="section V: tangent states and the initial attitudes they give at A (ffsr plan: solutions)",
                row_classes=classes,
                key="tangent-solutions",
            )
            if rows
            else paragraph(plan.get("note") or "Section V's tangency gave no state on this path.")
        )
        body = lead + fraction_table + solutions
        caption = (
            "The sampled initial attitudes as rotation vectors θ·e [rad] (a ball of radius π), coloured by min |S|; "
            "inadmissible ones as crosses; "
            + ("section V's tangent starts as stars; " if tangency else "")
            + "the recommended start as a plus."
        )
    body += _pointing_paragraph(study)
    body += figure(figures.verdict(study), caption, "figure-verdict")
    return Section("verdict", "The verdict: admissible initial attitudes", body)


def recommended_section(study: Study) -> Section:
    start, run = study.recommended, study.recommended_run
    rows = [("chosen as", start.label)]
    if study.planar:
        rows.append(("initial base angle θ0 [deg]", number(start.theta0_deg, 3)))
    rows += [
        ("initial attitude [e1, e2, e3, n] [-]", _bracket(start.quaternion)),
        ("initial joint angles q [rad]", _bracket(start.joint_angles)),
        ("min |measure| along the path [scale of S0]", number(run.min_abs_measure, 4)),
        (
            "robustness_deg: every start tested within this angle is admissible (sampled shells, not a guarantee) [deg]",
            number(start.robustness_deg, 3) if start.robustness_deg is not None else MISSING,
        ),
        ("verdict", ("html", badge(run.admissible))),
    ]
    return Section(
        "recommended",
        "The recommended start",
        key_values(rows, caption="recommended initial state at A", key="recommended-table"),
    )


def _run_row(name: str, run, planar: bool) -> list:
    start = run.start
    attitude = number(np.degrees(start.theta0) % 360.0, 3) if planar else _bracket(start.quaternion)
    point = MISSING if run.singular_point is None else _bracket(run.singular_point[: 2 if planar else 3])
    return [
        name,
        attitude,
        ("html", badge(run.admissible)),
        number(run.reached),
        number(run.min_abs_measure, 4),
        number(run.stop_fraction, 4),
        point,
    ]


def measure_section(study: Study) -> Section:
    planar = study.planar
    rows, classes = (
        [_run_row("recommended", study.recommended_run, planar)],
        ["admissible" if study.recommended_run.admissible else "inadmissible"],
    )
    if study.worst_run is not None:
        rows.append(_run_row("worst sampled", study.worst_run, planar))
        classes.append("admissible" if study.worst_run.admissible else "inadmissible")
    runs = table(
        (
            "start",
            "θ0 at A [deg]" if planar else "attitude at A [e1, e2, e3, n] [-]",
            "verdict",
            "reached B",
            "min |S| [scale of S0]",
            "stopped at σ [-]",
            "dynamic singularity at [m]",
        ),
        rows,
        caption="the two motions (followed accurately, not stopped at the margin)",
        row_classes=classes,
        key="measure-runs",
    )
    drawing = figure(
        figures.measure_along_path(study),
        "The measure S along the path [scale of S0] against the path fraction σ [-].",
        "figure-measure",
    )
    return Section("measure", "The measure along the path", runs + drawing)


def motion_section(study: Study) -> Section:
    caption = (
        "Base attitude θ0 and joint angles [deg], and their rates [deg/s], against time [s] (Fig. 7)."
        if study.planar
        else "End-effector position [m], joint angles [rad], base attitude as x-y-z Euler angles [rad], joint rates [rad/s], "
        "base angular velocity in the inertial frame [rad/s] and the measure, against time [s] (Fig. 10(a)–(e))."
    )
    return Section("motion", "The recommended motion", figure(figures.motion(study), caption, "figure-motion"))


def torques_section(study: Study) -> Section:
    result = study.torques
    if result is None:
        return Section("torques", "Joint torques", paragraph(f"No torques: {study.torque_error}"))
    names = result.joint_names or [f"q{i + 1}" for i in range(result.torques.shape[1])]
    peaks = table(
        ("joint", "max |τ| [N m]"),
        [[name, number(x, 4)] for name, x in zip(names, result.max_abs_torque)],
        caption="largest joint torque of eq (3), by RNEA",
        key="torque-peaks",
    )
    replay = result.replay
    checks = key_values(
        [
            ("time samples [-]", str(result.trajectory.times.size)),
            ("replay: end-effector off the path, max [m]", f"{replay.max_path_error:.3e}" if replay else MISSING),
            ("replay: off the planned point, max [m]", f"{replay.max_tracking_error:.3e}" if replay else MISSING),
            ("replay: linear momentum drift [N s]", f"{replay.linear_momentum_drift:.3e}" if replay else MISSING),
            ("replay: angular momentum drift [N m s]", f"{replay.angular_momentum_drift:.3e}" if replay else MISSING),
            ("base wrench asked of the free base, max [N, N m]", f"{result.base_wrench_max:.3e}"),
            ("RNEA against H q̈ + c_h, max difference [N m]", f"{result.reduced_form_difference:.3e}"),
        ],
        caption="checks: the torques replayed through forward dynamics (ABA) from the same start",
        key="torque-replay",
    )
    drawing = figure(
        figures.torques(study),
        "Joint torques τ [N m] of the recommended motion against time [s] (Fig. 10(f)).",
        "figure-torques",
    )
    return Section("torques", "Joint torques and their replay", peaks + checks + drawing)


def mission_section(study: Study) -> Section:
    """The mission from the given start: the reorientation to the recommended start, then the path."""
    result = study.mission
    if result is None:
        return Section(
            "mission", "Mission: reorientation, then the path", paragraph(f"No mission: {study.mission_error}")
        )
    reorient = result.reorient.to_json()
    where = (
        "θ0 = " + number(reorient["from"]["theta0_deg"], 4) + "°"
        if study.planar
        else "ε = " + _bracket(reorient["from"]["quaternion"])
    )
    lead = paragraph(
        f"From {where}, an arm-only manoeuvre (Tortopidis & Papadopoulos 2007) turns the base "
        f"{number(reorient['turn_deg'], 4)}° to the recommended start, then the arm follows the path from the state it reaches. "
        "Not modelled: self-collision, contact of the arm with the spacecraft body."
    )
    rows = [
        ("admissible", ("html", badge(result.admissible))),
        ("reorientation [s]", number(result.join_time, 4)),
        ("whole timeline [s]", number(result.duration, 4)),
        ("attitude error at the join [deg]", f"{reorient['attitude_error_deg']:.3e}"),
        ("max |τ| over both phases [N m]", _bracket(result.max_abs_torque)),
        ("replay: end-effector off the path in the path phase, max [m]", f"{result.replay.max_path_error:.3e}"),
        (
            "replay: angular momentum drift [N m s]",
            f"{result.momentum_drift:.3e} (scale {number(result.angular_momentum_scale, 4)})",
        ),
        *[
            (f"pointing {p['name']}: smallest margin in the reorientation [deg]", number(p["min_margin_deg"], 4))
            for p in reorient["pointing"]
        ],
    ]
    numbers = key_values(rows, caption="the mission's numbers", key="mission-numbers")
    drawing = figure(
        figures.mission(study),
        "Base attitude and joint angles [rad], their rates [rad/s] and the joint torques [N m] against time [s]; "
        "the dashed line is the join.",
        "figure-mission",
    )
    return Section("mission", "Mission: reorientation, then the path", lead + numbers + drawing)


def animation_section(study: Study) -> Section:
    runs = study.animation_info["runs"]
    if len(runs) > 1:
        lead = (
            f"Left: {runs[0]['label']}, which reaches B. Right: {runs[1]['label']}, which meets a dynamic singularity "
            "(red sphere). Drag to orbit, scroll to zoom; the viewer's Animations menu replays the motion."
        )
    else:
        lead = f"{runs[0]['label']}. No sampled start meets a dynamic singularity, so there is no singular motion to show next to it."
    rows = [[r["label"], number(r["motion_s"], 2), number(r["plays_for_s"], 2), number(r["reached"])] for r in runs]
    info = table(
        ("motion", "motion time [s]", "plays in [s]", "reaches B"),
        rows,
        caption="animated motions",
        key="animation-runs",
    )
    frame = embedded_page(
        study.animation_html,
        "meshcat animation (self-contained, offline)",
        "figure-animation",
        print_note="The animation plays in a browser; open this page there.",
    )
    return Section("animation", "The motion in 3-D", paragraph(lead) + info + frame)


def provenance_section(study: Study, command: str) -> Section:
    versions = table(("package", "version"), sorted(study.versions.items()), caption="package versions", key="versions")
    steps = [[k, number(v, 2)] for k, v in study.seconds.items()] + [["total", number(sum(study.seconds.values()), 2)]]
    timing = table(("step", "time [s]"), steps, caption="computation time", key="timing")
    config = f"<p>Command: <code>{escape(command)}</code></p><p>Configuration <code>{escape(study.config_path.name)}</code>, verbatim:</p>"
    return Section(
        "provenance",
        "How this page was made",
        config + preformatted(study.config_text, key="config-text") + versions + timing,
    )


def study_sections(study: Study, command: str) -> list[Section]:
    """Every section of a study's report, in order."""
    return [
        robot_section(study),
        verdict_section(study),
        recommended_section(study),
        measure_section(study),
        motion_section(study),
        torques_section(study),
        *([mission_section(study)] if study.mission is not None or study.mission_error is not None else []),
        *([capture_section(study.capture, study.config_path.name)] if study.capture is not None else []),
        *([animation_section(study)] if study.animation_html is not None else []),
        provenance_section(study, command),
    ]
