"""PIW / PDW of a planar robot (ffsr_pin.analysis.workspace, paper Fig. 4a), checked against constrained optimisation."""

from __future__ import annotations

import io
import json
from contextlib import redirect_stdout

import numpy as np
import pytest
from scipy.optimize import minimize

from ffsr_pin.analysis.workspace import planar_workspace
from ffsr_pin.errors import FfsrError


@pytest.fixture(scope="module")
def workspace1(example1):
    return planar_workspace(example1)


def test_example1_pdw_and_piw(workspace1):
    """paper-facts.md: PDW ≈ [0.394, 1.26] ∪ [2.31, 3.181] m. The exact outer PDW starts at 2.330 m (the
    figure "≈ 2.31" is read off the paper's Fig. 4a); see the optimisation check below."""
    (a, b), (c, d) = workspace1.pdw
    assert a == pytest.approx(0.394, abs=1e-3) and d == pytest.approx(3.181, abs=1e-3)
    assert b == pytest.approx(1.26, abs=0.01)
    assert c == pytest.approx(2.31, abs=0.025)
    # The exact edges (cross-checked by SLSQP below) to the digits this computation gives.
    assert b == pytest.approx(1.2553, abs=1e-3) and c == pytest.approx(2.3298, abs=1e-3)
    assert workspace1.reach == pytest.approx([a, d], abs=1e-9)
    assert workspace1.piw == [[b, c]]
    assert workspace1.path_in_pdw  # the paper's path runs into the inner PDW
    assert workspace1.path_radius == pytest.approx([1 / np.sqrt(1.25), 2.0])
    # reach from the barycentric lengths a = 0.42553, b = 1.78723, c = 0.96809 m: b − a − c and a + b + c
    assert workspace1.reach == pytest.approx([1.78723 - 0.42553 - 0.96809, 0.42553 + 1.78723 + 0.96809], abs=1e-4)


def test_pdw_edges_against_constrained_optimisation(example1, workspace1):
    """max ρ on the inner singularity curve and min ρ on the outer one, by SLSQP on ρ(q) subject to det A = 0."""
    mm, follower = example1.follower.mm, example1.follower
    rho = lambda x: float(np.linalg.norm(mm.end_effector_position(np.asarray(x))[:2]))
    constraint = {"type": "eq", "fun": lambda x: follower.measure(np.asarray(x)) / 100.0}
    found = {}
    for sign, start in ((-1.0, [-0.6, 2.9]), (1.0, [0.5, 0.4]), (1.0, [-1.5, -0.4])):
        res = minimize(
            lambda x: sign * rho(x),
            start,
            constraints=[constraint],
            method="SLSQP",
            options={"ftol": 1e-13, "maxiter": 300},
        )
        assert abs(follower.measure(res.x)) < 1e-6
        found.setdefault(sign, []).append(rho(res.x))
    assert workspace1.pdw[0][1] == pytest.approx(found[-1.0][0], abs=1e-6)
    assert workspace1.pdw[1][0] == pytest.approx(min(found[1.0]), abs=1e-6)


def test_workspace_cli_json_and_plot(root, tmp_path):
    from ffsr_pin.cli import main

    png = tmp_path / "ws.png"
    out = io.StringIO()
    with redirect_stdout(out):
        assert main(["workspace", str(root / "configs" / "example1.yaml"), "--json", "--plot", str(png)]) == 0
    payload = json.loads(out.getvalue())
    assert set(payload) >= {"pdw", "piw", "reach"}
    assert len(payload["pdw"]) == 2 and len(payload["piw"]) == 1
    assert png.stat().st_size > 10_000 and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_workspace_refuses_spatial_robot(example2):
    with pytest.raises(FfsrError, match="planar robots with 2 joints"):
        planar_workspace(example2)
