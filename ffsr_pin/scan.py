"""Scans of initial attitudes: each sample is followed along the path and classified.

For every initial attitude (a θ0 grid for a planar system, a grid on SO(3) for a spatial one) the start
configuration comes from inverse kinematics at A on the configured branch; the path is then followed with
the fast tolerances and stopped as soon as the outcome is known (|measure| falls to |S0|).
The samples are spread over the machine's cores with the standard library's process pool.

Speed: the scan's follower uses looser tolerances (``SCAN_TOLERANCES``), samples |measure| densely within
each step, and skips the momentum-drift diagnostic, which a classification does not use.
"""

from __future__ import annotations

import os
import sys
import warnings
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from functools import partial

import numpy as np

from . import attitude as att
from .config import Config
from .errors import FfsrError, InputValueError
from .processes import die_with_parent, pool_size, raise_if_interrupted, terminate_pool

SCAN_TOLERANCES = dict(method="DOP853", rtol=1e-6, atol=1e-8)
"""Tolerances of a scan: about 8 steps along the path; the classification agrees with ACCURATE re-integration."""
SCAN_SUBSTEPS = 12
"""Points per integrator step at which |measure| is sampled for min |measure|."""

_WORKER_PROBLEM = None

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
        reason = error.reason
        return ScanSample(quaternion, False, False, np.nan, np.nan, reason, None, theta0)  # nothing followed: null in JSON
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


def _init_worker(config: Config, parent_pid: int | None = None) -> None:
    global _WORKER_PROBLEM
    if parent_pid is not None:  # a pool worker: it dies with the scan (also on SIGKILL); Ctrl-C is the parent's
        die_with_parent(parent_pid, ignore_interrupt=True)
        warnings.simplefilter("ignore", UserWarning)  # the parent loaded the same robot and said it once
    _WORKER_PROBLEM = scan_problem(config)


def scan_problem(config: Config, urdf_text: str | None = None):
    """The problem of a configuration, following with ``SCAN_TOLERANCES`` and no momentum diagnostic.

    ``urdf_text``: the robot's URDF text, to build it from instead of the configuration's files.
    """
    from .problem import Problem

    return Problem.from_config(
        config, tolerances=SCAN_TOLERANCES, urdf_text=urdf_text, substeps=SCAN_SUBSTEPS, diagnostics=False
    )


def _classify_in_worker(quaternion: np.ndarray, stop_at_margin: bool = True) -> ScanSample:
    return classify(_WORKER_PROBLEM, quaternion, stop_at_margin)


def scan_attitudes(
    config: Config,
    quaternions: np.ndarray,
    workers: int = 0,
    progress: bool = True,
    chunksize: int = 16,
    stop_at_margin: bool = True,
) -> ScanResult:
    """Classify every initial attitude in ``quaternions`` (K×4); ``workers`` = 0 uses every core.

    With ``stop_at_margin=False`` every run goes on to B (or to its DS), so min |measure| is the whole path's.
    """
    workers = pool_size(workers)
    quaternions = np.asarray(quaternions, dtype=float)
    bar = _progress(len(quaternions), progress)
    samples: list[ScanSample] = []
    classify_one = partial(_classify_in_worker, stop_at_margin=stop_at_margin)
    if workers == 1:
        _init_worker(config)
        for quaternion in quaternions:
            samples.append(classify_one(quaternion))
            bar.update(1)
    else:
        pool = ProcessPoolExecutor(max_workers=workers, initializer=_init_worker, initargs=(config, os.getpid()))
        try:
            for sample in pool.map(classify_one, quaternions, chunksize=chunksize):
                samples.append(sample)
                bar.update(1)
                raise_if_interrupted()
        except BaseException:  # an error, Ctrl-C or SIGTERM: stop the workers now, not after the queued work
            terminate_pool(pool)
            raise
        pool.shutdown()
    bar.close()
    return ScanResult(samples=samples, measure=config.singularity.measure, margin=config.singularity.margin)


def scan_theta0(config: Config, samples: int, workers: int = 0, progress: bool = True, stop_at_margin: bool = True) -> ScanResult:
    """Planar scan: θ0 evenly spaced over [0°, 360°)."""
    quaternions = np.array([att.planar_quaternion(np.radians(t)) for t in theta0_grid(samples)])
    return scan_attitudes(config, quaternions, workers, progress, stop_at_margin=stop_at_margin)


def scan_grid(config: Config, samples: int, workers: int = 0, progress: bool = True, planar: bool = True) -> ScanResult:
    """``ffsr scan``'s grid: ``samples`` θ0 over [0°, 360°) for a planar system, an SO(3) grid for a spatial one."""
    if samples < 1:
        raise InputValueError(f"a scan needs a positive number of samples, got {samples}", option="samples")
    if planar:
        return scan_theta0(config, samples, workers, progress)
    from .so3 import so3_grid

    return scan_attitudes(config, so3_grid(samples), workers, progress)


def _progress(total: int, enabled: bool):
    from tqdm import tqdm

    return tqdm(total=total, desc="scan", unit="attitude", file=sys.stderr, disable=not enabled, leave=False)
