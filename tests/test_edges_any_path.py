"""Example 1's robot on an arc and on a polyline: ``ffsr plan`` (the edge finder) against ``ffsr scan --samples 720``
and against an independent computation written here with plain Pinocchio and scipy (not the project's follower).

The independent computation. With zero momentum the configuration curve depends on the geometry only, so eq (8)
is integrated in the path's own geometric parameter (arc angle, or the fraction of each segment). At each state the
free-flyer velocity v = (v0x, v0y, ω0z, q̇1, q̇2) solves the five linear equations

    linear momentum (x, y) = 0,   angular momentum about the CM (z) = 0,   ṙ_E − ṙ_CM = r′(s),

read off Pinocchio's centroidal map and frame Jacobians; the paper's S = det A is the determinant of the 3×3 map
(ω0z, q̇) → (h_z, ṙ_E) once v0 is eliminated (a rotation of ṙ_E does not change it). A start θ0 is admissible when
S stays above S0 along the whole path: its minimum on a fine grid of the dense solution, polished by a bounded
scalar minimisation.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
import yaml
from scipy.integrate import solve_ivp
from scipy.optimize import least_squares, minimize_scalar

REPO = Path(__file__).resolve().parents[1]
CASES = {
    "arc": REPO / "configs" / "example1_arc.yaml",
    "polyline": REPO / "configs" / "example1_polyline.yaml",
}
PROBE_DEG = 0.01
"""The independent classification must change within this of each edge of the plan [deg]."""


class Independent:
    """Eq (8) for the planar 2-dof robot from plain Pinocchio calls (see the module docstring)."""

    COLUMNS = [0, 1, 5, 6, 7]  # v: base linear x, y (base frame), base angular z, q̇1, q̇2

    def __init__(self, config_path: Path) -> None:
        config = yaml.safe_load(config_path.read_text())
        urdf = (config_path.parent / config["robot"]["urdf"]).resolve()
        self.model = pin.buildModelFromUrdf(str(urdf), pin.JointModelFreeFlyer())
        self.data = self.model.createData()
        self.frame = self.model.getFrameId(config["robot"]["end_effector"])
        self.margin = float(config["singularity"]["margin"])
        self.kind = config["path"]["type"]
        self.points = np.array(config["path"]["points"], dtype=float)

    def _q(self, theta: float, q: np.ndarray) -> np.ndarray:
        return np.concatenate([[0.0, 0.0, 0.0, 0.0, 0.0, np.sin(theta / 2), np.cos(theta / 2)], q])

    def ee_relative(self, theta: float, q: np.ndarray) -> np.ndarray:
        qf = self._q(theta, q)
        pin.framesForwardKinematics(self.model, self.data, qf)
        com = pin.centerOfMass(self.model, self.data, qf)
        return (self.data.oMf[self.frame].translation - com)[:2]

    def system(self, theta: float, q: np.ndarray) -> np.ndarray:
        """The 5×5 matrix: rows (p_x, p_y, h_z, ṙ_x, ṙ_y) of the columns ``COLUMNS`` of v."""
        qf = self._q(theta, q)
        Ag = pin.computeCentroidalMap(self.model, self.data, qf)
        pin.updateFramePlacements(self.model, self.data)
        J_ee = pin.getFrameJacobian(self.model, self.data, self.frame, pin.LOCAL_WORLD_ALIGNED)[:3]
        J_com = pin.jacobianCenterOfMass(self.model, self.data, qf)
        rows = np.vstack([Ag[0:2], Ag[5:6], (J_ee - J_com)[0:2]])
        return rows[:, self.COLUMNS]

    def S(self, theta: float, q: np.ndarray) -> float:
        M = self.system(theta, q)
        L, K, C, B = M[:2, :2], M[:2, 2:], M[2:, :2], M[2:, 2:]
        return float(np.linalg.det(B - C @ np.linalg.solve(L, K)))

    def start(self, theta: float) -> np.ndarray:
        """Inverse kinematics at the first path point on the elbow branch q2 > 0."""
        target = self.points[0]
        best = None
        for guess in ([0.0, 1.0], [1.0, 2.0], [-1.0, 2.5], [2.0, 0.5], [-2.0, 1.5], [3.0, 2.0]):
            fit = least_squares(
                lambda q: self.ee_relative(theta, q) - target, guess, xtol=1e-15, ftol=1e-15, gtol=1e-15
            )
            q = np.angle(np.exp(1j * fit.x))
            if np.linalg.norm(fit.fun) < 1e-10 and q[1] > 0 and (best is None or np.linalg.norm(q - best) > 1e-6):
                best = q
        assert best is not None, theta
        return best

    def pieces(self):
        """(s0, s1, r′(s), r(s1)) for each smooth piece of the path."""
        if self.kind == "polyline":
            for a, b in zip(self.points[:-1], self.points[1:]):
                yield 0.0, 1.0, (lambda s, d=b - a: d), b
            return
        A, V, B = self.points  # the circumcircle of A, V, B
        d = 2.0 * (A[0] * (V[1] - B[1]) + V[0] * (B[1] - A[1]) + B[0] * (A[1] - V[1]))
        ux = ((A @ A) * (V[1] - B[1]) + (V @ V) * (B[1] - A[1]) + (B @ B) * (A[1] - V[1])) / d
        uy = ((A @ A) * (B[0] - V[0]) + (V @ V) * (A[0] - B[0]) + (B @ B) * (V[0] - A[0])) / d
        centre = np.array([ux, uy])
        radius = np.linalg.norm(A - centre)
        phase = lambda P: np.arctan2(*(P - centre)[::-1])  # noqa: E731
        ccw = lambda P: (phase(P) - phase(A)) % (2 * np.pi)  # noqa: E731
        sweep = ccw(B) if ccw(V) < ccw(B) else ccw(B) - 2 * np.pi  # through V
        start = phase(A)
        yield start, start + sweep, (lambda phi: radius * np.array([-np.sin(phi), np.cos(phi)])), B

    def smallest_S(self, theta0_deg: float) -> float:
        """min over the path of S (signed towards its start sign); 0 where the motion nears a DS."""
        theta = np.radians(theta0_deg)
        y = np.concatenate([[theta], self.start(theta)])
        sign = np.sign(self.S(y[0], y[1:]))
        smallest = np.inf
        for s0, s1, tangent, end in self.pieces():

            def rhs(s, y, tangent=tangent):
                v = np.linalg.solve(self.system(y[0], y[1:]), np.concatenate([[0.0, 0.0, 0.0], tangent(s)]))
                return v[2:]

            def near_singular(s, y):
                return sign * self.S(y[0], y[1:]) - 0.2 * self.margin

            near_singular.terminal = True
            sol = solve_ivp(
                rhs, (s0, s1), y, method="DOP853", rtol=1e-10, atol=1e-12, events=near_singular, dense_output=True
            )
            if sol.status != 0:
                return 0.0  # stopped near (or at) a DS
            signed = lambda s: sign * self.S(sol.sol(s)[0], sol.sol(s)[1:])  # noqa: E731
            grid = np.linspace(s0, s1, 801)
            values = [signed(s) for s in grid]
            k = int(np.argmin(values))
            lo, hi = sorted((grid[max(k - 1, 0)], grid[min(k + 1, grid.size - 1)]))
            polished = minimize_scalar(signed, bounds=(lo, hi), method="bounded", options=dict(xatol=1e-12))
            smallest = min(smallest, values[k], float(polished.fun))
            y = sol.y[:, -1]
            assert np.linalg.norm(self.ee_relative(y[0], y[1:]) - end) < 1e-6  # on the path at the piece's end
        return smallest

    def admissible(self, theta0_deg: float) -> bool:
        return self.smallest_S(theta0_deg) >= self.margin


def cli_json(*args: str) -> dict:
    env = dict(os.environ, PYTHONPATH=str(REPO))
    done = subprocess.run(
        [sys.executable, "-m", "ffsr_pin", *args, "--json"], capture_output=True, text=True, cwd=REPO, env=env
    )
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout)


def inside(theta: float, intervals: list[list[float]]) -> bool:
    return any((theta - a) % 360.0 <= (b - a) % 360.0 for a, b in intervals)


@pytest.fixture(scope="module", params=sorted(CASES))
def case(request):
    name = request.param
    return name, cli_json("plan", str(CASES[name]))


def test_plan_uses_the_edge_finder_on_a_non_straight_path(case):
    name, plan = case
    assert plan["method"].startswith("edges") and plan["tangent_configurations"] == []
    assert plan["inadmissible_deg"] and plan["admissible_deg"], name  # a band, and a way around it
    assert all(edge["kind"] == "margin" for edge in plan["edges"])


def test_plan_agrees_with_a_scan_of_720_attitudes(case):
    name, plan = case
    scan = cli_json("scan", str(CASES[name]), "--samples", "720", "--no-progress")
    edges = plan["edges_deg"]
    for sample in scan["results"]:
        theta = sample["theta0_deg"]
        if min(abs((theta - e + 180.0) % 360.0 - 180.0) for e in edges) < 1e-3:
            continue  # on an edge itself (to 1e-3°), either class is right
        assert sample["admissible"] == (not inside(theta, plan["inadmissible_deg"])), (name, theta)


def test_plan_agrees_with_an_independent_integration_of_eq8(case):
    name, plan = case
    independent = Independent(CASES[name])
    for lo, hi in plan["inadmissible_deg"]:
        width = (hi - lo) % 360.0
        for edge, into in ((lo, +1.0), (hi, -1.0)):  # just inside the band is inadmissible, just outside admissible
            assert not independent.admissible((edge + into * PROBE_DEG) % 360.0), (name, edge)
            assert independent.admissible((edge - into * PROBE_DEG) % 360.0), (name, edge)
        assert not independent.admissible((lo + width / 2) % 360.0)


def test_a_spatial_robot_on_an_arc_gets_the_robust_start_instead_of_section_v():
    """Section V's tangency assumes a line (eqs 28–29): on an arc the plan says so and recommends a start."""
    import dataclasses

    from ffsr_pin.config import PlanConfig, load_config
    from ffsr_pin.planners.spatial import plan_spatial
    from ffsr_pin.problem import Problem

    config = load_config(REPO / "configs" / "example2_arc.yaml")
    quick = dataclasses.replace(config, plan=PlanConfig(samples=48, starts=1, evaluations=12))
    problem = Problem.from_config(quick)
    plan = plan_spatial(problem)
    payload = plan.to_json()
    assert (
        payload["method"] == "scan and optimisation" and "straight line" in payload["note"] and "arc" in payload["note"]
    )
    assert payload["solutions"] == []
    best = plan.recommendation
    assert best.min_abs_measure >= best.scan_best - 1e-3 * abs(
        problem.follower.margin
    )  # never loses the scan's best (to its tolerances)
    check = problem.follow_from_attitude(best.initial_quaternion)
    assert check.min_abs_measure == pytest.approx(best.min_abs_measure, rel=1e-9)
    assert check.admissible == best.admissible
