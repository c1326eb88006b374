"""How exactly must the operator set the start attitude? The robustness radius δ of an admissible attitude.

δ is the largest geodesic angle such that every attitude within δ of the centre is admissible: rotation angle
on SO(3) for a spatial system, ±δ in θ0 for a planar one. It is found by bisection (k-section) over *shells*: the shell
of radius δ is the set of attitudes exp(δ u) ⊗ q_centre for ``directions`` unit vectors u spread over the
sphere (a Fibonacci lattice; the two directions ±z for a planar system). A shell passes when every one of its
attitudes is admissible. The bracket's upper end is an attitude known to fail (for instance the nearest
inadmissible sample of a scan) or the first failing shell of a doubling search; after the bisection, inner
shells at ⅓ and ⅔ of δ are checked too, so that δ does not straddle an inadmissible pocket that the
bisection's shells missed. δ is a statement about the sampled directions: the result says how many.

Each round's shells depend on the last round's verdicts. A caller with several processes can classify the next round
beside the current one: ``ahead`` is told each round's attitudes, then the round that would follow were every one of
its shells to pass, before the round's verdicts are asked for (speculative execution: the guess is right while the
radius grows towards the bracket's upper end, Example 2's first three rounds of five). The search only reads the
verdicts of the rounds it asks for, so the radius and the shells tested do not depend on the guess.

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


def sections(lo: float, hi: float) -> list[float]:
    """A k-section round: the :data:`SECTIONS` − 1 inner radii [deg] of the bracket [lo, hi]."""
    return list(np.linspace(lo, hi, SECTIONS + 1)[1:-1])


def inner_shells(lo: float) -> list[float]:
    """The radii [deg] checked once the bracket is narrow: ⅓ and ⅔ of its lower end ``lo``."""
    return [f * lo for f in (1.0 / 3.0, 2.0 / 3.0)]


def robustness_radius(
    admissible: Callable[[np.ndarray], np.ndarray],
    centre: np.ndarray,
    planar: bool,
    directions: int = DIRECTIONS,
    upper_deg: float | None = None,
    tolerance_deg: float = TOLERANCE_DEG,
    centre_admissible: bool = False,
    ahead: Callable[[np.ndarray, np.ndarray | None], None] | None = None,
) -> RobustnessRadius:
    """δ [deg] around ``centre`` (see the module doc). ``admissible`` classifies a batch of attitudes (K, 4).

    ``ahead``: called with each round's attitudes (K, 4) and those of the round that follows if all of its shells
    pass (None when none would), before ``admissible`` is asked for the round (see the module doc); it may start
    classifying them.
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

    def attitudes_of(radii: list[float]) -> np.ndarray:
        return np.concatenate([shell(centre, d, planar, directions) for d in radii])

    def passing(radii: list[float], following: list[float] | None = None) -> list[bool]:
        """Whether each shell passes; all of them classified in one batch. ``following``: the round asked next if
        every one passes (for ``ahead``)."""
        attitudes = attitudes_of(radii)
        if ahead is not None:
            ahead(attitudes, attitudes_of(following) if following else None)
        ok = np.asarray(admissible(attitudes), dtype=bool).reshape(len(radii), -1)
        tested[0] += len(radii)
        for d, row, shell_attitudes in zip(radii, ok, attitudes.reshape(len(radii), -1, 4)):
            if not row.all():
                failing[d] = shell_attitudes[np.argmin(row)]
        return [bool(row.all()) for row in ok]

    def bracketed(lo: float, hi: float) -> list[float]:
        """The round asked for with the bracket [lo, hi]: its sections, or the inner shells once it is narrow."""
        return sections(lo, hi) if hi - lo > tolerance_deg else inner_shells(lo)

    limit = 180.0 if planar else MAX_DEG
    lo, hi = 0.0, None
    if upper_deg is not None and upper_deg < limit:
        hi = float(upper_deg)
    if not centre_admissible:
        if ahead is not None:
            ahead(centre[None], attitudes_of(bracketed(lo, hi) if hi is not None else [min(START_DEG, limit)]))
        if not bool(np.asarray(admissible(centre[None]))[0]):
            return RobustnessRadius(0.0, count, 0, centre, 0.0)
    if hi is None:
        degrees = START_DEG
        while hi is None:
            degrees = min(degrees, limit)
            if passing([degrees], [min(2.0 * degrees, limit)] if degrees < limit else None)[0]:
                lo = degrees
                if degrees >= limit:
                    return RobustnessRadius(limit, count, tested[0], None, None)
                degrees *= 2.0
            else:
                hi = degrees
    while True:
        while hi - lo > tolerance_deg:  # k-section: SECTIONS − 1 shells per round, the first failing one is hi
            radii = sections(lo, hi)
            ok = passing(radii, bracketed(radii[-1], hi))
            first_fail = next((i for i, passed in enumerate(ok) if not passed), len(radii))
            lo, hi = (
                (radii[first_fail - 1] if first_fail > 0 else lo),
                (radii[first_fail] if first_fail < len(radii) else hi),
            )
        inner = inner_shells(lo)
        bad = next((d for d, passed in zip(inner, passing(inner)) if not passed), None)
        if bad is None:
            break
        lo, hi = 0.0, bad  # an inadmissible pocket inside: search below it
    outside = failing.get(hi)
    return RobustnessRadius(lo, count, tested[0], outside, hi if outside is not None else None)
