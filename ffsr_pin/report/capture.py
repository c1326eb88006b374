"""The capture section of a study's report (issue 29), when the configuration has ``target:`` and ``capture:``.

What ``ffsr capture`` computes (:func:`~ffsr_pin.intercept.run.run_capture`) for the configuration, in this order:

- the best (T, attitude) by ``capture.objective`` (Aghili 2012: the planner chooses the capture time T), and its
  approach;
- the contact (Flores-Abad et al. 2014): the relative velocity the impulse removes, the impulse, and the chaser's
  plus the target's linear and angular momentum before and after it;
- after the grasp (Virgili-Llop & Romano 2019; Nanos & Papadopoulos 2017): the braking's duration and largest
  joint torque, and the rotation the stack keeps, ω = I_locked(q)⁻¹ h [deg/s];
- the window's figure (:func:`~ffsr_pin.plots.capture.capture_figure`) and the meshcat animation of the capture
  (:func:`~ffsr_pin.intercept.scene.capture_scene_html`);
- the window: for each T, whether some initial attitude's approach is admissible, the min |measure| along the
  approach of T's best attitude, and its peak base rate.

:func:`run_capture_study` computes it; :func:`capture_section` renders it. Nothing here writes a file.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from ffsr_pin.errors import ConfigError, FfsrError, InputValueError
from ffsr_pin.report.page import (
    MISSING,
    Section,
    badge,
    embedded_page,
    figure,
    key_values,
    number,
    paragraph,
    table,
)

if TYPE_CHECKING:
    from ffsr_pin.problem import Problem

DEFAULT_ATTITUDES = 32
"""Initial attitudes scanned with each T, as ``ffsr capture``'s default."""
ANIMATION_PLAYBACK_S = 10.0
"""[s] how long the capture's animation plays (the whole timeline: approach, grasp, braking)."""


@dataclass
class CaptureStudy:
    """The capture of a study: ``run`` (a :class:`~ffsr_pin.intercept.run.CaptureRun`), or ``error`` (why there is
    none); ``animation_html`` meshcat's page of it (None when left out, or when no (T, attitude) works)."""

    run: Any = None
    error: str | None = None
    animation_html: str | None = None
    animation_info: dict | None = None
    seconds: float = 0.0

    @property
    def payload(self) -> dict | None:
        """The JSON object of ``ffsr capture`` (None without a run)."""
        return None if self.run is None else self.run.payload


def wants_capture(config) -> bool:
    """A configuration with ``target:`` and ``capture:`` sections has a capture section in its report (a ``capture:``
    that is not a mapping is then refused by its parser, not left out of the page without a word)."""
    return config.target is not None and config.raw.get("capture") is not None


REORIENT_OPTIONS = frozenset({"from", "from_q", "target", "limits", "tolerance", "objective"})
"""The ``option`` of an InputValueError the reorientation raises (``ffsr reorient``'s flags): with a start, the
reorientation's refusal is said in the section, as the mission section says its own."""


def run_capture_study(
    problem: Problem,
    attitudes: int = DEFAULT_ATTITUDES,
    animation: bool = True,
    from_attitude: tuple | None = None,
) -> CaptureStudy:
    """Plan the configuration's capture as ``ffsr capture`` does with ``attitudes`` initial attitudes, with its
    timeline's ABA replay, and the animation unless ``animation`` is False. ``from_attitude``: (θ0 [deg] or None,
    quaternion or None), the base's attitude now: the arm first reorients the base from it to the attitude the window
    prefers, as the capture command does from a given start. A configuration error (a window out of reach, a
    bad key) is the user's and is raised; any other failure of the planning (the reorientation's included) is said
    in the section (``error``)."""
    from ffsr_pin.intercept.run import run_capture

    started = time.perf_counter()
    reorient = None
    if from_attitude is not None:
        reorient = {"from_theta0_deg": from_attitude[0], "from_quaternion": from_attitude[1]}
    try:
        run = run_capture(problem, attitudes=attitudes, reorient=reorient)
    except ConfigError:
        raise
    except InputValueError as error:
        if reorient is None or getattr(error, "option", None) not in REORIENT_OPTIONS:
            raise
        return CaptureStudy(error=f"the reorientation first: {error}", seconds=time.perf_counter() - started)
    except FfsrError as error:
        return CaptureStudy(error=str(error), seconds=time.perf_counter() - started)
    study = CaptureStudy(run=run)
    if animation and run.timeline is not None:
        from ffsr_pin.intercept.scene import capture_scene_html

        study.animation_html, study.animation_info = capture_scene_html(
            run.plan, run.timeline, playback=ANIMATION_PLAYBACK_S
        )
    study.seconds = time.perf_counter() - started
    return study


def _bracket(values, digits: int = 4) -> str:
    return "[" + ", ".join(number(x, digits) for x in values) + "]"


def _scientific(values) -> str:
    return "[" + ", ".join(f"{float(x):.3e}" for x in values) + "]"


