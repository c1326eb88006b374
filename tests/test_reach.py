"""The reach check of a curved path (ffsr_pin.model.reach): a point outside is refused, a curve well inside passes
silently, and a curve that runs along the reach's shell closer than the check can settle is said so, not passed as
proven inside."""

from __future__ import annotations

import warnings

import pytest

from ffsr_pin.errors import OutOfReachError
from ffsr_pin.model.reach import Reach, check_path_in_reach
from ffsr_pin.paths.arc import Arc

REACH = Reach(0.5, 2.0)
NAMES = ["path.points[0]", "path.points[1]", "path.points[2]"]


def half_circle(radius: float) -> Arc:
    """A half circle about the CM (every point at ``radius`` [m] from it)."""
    return Arc([[radius, 0.0, 0.0], [0.0, radius, 0.0], [-radius, 0.0, 0.0]])


def test_a_curve_well_inside_passes_silently():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_path_in_reach(half_circle(1.5), REACH, NAMES)


def test_a_curve_beyond_the_reach_is_refused_between_its_points():
    bulging = Arc([[1.9, 0.0, 0.0], [0.0, 2.1, 0.0], [-1.9, 0.0, 0.0]])  # its points inside but path.points[1]
    with pytest.raises(OutOfReachError, match="path.points"):
        check_path_in_reach(bulging, REACH, NAMES)
    # its points 1.67-1.72 m from the CM, the arc between them (about (0.3, 0) m, radius 1.8 m) out to 2.1 m
    outside_between = Arc([[-0.6, -1.558846, 0.0], [-0.315636, 1.691447, 0.0], [-0.6, 1.558846, 0.0]])
    with pytest.raises(OutOfReachError, match="leaves the arm's reach between"):
        check_path_in_reach(outside_between, REACH, NAMES)


def test_a_curve_along_the_shell_closer_than_the_check_settles_is_said_so():
    """1e-7 m inside the outer radius: inside at every point, but its intervals' bound (half their arc length)
    settles only intervals narrower than about 2e-7 of the path, millions of them, beyond what a round refines."""
    along = half_circle(REACH.outer - 1e-7)
    with pytest.warns(UserWarning, match="closer than its check can settle"):
        check_path_in_reach(along, REACH, NAMES)
    with pytest.raises(OutOfReachError, match="closer than its check can settle"):  # for a check against a larger reach
        check_path_in_reach(along, REACH, NAMES, unsettled_warns=False)
