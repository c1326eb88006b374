"""One row of a campaign's final table: a case, its progress and, once it is finished, its admissible fraction,
best attitude and robustness radius δ [deg] (a capture case: its window's fraction of admissible capture times,
and ``capture``, the best capture time, min |measure|, impulse and verdict), as :meth:`ffsr_pin.campaign.store.Store.summaries` reads them from the
``cases``, ``samples`` and ``summary`` tables, and as ``ffsr campaign`` reports them (JSON, table and plot)."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass
class CaseSummary:
    """One row of the final table."""

    case_id: int
    name: str
    values: dict
    samples: int
    done: int
    chunks: int
    chunks_done: int
    admissible_fraction: float | None
    best_quaternion: list[float] | None
    best_theta0_deg: float | None
    best_min_abs_measure: float | None
    robustness_deg: float | None
    capture: dict | None = None
    """A capture case's outcome (:data:`~ffsr_pin.campaign.captures.CAPTURE_COLUMNS`; empty while it is not run),
    or None for a scan's case."""

    @property
    def robustness_note(self) -> str | None:
        """Why ``robustness_deg`` is missing (None when it is there)."""
        if self.robustness_deg is not None:
            return None
        if self.capture is not None:
            return "a capture case has none"
        if self.admissible_fraction is None:
            return "case unfinished"
        return "none admissible" if self.best_quaternion is None else "not computed"

    def to_json(self) -> dict:
        row = {
            "case": self.case_id,
            "name": self.name,
            "values": self.values,
            "samples": self.samples,
            "samples_done": self.done,
            "chunks": self.chunks,
            "chunks_done": self.chunks_done,
            "finished": self.admissible_fraction is not None,
            "admissible_fraction": self.admissible_fraction,
            "best_quaternion": self.best_quaternion,
            "best_theta0_deg": self.best_theta0_deg,
            "best_min_abs_measure": self.best_min_abs_measure,
            "robustness_deg": self.robustness_deg,
            "robustness_method": self.robustness_method,
            "robustness_note": self.robustness_note,
        }
        if self.capture is not None:  # a capture case's outcome (None while it is not run)
            row["capture"] = self.capture or None
        return row

    @property
    def robustness_method(self) -> dict | None:
        """What ``robustness_deg`` is (:func:`~ffsr_pin.analysis.robustness.method_json`: sampled; the database keeps
        no count of shells), or None when it is missing."""
        from ffsr_pin.analysis.robustness import DIRECTIONS, method_json

        if self.robustness_deg is None:
            return None
        return method_json(2 if self.best_theta0_deg is not None else DIRECTIONS, None)
