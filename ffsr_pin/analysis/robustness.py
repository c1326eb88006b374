"""How exactly must the operator set the start attitude? The robustness radius δ of an admissible attitude.

δ is the largest geodesic angle such that every attitude within δ of the centre is admissible: rotation angle
on SO(3) for a spatial system, ±δ in θ0 for a planar one. It is found by bisection (k-section) over *shells*: the shell
of radius δ is the set of attitudes exp(δ u) ⊗ q_centre for ``directions`` unit vectors u spread over the
sphere (a Fibonacci lattice; the two directions ±z for a planar system). A shell passes when every one of its
attitudes is admissible. The bracket's upper end is an attitude known to fail (for instance the nearest
inadmissible sample of a scan) or the first failing shell of a doubling search; after the bisection, inner
shells at ⅓ and ⅔ of δ are checked too, so that δ does not straddle an inadmissible pocket that the
bisection's shells missed. δ is a statement about the sampled directions: the result says how many.

So δ is *sampled*, not certified: every attitude tested within it (``directions`` on each of ``shells`` shells) is
admissible, and an inadmissible pocket narrower than the directions' spacing or between two tested shells could lie
inside it. Every JSON that gives ``robustness_deg`` says so in ``robustness_method`` (:func:`method_json`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ffsr_pin.model import attitude as att

DIRECTIONS = 32
"""Directions per shell (spatial)."""
TOLERANCE_DEG = 0.25
"""Bisection stops when the bracket is this narrow [deg]."""
START_DEG = 2.0
"""First shell of the doubling search when no failing attitude is known [deg]."""
MAX_DEG = 180.0
SECTIONS = 4
"""The bracket is cut into this many parts per round: its 3 inner shells are classified in one batch, which
keeps both cores busy and needs half the rounds of a bisection."""


@dataclass
class RobustnessRadius:
    """δ [deg], the number of directions per shell and of shells tested, and a failing attitude just outside."""

    degrees: float
    directions: int
    shells: int
    outside: np.ndarray | None
    outside_deg: float | None

    def to_json(self) -> dict:
        return {
            "robustness_deg": self.degrees,
            "robustness_directions": self.directions,
            "robustness_shells": self.shells,
            "robustness_outside_deg": self.outside_deg,
            "robustness_method": method_json(self.directions, self.shells),
        }


def method_json(directions: int, shells: int | None) -> dict:
    """What ``robustness_deg`` is, for the JSON beside it: sampled (``certified`` false), over ``directions`` per shell
    and ``shells`` shells (None: not recorded)."""
    return {
        "certified": False,
        "directions": directions,
        "shells": shells,
        "statement": (
            f"sampled: every attitude tested within robustness_deg ({directions} directions on each of "
            f"{'the' if shells is None else shells} shells tested, by bisection) is admissible; attitudes between "
            "them are not checked, so this is not a guarantee"
        ),
    }


def sphere_directions(count: int) -> np.ndarray:
    """``count`` unit vectors (count, 3) spread evenly over the sphere (a Fibonacci lattice)."""
    i = np.arange(count) + 0.5
    z = 1.0 - 2.0 * i / count
    phi = np.pi * (1.0 + 5.0**0.5) * i
    rho = np.sqrt(1.0 - z * z)
    return np.column_stack([rho * np.cos(phi), rho * np.sin(phi), z])


def rotate(centre: np.ndarray, vectors: np.ndarray) -> np.ndarray:
    """exp(v) ⊗ q_centre for each rotation vector v (K, 3) [rad]: attitudes at angle |v| from the centre."""
    angle = np.linalg.norm(vectors, axis=1)
    axis = vectors / np.maximum(angle, 1e-300)[:, None]
    e, n = np.sin(angle / 2)[:, None] * axis, np.cos(angle / 2)
    c_e, c_n = centre[:3], centre[3]
    out = np.empty((vectors.shape[0], 4))
    out[:, :3] = n[:, None] * c_e + c_n * e + np.cross(e, c_e)
    out[:, 3] = n * c_n - e @ c_e
    return out / np.linalg.norm(out, axis=1)[:, None]


def shell(centre: np.ndarray, degrees: float, planar: bool, directions: int = DIRECTIONS) -> np.ndarray:
    """The attitudes (D, 4) at ``degrees`` from ``centre``: ±δ in θ0 (planar) or ``directions`` on SO(3)."""
    units = np.array([[0.0, 0.0, 1.0], [0.0, 0.0, -1.0]]) if planar else sphere_directions(directions)
    return rotate(att.normalised(np.asarray(centre, dtype=float)), np.radians(degrees) * units)


def robustness_radius(
    admissible: Callable[[np.ndarray], np.ndarray],
    centre: np.ndarray,
    planar: bool,
    directions: int = DIRECTIONS,
    upper_deg: float | None = None,
    tolerance_deg: float = TOLERANCE_DEG,
    centre_admissible: bool = False,
) -> RobustnessRadius:
    """δ [deg] around ``centre`` (see the module doc). ``admissible`` classifies a batch of attitudes (K, 4).

    ``upper_deg``: the distance of an attitude known to be inadmissible (a bracket end), if any.
    ``centre_admissible``: the centre is known admissible, so it is not classified again: a scan's or a
    campaign case's best sample (classified by the same engine), or the plan's recommended start (followed
    with the accurate tolerances). In that last case the engine could disagree on the centre, which a check
    would have turned into δ = 0; only when its min |S| is within the engine's error of the margin, and then
    δ is what the shells give.
    """
    centre = att.normalised(np.asarray(centre, dtype=float))
    count = 2 if planar else directions
    tested = [0]
    failing: dict[float, np.ndarray] = {}

    def passing(radii: list[float]) -> list[bool]:
        """Whether each shell passes; all of them classified in one batch (so over every core at once)."""
        attitudes = np.concatenate([shell(centre, d, planar, directions) for d in radii])
        ok = np.asarray(admissible(attitudes), dtype=bool).reshape(len(radii), -1)
        tested[0] += len(radii)
        for d, row, shell_attitudes in zip(radii, ok, attitudes.reshape(len(radii), -1, 4)):
            if not row.all():
                failing[d] = shell_attitudes[np.argmin(row)]
        return [bool(row.all()) for row in ok]

    if not centre_admissible and not bool(np.asarray(admissible(centre[None]))[0]):
        return RobustnessRadius(0.0, count, 0, centre, 0.0)
    limit = 180.0 if planar else MAX_DEG
    lo, hi = 0.0, None
    if upper_deg is not None and upper_deg < limit:
        hi = float(upper_deg)
    else:
        degrees = START_DEG
        while hi is None:
            degrees = min(degrees, limit)
            if passing([degrees])[0]:
                lo = degrees
                if degrees >= limit:
                    return RobustnessRadius(limit, count, tested[0], None, None)
                degrees *= 2.0
            else:
                hi = degrees
    while True:
        while hi - lo > tolerance_deg:  # k-section: SECTIONS − 1 shells per round, the first failing one is hi
            radii = list(np.linspace(lo, hi, SECTIONS + 1)[1:-1])
            ok = passing(radii)
            first_fail = next((i for i, passed in enumerate(ok) if not passed), len(radii))
            lo, hi = (
                (radii[first_fail - 1] if first_fail > 0 else lo),
                (radii[first_fail] if first_fail < len(radii) else hi),
            )
        inner = [f * lo for f in (1.0 / 3.0, 2.0 / 3.0)]
        bad = next((d for d, passed in zip(inner, passing(inner)) if not passed), None)
        if bad is None:
            break
        lo, hi = 0.0, bad  # an inadmissible pocket inside: search below it
    outside = failing.get(hi)
    return RobustnessRadius(lo, count, tested[0], outside, hi if outside is not None else None)
