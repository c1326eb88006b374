"""Spatial PIW / PDW shells (ffsr_pin.analysis.workspace_spatial), checked against an independent sampling of the
DS locus: the measure from the project, the radius from Pinocchio's own centre of mass and frame placement at a
random base attitude, roots along random lines in joint space by brentq."""

from __future__ import annotations

import io
import json
import subprocess
import sys
from contextlib import redirect_stdout

import numpy as np
import pinocchio as pin
import pytest
import yaml
from scipy.optimize import brentq, minimize

from ffsr_pin.analysis import workspace_spatial
from ffsr_pin.analysis.workspace_spatial import spatial_workspace
from ffsr_pin.config import load_config
from ffsr_pin.problem import Problem

# Table II: base 400 kg with joint 1 at r0 = 0.5 m; links 40 and 30 kg, l = r = 0.5 m; M = 470 kg.
M = 470.0
BARYCENTRIC = (0.5 * 400 / M, 0.5 * 400 / M + 0.5 * 440 / M, 0.5 * 440 / M + 0.5)  # a, b, c [m]


@pytest.fixture(scope="module")
def cli_payload(root, tmp_path_factory):
    from ffsr_pin.cli import main

    png = tmp_path_factory.mktemp("ws") / "example2_workspace.png"
    out = io.StringIO()
    with redirect_stdout(out):
        assert main(["workspace", str(root / "configs" / "example2.yaml"), "--json", "--plot", str(png)]) == 0
    return json.loads(out.getvalue()), png


def pinocchio_radius(
    model: pin.Model, data: pin.Data, frame: int, joint_angles: np.ndarray, quaternion: np.ndarray
) -> float:
    """|r_E − r_CM| [m] by Pinocchio alone, with the base at an arbitrary attitude and position."""
    q = pin.neutral(model)
    q[:3] = [0.3, -0.2, 0.7]
    q[3:7] = quaternion / np.linalg.norm(quaternion)
    q[7:] = joint_angles
    com = pin.centerOfMass(model, data, q)
    pin.updateFramePlacements(model, data)
    return float(np.linalg.norm(data.oMf[frame].translation - com))


@pytest.fixture(scope="module")
def independent_locus(example2):
    """(joint angles, radii [m]) of points with S = 0 on 400 random lines q0 + t d, t ∈ [−π, π]."""
    follower, robot = example2.follower, example2.robot
    model = robot.model
    data = model.createData()
    rng = np.random.default_rng(7)
    points, radii = [], []
    for _ in range(400):
        q0, d = rng.uniform(-np.pi, np.pi, 3), rng.normal(size=3)
        d /= np.linalg.norm(d)
        S = lambda t: follower.measure(q0 + t * d)
        t = np.linspace(-np.pi, np.pi, 41)
        values = np.array([S(x) for x in t])
        for k in np.flatnonzero(values[:-1] * values[1:] < 0.0):
            root = brentq(S, t[k], t[k + 1], xtol=1e-12)
            points.append(q0 + root * d)
            radii.append(pinocchio_radius(model, data, robot.ee_frame_id, points[-1], rng.normal(size=4)))
    assert len(radii) > 300
    return np.array(points), np.array(radii)


def test_example2_cli_reports_reach_and_pdw_shells(cli_payload):
    payload, png = cli_payload
    assert set(payload) >= {
        "reach",
        "pdw",
        "piw",
        "path_radius",
        "path_in_pdw",
        "resolution",
        "method",
        "note",
        "statement",
    }
    a, b, c = BARYCENTRIC
    # The reach from the link lengths: stretched along joint 1's axis, a + b + c; folded, down to the CM.
    assert payload["reach"][1] == pytest.approx(a + b + c, abs=1e-6)
    assert payload["reach"][0] == pytest.approx(0.0, abs=1e-4)
    (p1, p2), (p3, p4) = payload["pdw"]
    # Ends that are barycentric: folded along joint 1's axis (a + b − c), stretched against it (b + c − a).
    assert p1 == pytest.approx(a + b - c, abs=1e-6) and p3 == pytest.approx(b + c - a, abs=1e-6)
    assert p4 == pytest.approx(a + b + c, abs=1e-6)
    assert p2 == pytest.approx(0.5448, abs=1e-3)
    assert np.allclose(payload["piw"], [[payload["reach"][0], p1], [p2, p3]])
    assert payload["resolution"]["radius_m"] < 0.01 and payload["resolution"]["line_joint"] == 3
    assert "brentq" in payload["method"] or "closed form" in payload["method"]
    # The paper's path dips to 0.5 m from the CM, into the inner PDW (the paper's C, 0.568 of the way, is there).
    assert payload["path_radius"] == pytest.approx([0.5, 1.0], abs=1e-4) and payload["path_in_pdw"]
    assert png.stat().st_size > 10_000 and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_independent_locus_lies_in_the_reported_pdw(cli_payload, independent_locus):
    payload, _ = cli_payload
    _, radii = independent_locus
    tolerance = payload["resolution"]["radius_m"] + 1e-6
    outside = [r for r in radii if not any(a - tolerance <= r <= b + tolerance for a, b in payload["pdw"])]
    assert not outside, f"locus radii outside the PDW: {outside[:5]}"
    # Every shell is populated by the independent sampling (no shell reported where no DS is).
    for a, b in payload["pdw"]:
        assert np.any((radii >= a - tolerance) & (radii <= b + tolerance))


