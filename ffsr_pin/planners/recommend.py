"""The recommended initial base angle of a planar robot, and how exactly it must be set.

The recommendation is the middle of the widest admissible θ0 interval at A; its robustness radius ±δ [deg]
(:mod:`ffsr_pin.analysis.robustness`, classified by the batched engine) says how far the base may turn from it before
the motion meets the margin S0, a dynamic singularity or a pointing limit (whose smallest margins along the
recommended motion it also gives).
"""

from __future__ import annotations

import numpy as np


def planar_recommendation(problem, admissible_deg: list[list[float]]) -> dict | None:
    """``{"theta0_deg", "half_width_deg", "robustness_deg", ...}`` for the widest of ``admissible_deg`` ([from,
    to] in degrees, counter-clockwise), or None when no θ0 is admissible. The radius is a bisection's lower
    bound (to ``robustness_tolerance_deg``) and the half-width the plan's exact one: they differ by less."""
    if not admissible_deg:
        return None
    from ffsr_pin.analysis.classify import classify_chunk, scan_problem
    from ffsr_pin.analysis.robustness import TOLERANCE_DEG, robustness_radius
    from ffsr_pin.model.attitude import planar_quaternion

    lo, hi = max(admissible_deg, key=lambda ab: (ab[1] - ab[0]) % 360.0 or 360.0)
    width = (hi - lo) % 360.0 or 360.0
    theta0 = float((lo + width / 2.0) % 360.0)
    fast = scan_problem(problem)
    radius = robustness_radius(
        lambda q: [s.admissible for s in classify_chunk(fast, q)], planar_quaternion(np.radians(theta0)), planar=True
    )
    out = {
        "theta0_deg": theta0,
        "half_width_deg": width / 2.0,
        **radius.to_json(),
        "robustness_tolerance_deg": TOLERANCE_DEG,
    }
    if problem.follower.pointing:  # the cones' smallest margins along the recommended motion (accurate tolerances)
        run = problem.follow_from_attitude(planar_quaternion(np.radians(theta0)))
        out["pointing"] = [p.to_json() for p in run.pointing]
    return out