def _significant(values, digits: int = 9) -> str:
    """Momenta to ``digits`` significant digits: a component that is zero to rounding shows as what it is."""
    return "[" + ", ".join(f"{float(x):.{digits}g}" for x in values) + "]"


def _attitude(attitude: dict | None) -> str:
    if attitude is None:
        return MISSING
    if "theta0_deg" in attitude:
        return f"θ0 = {number(attitude['theta0_deg'] % 360.0, 2)}°"
    return _bracket(attitude["quaternion"])


def _window_table(payload: dict) -> str:
    rows, classes = [], []
    for r in payload["window"]:
        chosen = payload["capture_time"] is not None and r["T"] == payload["capture_time"]
        rows.append(
            [
                number(r["T"], 3),
                ("html", badge(bool(r["admissible"]))),
                number(r["min_abs_measure"], 4),
                number(r["base_rate"], 3),
                str(r.get("admissible_attitudes", MISSING)),
                (r["reason"] or "") + (" (chosen)" if chosen else ""),
            ]
        )
        verdict = "admissible" if r["admissible"] else "inadmissible"
        classes.append(f"{verdict} best" if chosen else verdict)
    return table(
        (
            "T [s]",
            "admissible",
            "min |measure| [scale of S0]",
            "base rate [deg/s]",
            "admissible attitudes [-]",
            "reason",
        ),
        rows,
        caption=f"the window: one row per capture time T, for its best attitude ({payload['attitudes']} attitudes each)",
        row_classes=classes,
        key="capture-window",
    )


def _best_table(payload: dict) -> str:
    a = payload["approach"]
    rows = [
        ("capture time T [s]", number(payload["capture_time"], 4)),
        ("grasp time T + track_s [s]", number(payload["grasp_time"], 4)),
        ("initial attitude", _attitude(payload["attitude"])),
        ("objective", payload["objective"]),
        ("approach", ("html", badge(bool(a["admissible"])))),
        ("approach starts at t [s]", number(a["start_time"], 4)),
        ("min |measure| along the approach [scale of S0]", number(a["min_abs_measure"], 4)),
        ("peak base rate along the approach [deg/s]", number(a["base_rate_deg_s"], 4)),
        ("peak joint rate |q̇| [rad/s]", number(a["max_joint_rate"], 4)),
        ("max |τ| along the approach [N m]", _bracket(a["max_abs_torque"])),
        *[(f"pointing {p['name']}: smallest margin [deg]", number(p["min_margin_deg"], 3)) for p in a["pointing"]],
    ]
    if "reorient" in payload:
        r = payload["reorient"]
        rows.insert(
            0, ("reorientation first", f"{number(r['turn_deg'], 2)}° in {number(r['duration'], 3)} s (arm only)")
        )
    return key_values(rows, caption="the best (T, attitude) and its approach", key="capture-best")


def _contact_table(payload: dict) -> str:
    c = payload["contact"]
    before, after = c["momentum_before"], c["momentum_after"]
    rows = [
        ("grasp", c["grasp"]),
        (f"relative velocity removed ({', '.join(c['rows'])}) [m/s, rad/s]", _scientific(c["relative_velocity"])),
        ("impulse (N s, N m s)", _scientific(c["impulse"])),
        ("linear momentum before [N s]", _significant(before["linear"])),
        ("linear momentum after [N s]", _significant(after["linear"])),
        ("angular momentum before [N m s]", _significant(before["angular"])),
        ("angular momentum after [N m s]", _significant(after["angular"])),
        ("base angular velocity jump [deg/s]", _bracket(c["base_angular_velocity_jump_deg_s"], 5)),
    ]
    return key_values(
        rows,
        caption="the contact: an impulse of pinocchio.impulseDynamics on the two-body model",
        key="capture-contact",
    )


def _after_table(payload: dict) -> str:
    a = payload["after"]
    braking = (
        number(a["braking_duration"], 4)
        if a["braking_duration"] is not None
        else f"none within the torque limit: {a.get('reason')}"
    )
    rows = [
        ("braking duration [s]", braking),
        ("max |τ| of the braking [N m]", _bracket(a["max_abs_torque"])),
        ("min |measure| along the braking [scale of S0]", number(a.get("min_abs_measure"), 4)),
        ("stack angular velocity I_locked⁻¹ h [deg/s]", _bracket(a["stack_angular_velocity_deg_s"], 5)),
        ("base angular velocity at rest [deg/s]", _bracket(a["base_angular_velocity_deg_s"], 5)),
        *[
            (f"pointing {p['name']}: smallest margin along the braking [deg]", number(p["min_margin_deg"], 3))
            for p in a.get("pointing", [])
        ],
        (
            "replay (ABA: approach, impulse, braking): end-effector off the plan, max [m]",
            MISSING if payload.get("replay_max_error") is None else f"{payload['replay_max_error']:.3e}",
        ),
        *(
            [
                (
                    "replay within its tolerance",
                    ("html", badge(bool(payload["replay_holds"]), "yes", "NO: not as planned")),
                )
            ]
            if payload.get("replay_holds") is not None
            else []
        ),
    ]
    return key_values(rows, caption="after the grasp: the braking of the stack", key="capture-after")


