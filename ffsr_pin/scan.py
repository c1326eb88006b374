"""Scans of initial attitudes: each sample is followed along the path and classified.

For every initial attitude (a θ0 grid for a planar system, a grid on SO(3) for a spatial one) the start
configuration comes from inverse kinematics at A on the configured branch; the path is then followed with
the fast tolerances and stopped as soon as the outcome is known (|measure| falls to |S0|).
The samples are spread over the machine's cores with the standard library's process pool.

Speed: the scan follows with :class:`ScanFollower`, a :class:`~ffsr_pin.follow.PathFollower` that evaluates
eq (8) with closed-form 3×3 algebra (cofactors instead of ``np.linalg.solve`` and ``np.cross``, whose
per-call overhead dominates these tiny matrices) and skips the momentum-drift diagnostic, which a
classification does not use. Its rates equal the core's to round-off (tests/test_scan.py).
"""

from __future__ import annotations

import os
import sys
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass

import numpy as np

from . import attitude as att
from .config import Config
from .errors import FfsrError
from .follow import FAST, FollowResult, PathFollower
from .momentum import MomentumTerms, in_plane_block

SCAN_TOLERANCES = dict(method="DOP853", rtol=1e-6, atol=1e-8)
"""Tolerances of a scan: about 8 steps along the path; the classification agrees with ACCURATE re-integration."""
SCAN_SUBSTEPS = 12
"""Points per integrator step at which |measure| is sampled for min |measure|."""

_WORKER_PROBLEM = None

# Cofactor C_ij = M[i+1, j+1] M[i+2, j+2] − M[i+1, j+2] M[i+2, j+1] (indices mod 3) of a 3×3 matrix.
_NEXT = (np.arange(3) + 1) % 3
_AFTER = (np.arange(3) + 2) % 3
_R1, _C1 = np.meshgrid(_NEXT, _NEXT, indexing="ij")
_R2, _C2 = np.meshgrid(_AFTER, _AFTER, indexing="ij")


def cofactors3(matrix: np.ndarray) -> np.ndarray:
    """The cofactor matrix C of a 3×3 matrix M: adj(M) = Cᵀ and det(M) = M[0] · C[0]."""
    return matrix[_R1, _C1] * matrix[_R2, _C2] - matrix[_R1, _C2] * matrix[_R2, _C1]


