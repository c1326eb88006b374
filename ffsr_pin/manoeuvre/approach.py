"""The approach to the target inside the limits: constrained least squares by SLSQP, the search's first stage.

Levenberg–Marquardt on the penalised residual (:meth:`~ffsr_pin.manoeuvre.search.Search.fit`) crawls once a cone's
or a joint limit's hinge is active: the residual's Jacobian jumps where the hinge starts, its trust region shrinks,
and a run on the UR5's cone spent its 260 evaluations creeping from 21° to 5.3°. Here the limits are constraints
instead of penalties: minimise ½ |e(c)|² + ½ ρ² |c|² (e the end's attitude error [rad], ρ the search's
regulariser) subject to each joint's largest gap beyond its limits ≤ −:data:`GAP_BUFFER` and every cone's margin ≥
:data:`MARGIN_BUFFER_DEG` at the step times, by sequential least-squares quadratic programming (D. Kraft, "A
software package for sequential quadratic programming", DFVLR-FB 88-28, 1988; ``scipy.optimize.minimize(method=
"SLSQP")``), with the exact gradients of the variational equation (:mod:`~ffsr_pin.manoeuvre.sensitivity`),
whose active constraints it keeps to first order, not by a penalty. The economy (:mod:`~ffsr_pin.manoeuvre.economy`)
uses the same constraints (:class:`Constrained`).

The run ends as soon as an iterate is within the goal inside every limit (the economy then takes over); a run that
does not get there leaves its best to the least-squares runs of the search.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from scipy.optimize import minimize

from ffsr_pin.manoeuvre.candidates import COEFFICIENT_BOUND

if TYPE_CHECKING:
    from ffsr_pin.manoeuvre.search import Search

GAP_BUFFER = 1e-3
"""[rad] The constrained runs keep each joint this far inside its limits at the step times (an optimum sits on its
active constraints, and the accurate integration, sampled more finely, must still find it inside)."""
MARGIN_BUFFER_DEG = 0.05
"""[deg] The same for the cones' margins."""
APPROACH_ITERATIONS = 40
"""SLSQP iterations of an approach at most."""


class Constrained:
    """The search's candidate c and its exact gradients (:meth:`~ffsr_pin.manoeuvre.search.Search.gradients`), one
    integration per iterate (SLSQP asks for the objective, the constraints and their Jacobians at the same c), and
    the limits as SLSQP constraints (``inequalities``) and the coefficients' bounds (``bounds``)."""

    def __init__(self, search: Search, duration: float) -> None:
        self.search, self.duration = search, duration
        self._key: bytes | None = None
        self._value = None

    def __call__(self, x: np.ndarray):
        key = x.tobytes()
        if key != self._key:
            self._key, self._value = key, self.search.gradients(x, self.duration)
        return self._value

    def limits(self, x: np.ndarray) -> np.ndarray:
        found = self(x)[0]
        return np.concatenate([-found.gap[0] - GAP_BUFFER, found.margins[0].ravel() - MARGIN_BUFFER_DEG])

    def limits_jacobian(self, x: np.ndarray) -> np.ndarray:
        grad = self(x)[1]
        return np.vstack([-grad.gap, grad.margins.reshape(-1, x.size)])

    @property
    def inequalities(self) -> dict:
        return {"type": "ineq", "fun": self.limits, "jac": self.limits_jacobian}

    @staticmethod
    def bounds(size: int) -> list[tuple[float, float]]:
        """The search's own bound on a coefficient (:data:`~ffsr_pin.manoeuvre.candidates.COEFFICIENT_BOUND`): no wild
        iterate to integrate."""
        return [(-COEFFICIENT_BOUND, COEFFICIENT_BOUND)] * size

    def within(self, x: np.ndarray, goal: float) -> bool:
        """c ends within ``goal`` [rad] of the target inside every limit, on the step times."""
        return self(x)[0].met(0, goal)


class _Reached(Exception):
    def __init__(self, x: np.ndarray) -> None:
        super().__init__()
        self.x = x


def approach(
    search: Search, c0: np.ndarray, duration: float, goal: float, regulariser: float, iterations: int | None = None
) -> np.ndarray:
    """Coefficients (flat, as ``c0``) from an SLSQP run of the module docstring from ``c0``, of ``iterations`` at most
    (default :data:`APPROACH_ITERATIONS`): the first iterate within ``goal`` [rad] of the target inside every limit,
    else where the run ended."""
    constrained = Constrained(search, duration)
    rho2 = regulariser**2

    def objective(x: np.ndarray) -> tuple[float, np.ndarray]:
        found, grad = constrained(x)
        e = found.errors[0]
        return 0.5 * float(e @ e) + 0.5 * rho2 * float(x @ x), grad.error.T @ e + rho2 * x

    def stop(x: np.ndarray) -> None:
        search.check_budget()
        if constrained.within(x, goal):
            raise _Reached(x.copy())

    try:
        return minimize(
            objective,
            c0,
            jac=True,
            method="SLSQP",
            bounds=constrained.bounds(c0.size),
            constraints=[constrained.inequalities],
            callback=stop,
            options={"maxiter": APPROACH_ITERATIONS if iterations is None else iterations},
        ).x
    except _Reached as done:
        return done.x