def test_pdw_ends_are_attained_on_the_locus(example2, cli_payload, independent_locus):
    """From the independent locus point nearest each PDW end, SLSQP on Pinocchio's radius subject to S = 0
    reaches that end within the stated resolution (and no further)."""
    payload, _ = cli_payload
    points, radii = independent_locus
    follower, robot = example2.follower, example2.robot
    data = robot.model.createData()
    identity = np.array([0.0, 0.0, 0.0, 1.0])
    radius = lambda q: pinocchio_radius(robot.model, data, robot.ee_frame_id, np.asarray(q), identity)
    constraint = {"type": "eq", "fun": lambda q: follower.measure(np.asarray(q)) / 50.0}
    tolerance = payload["resolution"]["radius_m"] + 1e-6
    for a, b in payload["pdw"]:
        for end, sign in ((a, -1.0), (b, 1.0)):
            k = int(np.argmin(np.abs(radii - end)))
            assert abs(radii[k] - end) < 0.05  # the random lines come near every end
            res = minimize(
                lambda q: -sign * radius(q),
                points[k],
                method="SLSQP",
                constraints=[constraint],
                options={"ftol": 1e-12, "maxiter": 300},
            )
            assert abs(follower.measure(res.x)) < 1e-6
            assert radius(res.x) == pytest.approx(end, abs=tolerance)


def piw_problem(root, tmp_path) -> Problem:
    """Example 2 with a line from (1, 0, 0) to (0, 1, 0.2): radii 0.71…1.02 m, inside the PIW [0.545, 1.436]."""
    config = yaml.safe_load((root / "configs" / "example2.yaml").read_text())
    config["robot"]["urdf"] = str(root / "robots" / "spatial_3dof.urdf")
    config["path"] = {"start": [1.0, 0.0, 0.0], "end": [0.0, 1.0, 0.2], "duration": 200.0}
    file = tmp_path / "piw.yaml"
    file.write_text(yaml.safe_dump(config))
    return Problem.from_config(load_config(file))


def test_path_in_the_piw_meets_no_ds_from_random_attitudes(root, tmp_path, monkeypatch):
    monkeypatch.setattr(
        workspace_spatial, "GRID_LINES", 512
    )  # the shells at a coarser grid: this test is about the path
    problem = piw_problem(root, tmp_path)
    workspace = spatial_workspace(problem)
    assert not workspace.path_in_pdw and "stays in the PIW" in workspace.statement
    assert workspace.piw[1][0] < workspace.path_radius[0] and workspace.path_radius[1] < workspace.piw[1][1]
    rng = np.random.default_rng(3)
    for quaternion in rng.normal(size=(3, 4)):
        quaternion /= np.linalg.norm(quaternion)
        result = problem.follow_from_attitude(quaternion)
        assert result.reached and result.singular_point is None
        assert np.all(np.sign(result.measures) == np.sign(result.measures[0]))


def test_redundant_arm_reports_the_margin_shells(root, monkeypatch):
    """The UR5 on its spacecraft (6 joints, 3-row task): the locus is manipulability = |S0|, said in the note."""
    monkeypatch.setattr(workspace_spatial, "GRID_LINES", 128)
    problem = Problem.from_config(load_config(root / "configs" / "ur5_spacecraft.yaml"))
    level = abs(problem.follower.margin)
    workspace = spatial_workspace(problem)
    assert workspace.level == level and "margin" in workspace.note and workspace.measure == "manipulability"
    locus, _, method = workspace_spatial.sample_locus(problem, level)
    assert "brentq" in method and len(locus) > 10
    assert max(abs(problem.follower.measure(q) - level) for q in locus[:20]) < 1e-8
    assert workspace.reach[0] <= workspace.pdw[0][0] and workspace.pdw[-1][1] <= workspace.reach[1]


@pytest.mark.parametrize(
    "change, message",
    [
        (lambda c: c.update(momentum=[0.0, 0.0, 1.0]), "momentum: [0, 0, 0]"),
        (None, "handles position tasks"),
    ],
)
def test_bad_input_is_one_line_exit_2(root, tmp_path, change, message):
    if change is None:  # a pose task: the UR5 holding its orientation
        file = root / "configs" / "ur5_spacecraft_pose.yaml"
    else:
        config = yaml.safe_load((root / "configs" / "example2.yaml").read_text())
        config["robot"]["urdf"] = str(root / "robots" / "spatial_3dof.urdf")
        change(config)
        file = tmp_path / "bad.yaml"
        file.write_text(yaml.safe_dump(config))
    process = subprocess.run(
        [sys.executable, "-m", "ffsr_pin", "workspace", str(file)],
        capture_output=True,
        text=True,
        timeout=120,
        cwd=root,
    )
    assert process.returncode == 2
    lines = [line for line in process.stderr.splitlines() if "Warning" not in line and "check_urdf" not in line]
    assert len(lines) == 1 and lines[0].startswith("ffsr: error:") and message in lines[0], process.stderr
