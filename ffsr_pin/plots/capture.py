"""The figure of ``ffsr capture``: the window against the capture time T, and the timeline.

(a) each T's min |measure| along the approach of its best attitude (filled where T is admissible), with the margin;
(b) that approach's peak base rate [deg/s]; (c) the joint angles, (d) the joint rates and (e) the joint torques of
the whole timeline (reorientation, approach, braking) against time, the capture marked.

Self-contained: it selects matplotlib's Agg backend.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def _window_panels(axes, payload: dict) -> None:
    rows = payload["window"]
    T = np.array([r["T"] for r in rows])
    ok = np.array([r["admissible"] for r in rows], dtype=bool)
    measure = np.array([np.nan if r["min_abs_measure"] is None else r["min_abs_measure"] for r in rows])
    rate = np.array([np.nan if r["base_rate"] is None else r["base_rate"] for r in rows])
    for ax, values, label in ((axes[0], measure, "min |measure|"), (axes[1], rate, "peak base rate [deg/s]")):
        ax.plot(T, values, "-", color="0.6", lw=1)
        ax.plot(T[ok], values[ok], "o", color="tab:green", ms=4, label="admissible")
        ax.plot(T[~ok], values[~ok], "x", color="tab:red", ms=5, label="not admissible")
        if payload["capture_time"] is not None:
            ax.axvline(payload["capture_time"], color="k", ls=":", lw=1, label="chosen T")
        ax.set_ylabel(label)
        ax.legend(loc="best", fontsize=8)
    axes[0].axhline(abs(payload["margin"]), color="tab:orange", ls="--", lw=1, label="margin")
    axes[0].set_title(f"(a) the window: best attitude per capture time (objective {payload['objective']})")
    axes[1].set_title("(b) its approach's peak base angular rate")
    axes[1].set_xlabel("capture time T [s]")


def _timeline_panels(axes, timeline, payload: dict) -> None:
    t = timeline.times
    for ax, values, label in (
        (axes[0], timeline.q, "joint angle [rad]"),
        (axes[1], timeline.qdot, "joint rate [rad/s]"),
        (axes[2], timeline.tau, "joint torque [N m]"),
    ):
        for i in range(values.shape[1]):
            ax.plot(t, values[:, i], label=f"q{i + 1}" if ax is axes[0] else None)
        ax.axvline(payload["grasp_time"], color="k", ls=":", lw=1)
        ax.set_ylabel(label)
    axes[0].legend(loc="best", fontsize=8, ncol=4)
    after = "braking, berthing" if payload.get("berth") else "braking"
    axes[0].set_title(f"(c–e) the timeline: approach, grasp at t = {payload['grasp_time']:.4g} s (dotted), {after}")
    axes[2].set_xlabel("time [s] (the target's clock)")


def capture_figure(payload: dict, timeline, title: str = "") -> plt.Figure:
    """The window (``payload``, the JSON of ``ffsr capture``) and the ``timeline`` (None when nothing works)."""
    rows = 5 if timeline is not None else 2
    figure, axes = plt.subplots(rows, 1, figsize=(7.5, 2.3 * rows + 0.6))
    _window_panels(axes[:2], payload)
    if timeline is not None:
        _timeline_panels(axes[2:], timeline, payload)
    if title:
        figure.suptitle(title)
    figure.tight_layout()
    return figure
