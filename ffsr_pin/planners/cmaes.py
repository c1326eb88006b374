"""The ``cma`` package (Hansen's CMA-ES, https://github.com/CMA-ES/pycma), imported without matplotlib or
scipy.stats.

``import cma`` loads ``cma.s``, a module of interactive shortcuts that imports ``matplotlib.pyplot`` when it can
(half of cma's 1.8 s import on this machine) and carries on without it otherwise; and ``cma.fitness_models``,
which takes ``kendalltau`` from ``scipy.stats`` when it can (most of the rest: about 1.5 s on a loaded 2-core
machine) and its own Kendall tau otherwise, for the surrogate models that ``CMAEvolutionStrategy`` does not use
unless asked. The search uses ``cma.CMAEvolutionStrategy`` and neither. :func:`load_cma` therefore imports cma
with those modules marked missing (a ``None`` entry in ``sys.modules`` makes their import raise ImportError,
see the Python reference, "The module cache"), then removes the marks, so that they import as usual afterwards
(matplotlib for the search's figure). A module that is loaded already is not hidden.
"""

from __future__ import annotations

import sys
import warnings
from types import ModuleType

HIDDEN = ("matplotlib", "scipy.stats")
"""Modules that ``import cma`` loads when it can, and the search never uses."""


def load_cma() -> ModuleType:
    """The ``cma`` module, imported without loading :data:`HIDDEN` (see the module docstring)."""
    hidden = [] if "cma" in sys.modules else [name for name in HIDDEN if name not in sys.modules]
    for name in hidden:
        sys.modules[name] = None
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # cma.s says that its plots are not available
            import cma
    finally:
        for name in hidden:
            if sys.modules.get(name, ...) is None:
                del sys.modules[name]
    return cma
