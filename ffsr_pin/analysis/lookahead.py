"""Verdicts started ahead: a pool's classifier for a search that can name its next batch before it needs it.

The robustness radius (:mod:`ffsr_pin.analysis.robustness`) asks for one round of shells after the other. Its
``ahead`` hook names each round and the round that follows if every shell passes (a guess); :class:`LookaheadVerdicts`
starts each batch it is told of on the pool at once, one batch per process, and answers the search's later request
for a batch from the classification already under way. So the guessed round runs on the second process beside the
current one, and a right guess saves the round's wait.

One process per batch, not a batch split over the processes: the engine's lockstep costs mostly its steps' numpy
calls whatever its rows, so a round of three shells (96 attitudes) takes about as long on one process as its halves
on two (Example 2's recommended start: 134 ms against 166 ms for 48 rows, CPU seconds of one process), and the other
process is left for the guess. The engine follows each attitude alone, whatever the batch (its step sizes and events
are per row), so a verdict does not depend on which batch or process classified it.
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np


class LookaheadVerdicts:
    """Admissible or not for a batch of attitudes (K, 4), from a :class:`~ffsr_pin.analysis.scan.Classifier`
    (``submit`` and ``collect``), with batches started in advance by :meth:`ahead`.

    ``rounds`` counts the batches classified (asked for or guessed), ``answered_ahead`` the requests answered from a
    batch started by :meth:`ahead` before they were made."""

    def __init__(self, classifier) -> None:
        self.classifier = classifier
        self.rounds = 0
        self.answered_ahead = 0
        self._pending: dict[bytes, Iterator] = {}

    def _start(self, quaternions: np.ndarray) -> Iterator:
        self.rounds += 1
        return self.classifier.submit(quaternions, smallest_chunk=len(quaternions))  # one process for the batch

    def ahead(self, quaternions: np.ndarray) -> None:
        """Start classifying ``quaternions`` (K, 4) now, unless that batch is already under way."""
        quaternions = np.asarray(quaternions, dtype=float).reshape(-1, 4)
        key = quaternions.tobytes()
        if key not in self._pending:
            self._pending[key] = self._start(quaternions)

    def __call__(self, quaternions: np.ndarray) -> list[bool]:
        """The verdicts of ``quaternions`` (K, 4), in order: from the batch :meth:`ahead` started for exactly these
        attitudes, else classified now."""
        quaternions = np.asarray(quaternions, dtype=float).reshape(-1, 4)
        pending = self._pending.pop(quaternions.tobytes(), None)
        if pending is None:
            pending = self._start(quaternions)
        else:
            self.answered_ahead += 1
        return [bool(s.admissible) for s in self.classifier.collect(pending)]
