"""The ranges of the numbers a user gives at run time, checked in one place for the CLI and the Python API.

A command-line flag (``ffsr scan``'s samples) and the API's argument (``study.scan(samples=100)``) are the same
input: each is checked here, so that both refuse the same values with the same reason. The CLI's argparse
types (:func:`ffsr_pin.cli.integer_in`, :func:`ffsr_pin.cli.finite_float`) parse the text and call
:meth:`Bounds.check`; the API calls it on the Python value. Standard library only (the CLI imports it before
numpy loads).
"""

from __future__ import annotations

import math
import numbers
import os
from dataclasses import dataclass

from ffsr_pin.errors import InputValueError
from ffsr_pin.quoting import quoted, shortened


@dataclass(frozen=True)
class Bounds:
    """A finite number (``integer``: an integer) from ``low`` to ``high`` (None: unbounded above); ``what`` it is.

    ``above``: ``low`` itself is refused (a quantity that must be > ``low``, as a duration must be > 0).
    """

    low: float
    high: float | None
    what: str
    integer: bool = False
    above: bool = False

    def requirement(self) -> str:
        """What a value must be, as a message says it: ``a positive integer (a number of attitudes)``,
        ``a positive number of at most 1e+12 (a duration in seconds)``."""
        if self.integer:
            kind = (
                {0: "a non-negative integer", 1: "a positive integer"}.get(self.low, f"an integer ≥ {self.low}")
                if self.high is None
                else f"an integer from {self.low} to {self.high}"
            )
        elif self.above:
            lower = "a positive number" if self.low == 0 else f"a finite number > {self.low:g}"
            kind = lower if self.high is None else f"{lower} of at most {self.high:g}"
        else:
            kind = (
                f"a finite number from {self.low:g} to {self.high:g}"
                if self.high is not None
                else f"a finite number ≥ {self.low:g}"
            )
        return f"{kind} ({self.what})"

    def check(self, value: object, name: str = "", option: str | None = None, typed: str | None = None) -> int | float:
        """``value`` as an int (``integer``) or a float, or an InputValueError ``{name} must be ..., got ...``.

        A bool is not a number here, and an integer count is not given as ``2.5`` or ``2.0``. ``typed``: the text
        the value was parsed from, echoed instead of the value (``1e400``, not ``inf``).
        """
        if isinstance(value, bool) or not isinstance(value, numbers.Integral if self.integer else numbers.Real):
            valid = False
        else:
            number = int(value) if self.integer else float(value)
            above_low = self.low < number if self.above else self.low <= number
            valid = (self.integer or math.isfinite(number)) and above_low and (self.high is None or number <= self.high)
        if not valid:
            raise InputValueError(
                f"{name + ' ' if name else ''}must be {self.requirement()}, got "
                f"{shortened(typed) if typed is not None and _reads_as_number(typed) else quoted(value)}",
                option=option,
            )
        return number


def _reads_as_number(text: str) -> bool:
    """Whether ``text`` is a number as written (``1e400``, ``1e3``), echoed as typed; other text is quoted."""
    try:
        float(text)
    except ValueError:
        return False
    return True


ANGLE_DEG = Bounds(-1e6, 1e6, "an angle in degrees")
EULER_PARAMETER = Bounds(-1e6, 1e6, "an Euler parameter")
"""A component of a quaternion given on the command line (its norm is checked after: finite first)."""
JOINT_ANGLE_RAD = Bounds(-1e6, 1e6, "a joint angle in radians")
"""An angle given in degrees (θ0)."""
SCAN_SAMPLES = Bounds(1, None, "a number of attitudes", integer=True)
"""The attitudes of a scan."""
TORQUE_SAMPLES = Bounds(3, None, "a number of time samples", integer=True)
"""The time samples of a torque trajectory."""
PLAYBACK_S = Bounds(0.1, 600.0, "the seconds the animation plays for")
"""How long a meshcat animation plays [s]: ten minutes at most (its frames make 10 MB of HTML for Example 1;
a longer one is a typo, and 1e300 s asked for more frames than memory holds)."""

MAX_POSITIVE = 1e12
"""The largest value of a positive quantity given on the command line (a bound, a tolerance, a duration): larger is a
typo (the time law refuses a duration over 1e9 s itself)."""


