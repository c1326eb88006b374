"""The batched engine's outcome of K integrations, one entry per sample, and how it is read off the state where a
follow ended (:func:`result_of`)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from ffsr_pin.follow.engine.rates import rotation_matrices
from ffsr_pin.follow.stop import CODES, StopReason, code
from ffsr_pin.model.batched_linalg import einsum

if TYPE_CHECKING:
    from ffsr_pin.follow.engine.integrator import BatchFollower
    from ffsr_pin.follow.engine.state import FollowState


@dataclass
class BatchResult:
    """The outcome of each of K integrations (see :class:`~ffsr_pin.follow.results.FollowResult` for the meanings).

    ``end_*`` is where each stopped; ``singular_point`` [m] (K, 3) is NaN where no DS was met.
    """

    measure: str
    margin: float
    reached: np.ndarray
    admissible: np.ndarray
    min_abs_measure: np.ndarray
    sign_changed: np.ndarray
    stop_fraction: np.ndarray
    stop_reason: list[StopReason]
    start_measure: np.ndarray
    end_joint_angles: np.ndarray
    end_quaternions: np.ndarray
    singular_point: np.ndarray
    joint_limit_violation: np.ndarray
    steps: np.ndarray
    pointing_min_deg: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    """(K, C): each pointing constraint's smallest margin [deg] along each motion (up to where it stopped)."""
    pointing_stop: list = field(default_factory=list)
    """The name of the pointing constraint that stopped each motion (stop reason ``pointing``), else None."""


def result_of(engine: BatchFollower, st: FollowState) -> BatchResult:
    """Each sample's outcome from the state where the follow ended: the stop reasons, fractions, min |measure| (0 at a
    DS of a square S, NaN at a singular start), the pointing margins (a stopping constraint's at its root, 0), the
    verdict, and where a DS was met (inertial, relative to the CM)."""
    Y, reason, min_abs, sign_changed = st.Y, st.reason, st.min_abs, st.sign_changed
    start_measure, limit, steps, pointing_min, stopped_by = (
        st.start_measure,
        st.limit,
        st.steps,
        st.pointing_min,
        st.stopped_by,
    )
    n = engine.n
    names = [CODES[k] for k in reason]
    reached = reason == code(StopReason.REACHED)
    singular = reason == code(StopReason.SINGULARITY)
    p = Y[:, 0]
    fraction = np.clip(engine._fraction(p, np.arange(p.size)), 0.0, 1.0)
    quats = Y[:, 1 + n :] / np.linalg.norm(Y[:, 1 + n :], axis=1)[:, None]
    min_abs = min_abs.copy()
    if engine.square:
        min_abs[singular] = 0.0
    start = reason == code(StopReason.SINGULAR_START)
    min_abs[start] = np.nan
    fraction = np.where(start, np.nan, fraction)
    stopped = np.flatnonzero(stopped_by >= 0)
    pointing_min = pointing_min.copy()
    pointing_min[stopped, stopped_by[stopped]] = np.minimum(
        pointing_min[stopped, stopped_by[stopped]], 0.0
    )  # the root: 0
    pointing_ok = np.all(pointing_min >= 0.0, axis=1)
    admissible = reached & ~sign_changed & (min_abs >= abs(engine.margin)) & (limit == 0.0) & pointing_ok
    point = np.full((Y.shape[0], 3), np.nan)
    if np.any(singular):
        terms = engine.bm.terms(Y[singular, 1 : 1 + n], positions=True)
        point[singular] = einsum("kij,kj->ki", rotation_matrices(quats[singular]), terms.ee)
    return BatchResult(
        measure=engine.measure_name,
        margin=engine.margin,
        reached=reached,
        admissible=admissible,
        min_abs_measure=min_abs,
        sign_changed=sign_changed,
        stop_fraction=fraction,
        stop_reason=names,
        start_measure=start_measure,
        end_joint_angles=Y[:, 1 : 1 + n].copy(),
        end_quaternions=quats,
        singular_point=point,
        joint_limit_violation=limit,
        steps=steps,
        pointing_min_deg=pointing_min,
        pointing_stop=[engine.pointing[c].name if c >= 0 else None for c in stopped_by],
    )