def _berth_table(payload: dict) -> str:
    """The berthing after the braking (``capture.berth``: a path in the base frame, followed with the stack's h)."""
    b = payload["berth"]
    rows = [
        ("admissible", "yes" if b["admissible"] else "no"),
        ("stop reason", str(b["stop_reason"])),
        ("duration [s]", number(b["duration"], 4)),
        ("min |measure| along the berthing [scale of S0]", number(b.get("min_abs_measure"), 4)),
        ("max |τ| of the berthing [N m]", _bracket(b["max_abs_torque"])),
        ("end-effector off the base-frame path, max [m]", f"{b['path_error_max']:.3e}"),
        *[
            (f"pointing {p['name']}: smallest margin along the berthing [deg]", number(p["min_margin_deg"], 3))
            for p in b.get("pointing", [])
        ],
    ]
    return key_values(
        rows, caption="the berthing: a path in the base frame, with the stack's momentum", key="capture-berth"
    )


def capture_section(capture: CaptureStudy, config_name: str) -> Section:
    """The capture's section (module doc)."""
    title = "Capture of the target"
    if capture.run is None:
        return Section("capture", title, paragraph(f"No capture: {capture.error}"))
    from ffsr_pin.plots import plain
    from ffsr_pin.plots.capture import capture_figure

    payload, run = capture.payload, capture.run
    window = payload["window"]
    good = sum(bool(r["admissible"]) for r in window)
    target = payload["target"]
    lead = (
        f"The chaser meets the grasp point of '{target['name']}' ({number(target['mass'], 1)} kg) with zero relative "
        f"velocity at a capture time T it chooses (Aghili 2012), clear of dynamic singularities: {good} of "
        f"{len(window)} capture times from {number(window[0]['T'], 3)} s to {number(window[-1]['T'], 3)} s are "
        f"admissible with some initial attitude (objective '{payload['objective']}')."
    )
    body = paragraph(lead)
    if "reorient" in payload:
        r = payload["reorient"]
        body += paragraph(
            f"From the given attitude ({_attitude(r['from'])}), the arm first turns the base {number(r['turn_deg'], 2)}° "
            f"(an arm-only manoeuvre, as the mission section's) to {_attitude(r['end'])}, the window's preferred start, in "
            f"{number(r['duration'], 3)} s; the target moves meanwhile, so the window is scanned again from the "
            "reached state, and its capture times that come before the manoeuvre's end are left out."
        )
    if payload["capture_time"] is None:
        body += paragraph(f"No capture: {payload['approach']['stop_reason']}.")
    else:
        body += _best_table(payload) + _contact_table(payload) + _after_table(payload)
        if payload.get("berth"):
            body += _berth_table(payload)
    caption = "(a) min |measure| and (b) peak base rate of each T's best attitude against T, the chosen T dotted" + (
        "; (c–e) the joint angles, rates and torques of the timeline, the grasp dotted." if run.timeline else "."
    )
    body += figure(capture_figure(payload, run.timeline, title=plain(config_name)), caption, "figure-capture")
    if capture.animation_html is not None:
        body += paragraph(
            "The capture in 3-D: the approach (its path in yellow) meets the grasp frame (red, green, blue rods) on the "
            "target, a translucent box of its inertia, whose grasp point's track is cyan; then the stack brakes."
        )
        body += embedded_page(
            capture.animation_html,
            "meshcat animation of the capture (self-contained, offline)",
            "capture-animation",
            print_note="The animation plays in a browser; open this page there.",
        )
    body += _window_table(payload)  # last: one row per capture time
    return Section("capture", title, body)


def capture_json(capture: CaptureStudy) -> dict:
    """What the JSON of ``ffsr report`` says of the capture: its verdict and its main numbers (or its ``error``)."""
    if capture.run is None:
        return {"error": capture.error}
    payload = capture.payload
    out = {
        "capture_time": payload["capture_time"],
        "attitude": payload["attitude"],
        "admissible": bool(payload["approach"]["admissible"])
        and payload["capture_time"] is not None
        and payload.get("replay_holds") is not False,  # no verdict contradicts the run's own replay
        "replay_max_error": payload.get("replay_max_error"),
        "min_abs_measure": payload["approach"]["min_abs_measure"],
        "window_admissible_fraction": payload["window_admissible_fraction"],
    }
    if "reorient" in payload:
        out["reorient"] = payload["reorient"]
    if payload["contact"] is not None:
        out["impulse"] = payload["contact"]["impulse"]
        out["braking_duration"] = payload["after"]["braking_duration"]
        out["stack_angular_velocity_deg_s"] = payload["after"]["stack_angular_velocity_deg_s"]
    return out
