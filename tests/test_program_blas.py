"""ffsr_pin.program: the ffsr program runs OpenBLAS on one thread unless the user says otherwise, set before numpy
loads (OpenBLAS reads the variable once, when it is loaded)."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

SCRIPT = """
import os, sys
import ffsr_pin.program as program


class AtNumpy:
    # what OPENBLAS_NUM_THREADS says at the moment numpy (and OpenBLAS with it) is first imported
    seen = "numpy not imported"

    def find_spec(self, name, path=None, target=None):
        if name == "numpy" and AtNumpy.seen == "numpy not imported":
            AtNumpy.seen = os.environ.get("OPENBLAS_NUM_THREADS")
        return None


sys.meta_path.insert(0, AtNumpy())
sys.argv = ["ffsr", "info", sys.argv[1]]
try:
    program.main()
finally:
    sys.stderr.write(f"RESULT {AtNumpy.seen}\\n")
"""


@pytest.mark.parametrize("given", [None, "2"])
def test_openblas_runs_on_one_thread_unless_told(root, given):
    env = {k: v for k, v in os.environ.items() if k != "OPENBLAS_NUM_THREADS"}
    if given is not None:
        env["OPENBLAS_NUM_THREADS"] = given
    run = subprocess.run(
        [sys.executable, "-c", SCRIPT, str(root / "configs" / "example1.yaml")],
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
    )
    result = [line for line in run.stderr.splitlines() if line.startswith("RESULT")]
    assert result == [f"RESULT {given or '1'}"], run.stderr[-2000:]
