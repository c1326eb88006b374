"""planners.cmaes: cma imported without matplotlib or scipy.stats, which then still import."""

from __future__ import annotations

import subprocess
import sys

PROBE = """
import sys, warnings
warnings.simplefilter("error")  # cma.s's warning about its plots must not reach the user
from ffsr_pin.planners.cmaes import load_cma
cma = load_cma()
assert hasattr(cma, "CMAEvolutionStrategy")
assert not any(m.split(".")[0] in ("matplotlib", "PIL", "fontTools") for m in sys.modules), "matplotlib loaded"
assert "scipy.stats" not in sys.modules, "scipy.stats loaded"
import matplotlib.pyplot
import scipy.stats
assert cma.fitness_models._kendalltau is not scipy.stats.kendalltau  # cma kept its own
print("ok")
"""


def test_cma_loads_without_matplotlib_or_scipy_stats_which_still_import():
    process = subprocess.run([sys.executable, "-c", PROBE], capture_output=True, text=True, timeout=120)
    assert process.stdout.strip() == "ok", process.stderr


def test_the_optimiser_is_cma_s_own():
    from ffsr_pin.planners.cmaes import load_cma

    es = load_cma().CMAEvolutionStrategy([0.0, 0.0], 0.5, {"seed": 1, "verbose": -9})
    es.optimize(lambda x: float((x[0] - 1.0) ** 2 + (x[1] + 2.0) ** 2), iterations=60)
    assert abs(es.result.xbest[0] - 1.0) < 1e-3 and abs(es.result.xbest[1] + 2.0) < 1e-3
