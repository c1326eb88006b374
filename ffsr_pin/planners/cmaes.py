"""The ``cma`` package (Hansen's CMA-ES, https://github.com/CMA-ES/pycma), imported without matplotlib.

``import cma`` loads ``cma.s``, a module of interactive shortcuts that imports ``matplotlib.pyplot`` when it can
(half of cma's 1.8 s import on this machine) and carries on without it otherwise; the search uses
``cma.CMAEvolutionStrategy`` and never cma's plots. :func:`load_cma` therefore imports cma with matplotlib
marked missing (a ``None`` entry in ``sys.modules`` makes its import raise ImportError, see the Python
reference, "The module cache"), then removes the mark, so that matplotlib imports as usual afterwards (the
the search's figure). Nothing is hidden when matplotlib is loaded already.
"""

from __future__ import annotations

import sys
import warnings
from types import ModuleType


def load_cma() -> ModuleType:
    """The ``cma`` module, imported without loading matplotlib (see the module docstring)."""
    if "cma" in sys.modules or "matplotlib" in sys.modules:
        import cma

        return cma
    sys.modules["matplotlib"] = None
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # cma.s says that its plots are not available
            import cma
    finally:
        if sys.modules.get("matplotlib", ...) is None:
            del sys.modules["matplotlib"]
    return cma
