"""A campaign's page: the table of cases, the admissible fraction against each swept axis, the best case, and
how the results were made (the campaign file verbatim and the package version stored in the database).

Everything comes from the database (:class:`~ffsr_pin.campaign.store.Store`); nothing is computed again.
The best case is the finished case of largest admissible fraction, ties broken by the larger min |measure|
of its best attitude (the same rule as the best attitude within a case). In a capture campaign (a ``target``
axis) a case's admissible fraction is that of its window's capture times, and its row also says the capture's
verdict, the best capture time T, min |measure| along its approach and the contact impulse.
"""

from __future__ import annotations

import json
from collections.abc import Sequence

from ffsr_pin.report.page import (
    MISSING,
    Section,
    badge,
    escape,
    figure,
    number,
    paragraph,
    preformatted,
    render_page,
    table,
)


def best_case(summaries: Sequence) -> int | None:
    """The index in ``summaries`` of the best finished case, or None when no case is finished."""
    finished = [k for k, s in enumerate(summaries) if s.admissible_fraction is not None]
    if not finished:
        return None
    return max(
        finished,
        key=lambda k: (summaries[k].admissible_fraction, summaries[k].best_min_abs_measure or float("-inf"), -k),
    )


def best_attitude(s) -> str:
    """θ0 [deg] of a planar case, the quaternion [e1, e2, e3, n] of a spatial one."""
    if s.best_theta0_deg is not None:
        return f"θ0 = {s.best_theta0_deg:.2f}°"
    if s.best_quaternion is not None:
        return "[" + ", ".join(f"{x:.4f}" for x in s.best_quaternion) + "]"
    return "none admissible" if s.admissible_fraction is not None else MISSING


def _value(value) -> str:
    if isinstance(value, dict):
        return str(value.get("name") or json.dumps(value, sort_keys=True))
    if isinstance(value, list):
        return "[" + ", ".join(f"{v:g}" if isinstance(v, (int, float)) else str(v) for v in value) + "]"
    return f"{value:g}" if isinstance(value, (int, float)) and not isinstance(value, bool) else str(value)


AXIS_UNITS = {"path": "", "singularity.margin": " [-]", "momentum": " h_CM [N m s]", "robot": "", "samples": " [-]"}
CAPTURE_HEADERS = ("capture", "best T [s]", "min |measure| along its approach [-]", "contact impulse (N s, N m s)")


def _capture_cells(s) -> list:
    """A capture case's verdict, best T, min |measure| and impulse (dashes while it is not run)."""
    capture = s.capture or {}
    if not capture:
        return [MISSING] * len(CAPTURE_HEADERS)
    impulse = capture["impulse"]
    return [
        ("html", badge(capture["admissible"], "capture", "no capture")),
        number(capture["capture_time"], 3),
        number(capture["min_abs_measure"], 4),
        MISSING if impulse is None else "[" + ", ".join(f"{x:.4g}" for x in impulse) + "]",
    ]


def cases_section(summaries: Sequence, axes: list[str], best: int | None) -> Section:
    captures = any(s.capture is not None for s in summaries)
    headers = (
        "case",
        *(f"{a}{AXIS_UNITS.get(a, '')}" for a in axes),
        "samples [-]",
        "admissible fraction [-]",
        "best attitude [e1, e2, e3, n] or θ0 [deg]",
        "min |measure| of the best attitude [-]",
        "robustness_deg [deg]",
        *(CAPTURE_HEADERS if captures else ()),
    )
    rows, classes = [], []
    for k, s in enumerate(summaries):
        samples = str(s.samples) if s.done == s.samples else f"{s.done}/{s.samples}"
        name = ("html", f"{escape(s.name)} {badge(True, 'best case')}") if k == best else s.name
        rows.append(
            [
                name,
                *(_value(s.values.get(a)) for a in axes),
                samples,
                number(s.admissible_fraction, 4),
                best_attitude(s),
                number(s.best_min_abs_measure, 4),
                number(s.robustness_deg, 2),
                *(_capture_cells(s) if captures else ()),
            ]
        )
        verdict = (
            "" if s.admissible_fraction is None else ("admissible" if s.admissible_fraction > 0 else "inadmissible")
        )
        classes.append(" ".join(c for c in (verdict, "best" if k == best else "") if c))
    lead = (
        "No case is finished yet."
        if best is None
        else (
            f"Best case: {summaries[best].name}, admissible fraction {summaries[best].admissible_fraction:.4f}, "
            f"best attitude {best_attitude(summaries[best])} (min |measure| {number(summaries[best].best_min_abs_measure, 4)})."
        )
    )
    note = paragraph(
        "A row's left edge is green when some attitude is admissible, orange when none is; the best case "
        "(largest admissible fraction, then largest min |measure|) is shaded. An unfinished case shows its samples done."
        + (
            " A capture case's admissible fraction is that of its window's capture times, its best attitude and min "
            "|measure| those of its best (T, attitude)."
            if captures
            else ""
        )
    )
    return Section(
        "cases",
        "Cases",
        f'<p class="verdict">{escape(lead)}</p>'
        + note
        + table(headers, rows, caption="one row per case", row_classes=classes, key="cases-table"),
    )


def fraction_section(summaries: Sequence, axes: list[str], best: int | None) -> Section:
    from ffsr_pin.plots.campaign import admissible_by_axis_figure

    fig = admissible_by_axis_figure(summaries, axes, best=best)
    caption = "Admissible fraction of each case against each swept axis (dots), the mean over the other axes (line), the best case ringed."
    if any(s.capture is not None for s in summaries):
        caption += " A capture case's fraction is that of its window's capture times at which some attitude works."
    return Section("fraction", "Admissible fraction against each swept axis", figure(fig, caption, "figure-fraction"))


def provenance_section(row: dict, command: str) -> Section:
    facts = table(
        ("quantity", "value"),
        [
            ["campaign file", row["file"]],
            ["SHA-256 of its text", row["hash"]],
            ["attitudes per task (chunk) [-]", str(row["chunk"])],
            ["created (UTC)", row["created"]],
        ],
        caption="the campaign",
        key="campaign-facts",
    )
    versions = table(
        ("package", "version"),
        [["ffsr_pin", row["version"]]],
        caption="package versions (stored in the database by the run)",
        key="versions",
    )
    lead = f"<p>Command: <code>{escape(command)}</code></p><p>Campaign file <code>{escape(row['file'])}</code>, verbatim:</p>"
    return Section(
        "provenance",
        "How these results were made",
        lead + preformatted(row["text"], key="campaign-text") + facts + versions,
    )


def campaign_html(store, command: str) -> str:
    """The whole page of a campaign database (a :class:`~ffsr_pin.campaign.store.Store`)."""
    summaries, axes = store.summaries(), store.axes()
    names = ("file", "text", "hash", "version", "chunk", "created")
    row = dict(zip(names, store.db.execute(f"SELECT {', '.join(names)} FROM campaign").fetchone()))
    best = best_case(summaries)
    done = sum(s.admissible_fraction is not None for s in summaries)
    subtitle = [
        f"{row['file']}: {len(summaries)} cases ({done} finished) over {', '.join(axes) or 'no axis'}",
        "For each case, can the chaser capture the target, when, and what impulse does the contact pass?"
        if any(s.capture is not None for s in summaries)
        else "For each case, which fraction of the initial attitudes lets the end-effector follow the path without a dynamic singularity?",
    ]
    sections = [
        cases_section(summaries, axes, best),
        fraction_section(summaries, axes, best),
        provenance_section(row, command),
    ]
    return render_page(f"ffsr campaign: {row['file']}", sections, subtitle)
