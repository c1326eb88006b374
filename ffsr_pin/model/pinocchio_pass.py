"""The batched engine's Pinocchio pass, two ways: a compiled loop over Pinocchio's C++, or the Python loop; which
one runs, and why.

Per configuration q (base at rest at the origin, identity attitude) the pass makes three Pinocchio calls:
``computeCentroidalMap`` (the centroidal map Ag of eqs 1–2, which also fills ``data.J`` and ``data.oMi``),
``updateFramePlacement`` (the end-effector's position, only when asked for) and ``getFrameJacobian`` in
``LOCAL_WORLD_ALIGNED``. From Python each call costs its argument conversion and a new numpy array, about as much
as the call itself. The extension ``_pinocchio_pass`` (``_pinocchio_pass.cpp`` beside this file) makes the same
calls in a C++ loop and writes into the caller's arrays.

Why this design:

- **boost.python, the way Pinocchio binds itself.** ``boost::python::extract<pinocchio::Model&>`` finds the C++
  object of the Python ``pinocchio.Model`` (and ``Data``) through the registry of the wheel's ``libboost_python``,
  which the module links: no model is copied or rebuilt. The module links ``libpinocchio_default`` and calls its
  explicit instantiations (the ``context`` argument types), the machine code the ``pin`` bindings run, so its
  numbers are bit-identical to the Python loop's (tests/test_pinocchio_pass.py: ``np.array_equal`` on every shipped
  robot, planar and spatial).
- **Built at install time, optional.** ``setup.py`` builds it as ``Extension(..., optional=True)`` against the
  headers of ``pin`` and ``cmeel-eigen`` in the build environment (pyproject's ``build-system.requires``): without
  a C++ compiler the install still succeeds, without the module, and the engine takes the Python loop. A lazy build
  at first use would put a compile of about 15 s of CPU into the first command a user runs.
- **Checked before use.** boost.python matches a C++ type by its name, not its layout, so the module is used only
  when it was built against the Pinocchio version imported now (``setup.py`` also matches libstdc++'s string ABI to
  ``libpinocchio_default``'s), and each :class:`PinocchioPass` first compares the model's sizes as the module reads
  them with the bindings', then its first compiled configuration with the Python loop's, bit for bit.

``FFSR_PIN_COMPILED=0`` forces the Python loop; ``ffsr info`` prints which path the engine takes, and why.
"""

from __future__ import annotations

import functools
import importlib
import os
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from types import ModuleType

import numpy as np
import pinocchio as pin

ENVIRONMENT = "FFSR_PIN_COMPILED"
"""The environment variable that forces the Python loop when set to 0."""

EXTENSION = "ffsr_pin.model._pinocchio_pass"
"""The compiled module (built by setup.py from ``_pinocchio_pass.cpp``)."""

PASS_BLOCK = 128
"""Configurations per block of the Python loop (see :func:`python_loop`)."""

Outputs = tuple[np.ndarray, np.ndarray, "np.ndarray | None"]


@dataclass(frozen=True)
class PassPath:
    """The engine's Pinocchio pass: ``compiled`` or the Python loop, and the reason in a few words."""

    compiled: bool
    reason: str

    def describe(self) -> str:
        return ("compiled loop" if self.compiled else "Python loop") + f" ({self.reason})"


@functools.cache
def _load() -> tuple[ModuleType | None, PassPath]:
    if os.environ.get(ENVIRONMENT, "").strip() == "0":
        return None, PassPath(False, f"{ENVIRONMENT}=0")
    try:
        module = importlib.import_module(EXTENSION)
    except ModuleNotFoundError:
        return None, PassPath(False, "the extension is not built; reinstall with a C++ compiler to build it")
    except ImportError as error:  # built, but for another Python, or its libraries are not those loaded
        return None, PassPath(False, f"the extension does not load ({error}); reinstall to rebuild it")
    built = module.PINOCCHIO_VERSION
    if built != pin.__version__:
        return None, PassPath(False, f"the extension was built against Pinocchio {built}, pin is {pin.__version__}")
    return module, PassPath(True, f"ffsr_pin's extension over Pinocchio {built}")


def pass_path() -> PassPath:
    """The path a new :class:`PinocchioPass` takes, before its own first check."""
    return _load()[1]


def compiled_pass_function() -> Callable | None:
    """The extension's ``pinocchio_pass(model, data, frame_id, configurations, maps, jacobians, positions)`` when
    :func:`pass_path` allows it, else None: ``configurations`` (K, nq), ``maps`` and ``jacobians`` (K, 6, nv) and
    ``positions`` (K, 3) or None, C-contiguous float64, the last three filled in place."""
    return compiled_function("pinocchio_pass")


def compiled_function(name: str) -> Callable | None:
    """The extension's function ``name`` when :func:`pass_path` allows the extension and it has one, else None (the
    extension of an older ffsr_pin lacks the later functions)."""
    module = _load()[0]
    return None if module is None else getattr(module, name, None)


