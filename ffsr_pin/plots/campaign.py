"""A campaign's figure: the admissible fraction of each case against each swept axis."""

from __future__ import annotations

import json

import numpy as np

from ffsr_pin.plots import ADMISSIBLE_COLOR, new_figure, plain


def _label(value) -> str:
    """An axis value (a path's name, a robot's file, a number) as a tick label, drawn as written."""
    if isinstance(value, dict):
        return plain(value.get("name", json.dumps(value, sort_keys=True)[:24]))
    if isinstance(value, list):
        return plain("[" + ", ".join(f"{v:g}" if isinstance(v, (int, float)) else str(v) for v in value) + "]")
    return f"{value:g}" if isinstance(value, (int, float)) and not isinstance(value, bool) else plain(value)


def admissible_by_axis_figure(summaries, axes: list[str], best: int | None = None):
    """One panel per swept axis: every case's admissible fraction (dots) and their mean per axis value (line).

    ``summaries``: :class:`~ffsr_pin.campaign.summary.CaseSummary` rows; unfinished cases are left out.
    ``best``: the index in ``summaries`` of a case to ring in every panel.
    """
    axes = axes or ["case"]
    figure, panels = new_figure(1, len(axes), size=(4.2 * len(axes), 3.8))
    panels = np.atleast_1d(panels)
    finished = [s for s in summaries if s.admissible_fraction is not None]
    for panel, axis in zip(panels, axes):
        labels: list[str] = []
        for s in finished:
            label = _label(s.values.get(axis)) if axis != "case" else plain(s.name)
            if label not in labels:
                labels.append(label)
        numeric = axis in ("singularity.margin", "samples") and all(
            isinstance(s.values.get(axis), (int, float)) for s in finished
        )
        position = (
            (lambda s: float(s.values[axis]))
            if numeric
            else (lambda s: labels.index(_label(s.values.get(axis)) if axis != "case" else plain(s.name)))
        )
        x = np.array([position(s) for s in finished], dtype=float)
        y = np.array([s.admissible_fraction for s in finished], dtype=float)
        panel.plot(x, y, "o", color=ADMISSIBLE_COLOR, alpha=0.65, label="a case")
        keys = np.unique(x)
        panel.plot(
            keys, [y[x == k].mean() for k in keys], "-", color="#1d1d1f", lw=1.5, label="mean over the other axes"
        )
        if best is not None and summaries[best].admissible_fraction is not None:
            panel.plot(
                [position(summaries[best])],
                [summaries[best].admissible_fraction],
                "o",
                ms=14,
                mfc="none",
                mec="#1d1d1f",
                mew=2,
                label="best case",
            )
        if not numeric:
            panel.set_xticks(range(len(labels)), labels, rotation=30, ha="right", fontsize=8)
        panel.set(xlabel=axis, ylabel="admissible fraction", ylim=(-0.03, 1.03))
        panel.grid(alpha=0.3)
    panels[0].legend(fontsize=8, loc="best")
    return figure
