"""∂h/∂q of the centroidal momentum at many states, two ways: a compiled loop over Pinocchio's C++, or the Python one.

The centroidal momentum h = A_g(q) v (eqs 1–2; its angular rows are eq (1)'s h_CM) depends on the configuration
through A_g. The manoeuvre's variational equation (:mod:`~ffsr_pin.manoeuvre.sensitivity`) needs ∂h/∂q at each
state of its fixed-step grid (2·STEPS + 1 of them, at every gradient of the search and the economy). Pinocchio gives
it as the first output of ``computeCentroidalDynamicsDerivatives`` (here with q̈ = 0; the other three outputs are
those of ḣ). From Python each call costs about 6 µs for a 3-joint arm, half of them the conversion of its four
6 × nv outputs into new numpy arrays; the extension's ``momentum_derivatives`` (``_pinocchio_pass.cpp``) makes the
same calls in a C++ loop, into zeroed matrices as the bindings do, and copies ∂h/∂q into the caller's array.

It is the extension of :mod:`~ffsr_pin.model.pinocchio_pass`: used only where that module's
:func:`~ffsr_pin.model.pinocchio_pass.pass_path` allows it, where the extension has this function (a build of an
older ffsr_pin does not), where it reads the model's sizes as the bindings do and the Data is the model's, and once
its first state comes out bit for bit as the bindings'; :attr:`MomentumDerivatives.path` says which path and why
(``ffsr info`` prints it). The call reaches ``libpinocchio_default``'s explicit instantiation (the ``Eigen::Ref``
one the bindings call), so the numbers are the same; ``tests/test_momentum_derivatives.py`` checks it on every
shipped robot.
"""

from __future__ import annotations

import warnings

import numpy as np
import pinocchio as pin

from ffsr_pin.model.pinocchio_pass import PassPath, compiled_function, pass_path


def python_loop(model, data, configurations: np.ndarray, velocities: np.ndarray) -> np.ndarray:
    """∂h/∂q (K, 6, nv) at ``configurations`` (K, nq) and ``velocities`` (K, nv), one Pinocchio call per state."""
    derivatives, zero = pin.computeCentroidalDynamicsDerivatives, np.zeros(model.nv)
    out = [derivatives(model, data, q, v, zero)[0] for q, v in zip(configurations, velocities)]
    return np.array(out).reshape(configurations.shape[0], 6, model.nv)


class MomentumDerivatives:
    """∂h/∂q for one model and its Data: the compiled loop when it is available and agrees with the bindings on the
    first state it is given, else the Python loop (with a warning when the check failed)."""

    def __init__(self, model, data=None) -> None:
        self.model = model
        self.data = model.createData() if data is None else data
        self._compiled = compiled_function("momentum_derivatives")
        self._checked = self._compiled is None
        self.path = pass_path() if self._compiled is None else PassPath(True, "ffsr_pin's extension, not yet checked")
        if self._compiled is None and self.path.compiled:
            self.path = PassPath(False, "the extension has no momentum_derivatives; reinstall to rebuild it")

    def __reduce__(self):
        """Pickles as its model (a compiled function does not pickle, and an unpickled Data is not the model's to
        ``model.check``): the copy makes its own Data, loads the extension and checks again."""
        return (MomentumDerivatives, (self.model,))

    @property
    def compiled(self) -> bool:
        """Whether the compiled loop is (still) the path: before the first call, whether it will be tried."""
        return self._compiled is not None

    def __call__(self, configurations: np.ndarray, velocities: np.ndarray) -> np.ndarray:
        """∂h/∂q (K, 6, nv) [kg m/s per rad, and kg m²/s per rad in the angular rows] at ``configurations`` (K, nq)
        and ``velocities`` (K, nv)."""
        configurations = np.ascontiguousarray(configurations, dtype=float)
        velocities = np.ascontiguousarray(velocities, dtype=float)
        K = configurations.shape[0] if configurations.ndim == 2 else -1
        if configurations.shape != (K, self.model.nq) or velocities.shape != (K, self.model.nv):
            raise ValueError(
                f"states of shapes (K, {self.model.nq}) and (K, {self.model.nv}) are needed, "
                f"got {configurations.shape} and {velocities.shape}"
            )
        if not self._checked and K:
            self._check(configurations[:1], velocities[:1])
        if self._compiled is None or not self._checked:  # unchecked: an empty batch, nothing to check on
            return python_loop(self.model, self.data, configurations, velocities)
        return self._run_compiled(configurations, velocities)

    def _run_compiled(self, configurations: np.ndarray, velocities: np.ndarray) -> np.ndarray:
        out = np.empty((configurations.shape[0], 6, self.model.nv))
        self._compiled(self.model, self.data, configurations, velocities, out)
        return out

    def _check(self, configuration: np.ndarray, velocity: np.ndarray) -> None:
        """The compiled loop is kept only when nothing below fails: any error (Pinocchio's own included) drops it."""
        reason = self._disagreement(configuration, velocity)
        self._checked = True
        if reason is None:
            self.path = PassPath(True, "ffsr_pin's extension, bit for bit the bindings' on its first state")
            return
        self._compiled = None
        self.path = PassPath(False, reason)
        warnings.warn(f"ffsr_pin: the compiled ∂h/∂q is not used ({reason}): the Python loop is", stacklevel=3)

    def _disagreement(self, configuration: np.ndarray, velocity: np.ndarray) -> str | None:
        model = self.model
        sizes = (model.nq, model.nv, model.njoints, model.nframes)
        if not model.check(self.data):
            return "its Data is not the model's"
        try:
            seen = tuple(compiled_function("model_sizes")(model))
            if seen != sizes:
                return f"the extension reads (nq, nv, njoints, nframes) as {seen}, Pinocchio's bindings as {sizes}"
            compiled = self._run_compiled(configuration, velocity)
        except Exception as error:  # noqa: BLE001 - whatever it raised, the Python loop is the answer
            return f"it failed on the first state: {error}"
        python = python_loop(model, self.data, configuration, velocity)
        if np.array_equal(compiled, python, equal_nan=True):
            return None
        return "its numbers differ from Pinocchio's Python bindings"


def path_for(model) -> PassPath:
    """The path ∂h/∂q takes for ``model``: the extension's, then the first check, on the neutral configuration at
    unit velocities (what ``ffsr info`` prints)."""
    derivatives = MomentumDerivatives(model, model.createData())
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the path says it
        derivatives(pin.neutral(model)[None, :], np.ones((1, model.nv)))
    return derivatives.path
