"""Matplotlib figures (Agg backend, no display needed). Shared helpers only; one module per topic."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.colors import LinearSegmentedColormap
from matplotlib.figure import Figure

ADMISSIBLE_COLOR = "#1b9e77"
"""Admissible starts and motions, in every figure and page (with INADMISSIBLE_COLOR a colour-blind-safe pair)."""
INADMISSIBLE_COLOR = "#d95f02"
"""Inadmissible starts, motions that meet the margin or a dynamic singularity."""
ADMISSIBLE_CMAP = LinearSegmentedColormap.from_list("ffsr_admissible", ["#a6dcc9", ADMISSIBLE_COLOR, "#063d2d"])
"""Admissible samples shaded by a value (light: close to the margin, dark: far from it)."""


def plain(text: object) -> str:
    """User text (a joint, case, path or file name) for a figure, drawn as written: matplotlib reads text
    between two ``$`` as mathtext, and ``$\\nosuchcmd$`` in a name made the figure fail when it was saved. Control
    and bidi characters and the bytes of a file name that is not UTF-8 are written as escapes, as the tables do
    (:func:`ffsr_pin.quoting.printable`, line by line: a lone surrogate made matplotlib's text fail)."""
    from ffsr_pin.quoting import printable

    return "\n".join(printable(line) for line in str(text).split("\n")).replace("$", r"\$")


def legend_below(ax, columns: int = 4) -> None:
    """The legend under the axes, outside the data: a legend inside covered the curve's ends (0° and 360° of a
    θ0 scan) and the report's recommended-θ0 line, wherever ``loc`` put it. Entries with one label appear once."""
    handles, labels = ax.get_legend_handles_labels()
    unique = dict(zip(labels, handles))
    ax.legend(
        unique.values(),
        unique.keys(),
        loc="upper center",
        bbox_to_anchor=(0.5, -0.16),
        ncol=min(columns, len(unique)),
        fontsize=8,
        frameon=False,
    )


def new_figure(rows: int = 1, cols: int = 1, size: tuple[float, float] = (6.4, 4.8), **subplot_kw):
    """A figure on the Agg canvas (no pyplot state) and its axes (an array when rows·cols > 1)."""
    figure = Figure(figsize=size, layout="constrained")
    axes = figure.subplots(rows, cols, squeeze=True, subplot_kw=subplot_kw or None)
    return figure, axes


def save(figure: Figure, path: str | Path | None, dpi: int = 120) -> Path | Figure:
    """Write ``figure`` as PNG to ``path`` (folders created) and return the path; with no path, return the figure."""
    if path is None:
        return figure
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, dpi=dpi)
    return path


def break_wraps(values: np.ndarray, period: float = 2 * np.pi) -> np.ndarray:
    """Angles wrapped to (−π, π] with NaN inserted where they jump by a period, so a line plot does not
    draw across the plot. Works on an (n,) array or on the columns of (n, k)."""
    values = np.asarray(values, dtype=float)
    wrapped = np.mod(values + period / 2, period) - period / 2
    jumps = np.abs(np.diff(wrapped, axis=0)) > period / 2
    jump_rows = np.flatnonzero(jumps.any(axis=1) if wrapped.ndim > 1 else jumps) + 1
    return np.insert(wrapped, jump_rows, np.nan, axis=0)