class ScanFollower(PathFollower):
    """A :class:`PathFollower` for scans: the same eq (8), with closed-form 3×3 algebra for spatial square arms."""

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.substeps = SCAN_SUBSTEPS

    def measure(self, joint_angles: np.ndarray) -> float:
        if self.measure_name == "in_plane":  # reuse the cached terms instead of recomputing them
            return float(np.linalg.det(in_plane_block(self.mm, joint_angles, self._terms(joint_angles))))
        return super().measure(joint_angles)

    def _square_spatial(self, terms: MomentumTerms) -> bool:
        return terms.D.shape == (3, 3) and terms.J12.shape == (3, 3)

    def regulariser(self, terms: MomentumTerms) -> tuple[float, np.ndarray]:
        if not self._square_spatial(terms):
            return super().regulariser(terms)
        S = self._generalized_jacobian(terms)
        C = cofactors3(S)
        return float(S[0] @ C[0]), C.T

    def _generalized_jacobian(self, terms: MomentumTerms) -> np.ndarray:
        """S = J12 − J11 D⁻¹ Dq (eq 7), with D⁻¹ = adj(D)/det(D)."""
        CD = cofactors3(terms.D)
        return terms.J12 - terms.J11 @ (CD.T @ terms.Dq) / float(terms.D[0] @ CD[0])

    def scaled_rates(self, p: float, joint_angles: np.ndarray, quaternion: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
        terms = self._terms(joint_angles)
        if not self._square_spatial(terms):
            return super().scaled_rates(p, joint_angles, quaternion)
        R0 = att.rotation_matrix(quaternion / np.linalg.norm(quaternion))
        CD = cofactors3(terms.D)
        D_inv = CD.T / float(terms.D[0] @ CD[0])
        D_inv_Dq = D_inv @ terms.Dq
        S = terms.J12 - terms.J11 @ D_inv_Dq
        CS = cofactors3(S)
        r = float(S[0] @ CS[0])
        D_inv_bh = D_inv @ (R0.T @ self.h_cm)
        r_qdot = CS.T @ (R0.T @ self._ee_velocity(p) - terms.J11 @ D_inv_bh)
        return r, r_qdot, r * D_inv_bh - D_inv_Dq @ r_qdot

    def momentum_drift(self, result: FollowResult) -> float:
        """Not evaluated in a scan (NaN); :class:`PathFollower` reports it for single runs."""
        return float("nan")


@dataclass
class ScanSample:
    """One initial attitude and its outcome. ``min_abs_measure`` is down to |S0| at most when stopped early."""

    quaternion: np.ndarray
    admissible: bool
    reached: bool
    min_abs_measure: float
    stop_fraction: float
    stop_reason: str
    joint_angles: np.ndarray | None = None
    theta0_deg: float | None = None

    def to_json(self) -> dict:
        out = {
            "admissible": self.admissible,
            "reached": self.reached,
            "min_abs_measure": self.min_abs_measure,
            "stop_fraction": self.stop_fraction,
            "stop_reason": self.stop_reason,
        }
        if self.theta0_deg is not None:
            out["theta0_deg"] = self.theta0_deg
        else:
            out["quaternion"] = [float(x) for x in self.quaternion]
        return out


@dataclass
class ScanResult:
    samples: list[ScanSample]
    measure: str
    margin: float

    @property
    def admissible_fraction(self) -> float:
        return float(np.mean([s.admissible for s in self.samples])) if self.samples else 0.0

    def to_json(self) -> dict:
        return {
            "measure": self.measure,
            "margin": self.margin,
            "samples": len(self.samples),
            "admissible_fraction": self.admissible_fraction,
            "results": [s.to_json() for s in self.samples],
        }


def theta0_grid(samples: int) -> np.ndarray:
    """θ0 [deg] evenly spaced over [0°, 360°)."""
    return np.arange(samples) * 360.0 / samples


def classify(problem, quaternion: np.ndarray, stop_at_margin: bool = True) -> ScanSample:
    """Inverse kinematics at A on the configured branch, follow, classify."""
    theta0 = float(np.degrees(att.planar_angle(quaternion))) if problem.robot.planar else None
    try:
        joint_angles = problem.start_joint_angles(quaternion)
        result = problem.follower.follow(joint_angles, quaternion, stop_at_margin=stop_at_margin)
    except FfsrError as error:  # no branch at A, singular start: this attitude cannot be used
        reason = type(error).__name__
        return ScanSample(quaternion, False, False, 0.0, 0.0, reason, None, theta0)
    return ScanSample(
        quaternion=quaternion,
        admissible=result.admissible,
        reached=result.reached,
        min_abs_measure=result.min_abs_measure,
        stop_fraction=result.stop_fraction,
        stop_reason=result.stop_reason,
        joint_angles=result.start.joint_angles,
        theta0_deg=theta0,
    )


def _init_worker(config: Config) -> None:
    global _WORKER_PROBLEM
    _WORKER_PROBLEM = scan_problem(config)


def scan_problem(config: Config):
    """The problem of a configuration, following with :class:`ScanFollower` and ``SCAN_TOLERANCES``."""
    from .problem import Problem

    problem = Problem.from_config(config, tolerances=FAST)
    f = problem.follower
    problem.follower = ScanFollower(f.robot, f.path, f.measure_name, f.margin, f.h_cm, SCAN_TOLERANCES)
    return problem


def _classify_in_worker(quaternion: np.ndarray) -> ScanSample:
    return classify(_WORKER_PROBLEM, quaternion)


def scan_attitudes(
    config: Config,
    quaternions: np.ndarray,
    workers: int = 0,
    progress: bool = True,
    chunksize: int = 16,
) -> ScanResult:
    """Classify every initial attitude in ``quaternions`` (K×4); ``workers`` = 0 uses every core."""
    workers = workers or os.cpu_count() or 1
    quaternions = np.asarray(quaternions, dtype=float)
    bar = _progress(len(quaternions), progress)
    samples: list[ScanSample] = []
    if workers == 1:
        _init_worker(config)
        for quaternion in quaternions:
            samples.append(_classify_in_worker(quaternion))
            bar.update(1)
    else:
        with ProcessPoolExecutor(max_workers=workers, initializer=_init_worker, initargs=(config,)) as pool:
            for sample in pool.map(_classify_in_worker, quaternions, chunksize=chunksize):
                samples.append(sample)
                bar.update(1)
    bar.close()
    return ScanResult(samples=samples, measure=config.singularity.measure, margin=config.singularity.margin)


def scan_theta0(config: Config, samples: int, workers: int = 0, progress: bool = True) -> ScanResult:
    """Planar scan: θ0 evenly spaced over [0°, 360°)."""
    quaternions = np.array([att.planar_quaternion(np.radians(t)) for t in theta0_grid(samples)])
    return scan_attitudes(config, quaternions, workers, progress)


def _progress(total: int, enabled: bool):
    from tqdm import tqdm

    return tqdm(total=total, desc="scan", unit="attitude", file=sys.stderr, disable=not enabled, leave=False)
