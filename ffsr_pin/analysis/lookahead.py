"""Verdicts started ahead: a pool's classifier for a search that can name its next batch before it needs it.

The robustness radius (:mod:`ffsr_pin.analysis.robustness`) asks for one round of shells after the other. Its
``ahead`` hook names each round, with the round that follows if every shell passes (a guess), just before it asks
for it; :class:`LookaheadVerdicts` starts both on the pool at once, one batch per process, answers the search's
request from the classification already under way, and cancels a guess the search did not take. So the guessed round runs on the second process beside the
current one, and a right guess saves the round's wait.

One process per batch, not a batch split over the processes: the engine's lockstep costs mostly its steps' numpy
calls whatever its rows, so a round of three shells (96 attitudes) takes about as long on one process as its halves
on two (Example 2's recommended start: 134 ms against 166 ms for 48 rows, CPU seconds of one process), and the other
process is left for the guess. The engine follows each attitude alone, whatever the batch (its step sizes and events
are per row), so a verdict does not depend on which batch or process classified it.
"""

from __future__ import annotations

from concurrent.futures import Future

import numpy as np


class LookaheadVerdicts:
    """Admissible or not for a batch of attitudes (K, 4), from a :class:`~ffsr_pin.analysis.scan.Classifier`
    (``submit_whole``; without a pool, its call when asked), with batches started in advance by :meth:`ahead`.

    ``rounds`` counts the batches started, ``answered_ahead`` the rounds whose batch was already under way when the
    search named them (a right guess, or a first round started while the caller did other work)."""

    def __init__(self, classifier) -> None:
        self.classifier = classifier
        self.rounds = 0
        self.answered_ahead = 0
        self._pending: dict[bytes, Future] = {}

    def _start(self, quaternions: np.ndarray) -> None:
        key = quaternions.tobytes()
        if key not in self._pending:
            future = self.classifier.submit_whole(quaternions)
            if future is not None:
                self.rounds += 1
                self._pending[key] = future

    def ahead(self, round_: np.ndarray, following: np.ndarray | None = None) -> None:
        """The search asks for ``round_`` (K, 4) next, and for ``following`` after it if every shell of the round
        passes: start both now, each on one process, unless under way. Every other batch still pending was a guess
        the search did not take: cancelled (one already running ends unread)."""
        batches = [np.asarray(b, dtype=float).reshape(-1, 4) for b in (round_, following) if b is not None]
        keys = {b.tobytes() for b in batches}
        self._cancel(keep=keys)
        if batches[0].tobytes() in self._pending:
            self.answered_ahead += 1
        for batch in batches:
            self._start(batch)

    def _cancel(self, keep: set[bytes] | frozenset[bytes] = frozenset()) -> None:
        for other in [k for k in self._pending if k not in keep]:
            self._pending.pop(other).cancel()

    def close(self) -> None:
        """Cancel the batches still pending (guesses the search did not ask for)."""
        self._cancel()

    def __call__(self, quaternions: np.ndarray) -> list[bool]:
        """The verdicts of ``quaternions`` (K, 4), in order: from the batch :meth:`ahead` started for exactly these
        attitudes, else classified now."""
        from ffsr_pin.processes import raise_if_interrupted

        quaternions = np.asarray(quaternions, dtype=float).reshape(-1, 4)
        future = self._pending.pop(quaternions.tobytes(), None)
        if future is None:
            samples = self.classifier(quaternions, smallest_chunk=len(quaternions))
        else:
            samples = future.result()
            raise_if_interrupted()
        return [bool(s.admissible) for s in samples]