def positive(what: str) -> Bounds:
    """A finite number > 0 and at most :data:`MAX_POSITIVE`: ``what`` it is (with its unit)."""
    return Bounds(0.0, MAX_POSITIVE, what, above=True)


TOLERANCE_DEG = positive("an attitude tolerance in degrees")
"""reorient's tolerance: how close the end attitude must come to the target [deg]."""
MAX_RATE = positive("a joint-rate bound in rad/s")
"""reorient's rate limit: the bound on every |q̇_i| [rad/s]."""
MAX_TORQUE = positive("a joint-torque bound in N m")
"""reorient's torque limit: the bound on every |τ_i| [N m]."""
DURATION_S = positive("a duration in seconds")
"""reorient's duration: the manoeuvre's duration [s]."""

SEARCH_WAYPOINTS = Bounds(1, 12, "free interior waypoints", integer=True)
"""the search's waypoints: the free waypoints K between A and B (``planners.search.MAX_WAYPOINTS`` at most)."""
SEARCH_EVALUATIONS = Bounds(1, 10_000_000, "a budget of candidate paths", integer=True)
"""the search's budget: the candidate paths followed at most."""
SEARCH_POPULATION = Bounds(4, 10_000, "candidates per generation", integer=True)
"""the search's population: CMA-ES's candidates per generation."""
SEARCH_LENGTH_RATIO = Bounds(1.0, 1e6, "a ratio to the line's length, at least 1")
"""the search's length ratio: the longest path, in lengths of the line AB."""
SEARCH_CLEARANCE = Bounds(0.0, 1e6, "a length [m] ≥ 0")
"""the search's clearance: the distance [m] kept between the end-effector and the body's box."""
SEED = Bounds(1, 2**31 - 1, "a positive seed", integer=True)
"""the search's seed: CMA-ES's seed, so that a run repeats (0 would make CMA-ES draw a random one)."""

CAPTURE_ATTITUDES = Bounds(1, 4096, "a number of initial attitudes", integer=True)
"""capture's attitudes: the initial attitudes of the grid scanned with each capture time."""
CAPTURE_SAMPLES = Bounds(3, 100_000, "a number of time samples", integer=True)
"""capture's samples: the time samples of the chosen approach."""

SCAN_BYTES_PER_SAMPLE = 4_000
"""Memory of one scanned attitude [bytes]: its sample, its JSON and the table (measured: ~2 kB)."""
TORQUE_BYTES_PER_SAMPLE = 20_000
"""Memory of one time sample [bytes]: the trajectory, the replay and the JSON (measured: 20,000 samples take ~250 MB)."""


def check_sample_memory(samples: int, bytes_per_sample: int, flag: str, option: str | None = None) -> None:
    """Refuse a number of samples whose results would not fit in memory (half of the RAM, or of ``ulimit -v``)."""
    available = memory_for_results()
    if samples * bytes_per_sample > available:
        raise InputValueError(
            f"{flag} {quoted(samples)} is too many: the results alone would need about "
            f"{_gigabytes(samples * bytes_per_sample)}, and {_gigabytes(available)} can be used here; "
            f"give at most {available // bytes_per_sample}",
            option=option,
        )


def _gigabytes(size: float) -> str:
    return f"{size / 1e9:.3g} GB" if size < 1e15 else "more than 1000 TB"


def memory_for_results() -> int:
    """Half of the physical memory, or of the address-space limit when one is set [bytes]."""
    import resource

    try:
        memory = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):
        memory = 8 * 2**30
    soft, _ = resource.getrlimit(resource.RLIMIT_AS)
    if soft != resource.RLIM_INFINITY:
        memory = min(memory, soft)
    return memory // 2


def check_numbers(value: object, size: int, name: str, what: str, option: str | None = None):
    """``value`` as a numpy array of ``size`` finite numbers (a list, tuple or array of numbers, not bools or
    text), or an InputValueError ``{name} must be {size} finite numbers ({what}), got ...``."""
    import numpy as np

    array = np.asarray(value, dtype=object) if isinstance(value, (list, tuple, np.ndarray)) else None
    valid = (
        array is not None
        and array.shape == (size,)
        and all(
            isinstance(v, numbers.Real) and not isinstance(v, (bool, np.bool_)) and math.isfinite(float(v))
            for v in array
        )
    )
    if not valid:
        raise InputValueError(f"{name} must be {size} finite numbers ({what}), got {quoted(value)}", option=option)
    return array.astype(float)
