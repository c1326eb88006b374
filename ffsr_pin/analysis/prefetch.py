"""Verdicts asked for in advance: a batch classifier for searches whose rounds depend on the last round's verdicts.

The robustness radius (:mod:`ffsr_pin.analysis.robustness`) is such a search. A caller that can predict the verdicts
(a plan from its admissible intervals, a scan from its nearest samples) runs the search once on the prediction,
classifies every attitude that run asked about in one engine batch, and then runs the real search on the kept
verdicts (:class:`PrefetchedVerdicts`).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ffsr_pin.model.attitude import planar_angle


def inside(theta0_deg: float, intervals: list[list[float]]) -> bool:
    """Whether θ0 [deg] lies in one of ``intervals`` ([from, to], counter-clockwise, ends included)."""
    return any((theta0_deg - lo) % 360.0 <= ((hi - lo) % 360.0 or 360.0) for lo, hi in intervals)


class PrefetchedVerdicts:
    """A batch classifier (attitudes (K, 4) → K verdicts) whose verdicts can be asked for in advance, all in one batch.

    The robustness radius is a k-section: each round's shells depend on the verdicts of the last, so each round is one
    call of the engine, mostly the per-step cost of its lockstep, whatever the batch's size (13 calls for Example 1's
    recommendation). The plan already knows the admissible intervals, so :meth:`prefetch` runs the search once
    with the verdicts the intervals predict, classifies every attitude that run asked about in one batch, and keeps
    the verdicts. The search then runs on this classifier: an attitude it asks about again gets the engine's verdict
    kept for it, any other is classified then. The engine follows each sample with its own step size and events, so a
    verdict does not depend on the batch it was classified in: the radius and the shells tested are the search's
    own, whatever the prediction; a wrong one only costs the calls it did not save (``calls`` counts them).
    """

    def __init__(self, classify: Callable[[np.ndarray], list[bool]]) -> None:
        self.classify = classify
        self.calls = 0
        self._verdicts: dict[bytes, bool] = {}

    def prefetch(self, search: Callable[[Callable[[np.ndarray], list[bool]]], object], admissible_deg) -> None:
        """Run ``search`` with the verdicts ``admissible_deg`` predicts (planar θ0 intervals), then classify every
        attitude it asked about, in one call."""
        self.prefetch_predicted(
            search, lambda quaternions: [inside(np.degrees(planar_angle(q)), admissible_deg) for q in quaternions]
        )

    def prefetch_predicted(
        self,
        search: Callable[[Callable[[np.ndarray], list[bool]]], object],
        predict: Callable[[np.ndarray], list[bool]],
    ) -> None:
        """Run ``search`` with the verdicts ``predict`` gives (attitudes (K, 4) → K guesses), then classify every
        attitude it asked about, in one call."""
        asked: list[np.ndarray] = []

        def predicted(quaternions: np.ndarray) -> list[bool]:
            asked.append(np.asarray(quaternions, dtype=float).reshape(-1, 4))
            return list(predict(asked[-1]))

        search(predicted)
        if asked:
            self(np.concatenate(asked))

    def __call__(self, quaternions: np.ndarray) -> list[bool]:
        quaternions = np.asarray(quaternions, dtype=float).reshape(-1, 4)
        keys = [q.tobytes() for q in quaternions]
        missing = [k for k, key in enumerate(keys) if key not in self._verdicts]
        if missing:
            self.calls += 1
            for k, verdict in zip(missing, self.classify(quaternions[missing])):
                self._verdicts[keys[k]] = bool(verdict)
        return [self._verdicts[key] for key in keys]