def python_loop(model, data, frame_id: int, configurations: np.ndarray, positions: bool) -> Outputs:
    """Ag (K, 6, nv), the frame Jacobian (K, 6, nv) in ``LOCAL_WORLD_ALIGNED`` and, with ``positions``, the
    frame's position (K, 3) [m] (else None), for ``configurations`` (K, nq), one Pinocchio call at a time.

    Pinocchio's outputs are appended to lists and stacked once per block of ``PASS_BLOCK`` rows: an item
    assignment into a numpy array per call cost as much as the call, and longer lists of small arrays get slower
    per item. The position costs a third call, which a follow's stages do without."""
    K, nv = configurations.shape[0], model.nv
    centroidal_map, placement, jacobian = pin.computeCentroidalMap, pin.updateFramePlacement, pin.getFrameJacobian
    frame = pin.LOCAL_WORLD_ALIGNED
    Ag, J = np.empty((K, 6, nv)), np.empty((K, 6, nv))
    ee = np.empty((K, 3)) if positions else None
    for first in range(0, K, PASS_BLOCK):
        rows = slice(first, min(first + PASS_BLOCK, K))
        maps: list[np.ndarray] = []
        jacobians: list[np.ndarray] = []
        points: list[np.ndarray] = []
        add_map, add_jacobian, add_point = maps.append, jacobians.append, points.append
        if positions:
            for q in list(configurations[rows]):
                add_map(centroidal_map(model, data, q))  # also fills data.J and data.oMi
                add_point(placement(model, data, frame_id).translation)
                add_jacobian(jacobian(model, data, frame_id, frame))
            ee[rows] = points
        else:
            for q in list(configurations[rows]):
                add_map(centroidal_map(model, data, q))
                add_jacobian(jacobian(model, data, frame_id, frame))
        Ag[rows], J[rows] = maps, jacobians
    return Ag, J, ee


class PinocchioPass:
    """The pass for one model, its Data and frame: the compiled loop when :func:`pass_path` allows it, the extension
    reads the model's sizes as the bindings do, and the first configuration it is given comes out bit for bit as the
    Python loop's; else the Python loop (with a warning when a check failed)."""

    def __init__(self, model, data, frame_id: int) -> None:
        self.model, self.data, self.frame_id = model, data, int(frame_id)
        self._module, self.path = _load()
        self._checked = self._module is None

    def __reduce__(self):
        """Pickles as its model, data and frame (a module does not pickle): the copy loads and checks again."""
        return (PinocchioPass, (self.model, self.data, self.frame_id))

    def __call__(self, configurations: np.ndarray, positions: bool) -> Outputs:
        """:func:`python_loop`'s outputs for ``configurations`` (K, nq), by the path in :attr:`path`."""
        if not self._checked:
            self._check(configurations[:1])
        if self._module is None or not self._checked:  # unchecked: an empty batch, nothing to check on
            return python_loop(self.model, self.data, self.frame_id, configurations, positions)
        return self._run_compiled(configurations, positions)

    def _check(self, first: np.ndarray) -> None:
        if first.shape[0] == 0:
            return  # nothing to compare yet
        self._checked = True
        reason = self._disagreement(first)
        if reason is None:
            return
        self._module = None
        self.path = PassPath(False, reason)
        warnings.warn(f"ffsr_pin: the engine's Pinocchio pass takes the {self.path.describe()}", stacklevel=3)

    def _disagreement(self, first: np.ndarray) -> str | None:
        """Why the compiled loop must not be used for this model (None: it agrees). The sizes come first: read
        through another layout of the C++ Model they differ, before the pass writes anything."""
        model = self.model
        sizes = (model.nq, model.nv, model.njoints, model.nframes)
        try:
            seen = tuple(self._module.model_sizes(model))
            if seen != sizes:
                return f"the extension reads (nq, nv, njoints, nframes) as {seen}, Pinocchio's bindings as {sizes}"
            compiled = self._run_compiled(first, True)
        except (TypeError, ValueError) as error:
            return f"the extension failed on the first configuration: {error}"
        python = python_loop(model, self.data, self.frame_id, first, True)
        if all(np.array_equal(a, b) for a, b in zip(compiled, python)):
            return None
        return "the extension's numbers differ from Pinocchio's Python bindings"

    def _run_compiled(self, configurations: np.ndarray, positions: bool) -> Outputs:
        K, nv = configurations.shape[0], self.model.nv
        Ag, J = np.empty((K, 6, nv)), np.empty((K, 6, nv))
        ee = np.empty((K, 3)) if positions else None
        run = self._module.pinocchio_pass
        run(self.model, self.data, self.frame_id, np.ascontiguousarray(configurations), Ag, J, ee)
        return Ag, J, ee


def path_for(model, frame_id: int) -> PassPath:
    """The path the engine takes for ``model`` and its frame ``frame_id``: :func:`pass_path`, then the first
    check, on the model's neutral configuration (what ``ffsr info`` prints)."""
    runner = PinocchioPass(model, model.createData(), frame_id)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the path says it
        runner(pin.neutral(model)[None, :], True)
    return runner.path
