"""``ffsr reorient`` (ffsr_pin.manoeuvre): an arm-only manoeuvre that turns the base to an admissible start.

The base attitude the command reports is checked against an integration that shares nothing with the project's
momentum model: the angular momentum of the bodies from Pinocchio's ``computeCentroidalMomentum`` on a model
built here from the URDF, solved for the base velocity at each CSV sample, and integrated with numpy/scipy.
"""

from __future__ import annotations

import csv
import json

import numpy as np
import pinocchio as pin
import pytest
import yaml
from scipy.integrate import solve_ivp
from scipy.interpolate import CubicSpline

import ffsr_pin
from ffsr_pin.cli import main

EPS0 = ["0.2", "0.5", "0.3", "-0.7874"]


def run(capsys, *argv) -> tuple[int, str, str]:
    try:
        status = main(list(argv))
    except SystemExit as exit_:  # argparse's usage errors (status 2, one line)
        status = exit_.code
    captured = capsys.readouterr()
    return status, captured.out, captured.err


def run_json(capsys, *argv) -> dict:
    status, out, err = run(capsys, *argv, "--json", "--no-progress")
    assert status == 0, err
    return json.loads(out)


def read_csv(path) -> dict[str, np.ndarray]:
    with open(path, newline="") as stream:
        rows = list(csv.reader(stream))
    header, values = rows[0], np.array(rows[1:], dtype=float)
    return {name: values[:, i] for i, name in enumerate(header)}


# -- the independent integration ---------------------------------------------------------------------------------


def free_flyer_model(urdf):
    model = pin.buildModelFromUrdf(str(urdf), root_joint=pin.JointModelFreeFlyer())
    return model, model.createData()


def base_velocity_from_momentum(model, data, q_full, qdot, h_world, planar: bool) -> np.ndarray:
    """The base's angular velocity (base frame) for zero linear momentum and angular momentum h_world about the CM:
    the momentum is linear in v = [v0, ω0, q̇], so its columns come from unit base velocities."""

    def momentum(v):
        h = pin.computeCentroidalMomentum(model, data, q_full, v)
        return np.concatenate([h.linear, h.angular])

    v_arm = np.concatenate([np.zeros(6), qdot])
    offset = momentum(v_arm)
    columns = np.column_stack([momentum(np.concatenate([np.eye(6)[i], np.zeros(qdot.size)])) for i in range(6)])
    wanted = np.concatenate([np.zeros(3), h_world])
    if planar:  # unknowns v0x, v0y, ω0z; equations p_x = p_y = 0, h_z
        rows, cols = [0, 1, 5], [0, 1, 5]
        base = np.zeros(6)
        base[cols] = np.linalg.solve(columns[np.ix_(rows, cols)], wanted[rows] - offset[rows])
    else:
        base = np.linalg.solve(columns, wanted - offset)
    return base[3:]


def full_configuration(model, quaternion, q) -> np.ndarray:
    return np.concatenate([np.zeros(3), quaternion, q])


def csv_arrays(table, n):
    t = table["time_s"]
    q = np.column_stack([table[f"q{i + 1}_rad"] for i in range(n)])
    qdot = np.column_stack([table[f"qdot{i + 1}_rad_s"] for i in range(n)])
    quat = np.column_stack([table[k] for k in ("e1", "e2", "e3", "n")])
    return t, q, qdot, quat


def independent_planar_angle(root, table, h_z: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """(θ0 integrated from the CSV's q(t), θ0 read from the CSV's quaternions), both unwrapped [rad]."""
    model, data = free_flyer_model(root / "robots/planar_2dof.urdf")
    t, q, qdot, quat = csv_arrays(table, 2)
    rate = np.array(
        [
            base_velocity_from_momentum(
                model, data, full_configuration(model, quat[k], q[k]), qdot[k], np.array([0, 0, h_z]), True
            )[2]
            for k in range(t.size)
        ]
    )
    reported = np.unwrap(2.0 * np.arctan2(quat[:, 2], quat[:, 3]))
    integrated = reported[0] + CubicSpline(t, rate).antiderivative()(t)
    return integrated, reported


def independent_spatial_attitude(root, table) -> tuple[np.ndarray, np.ndarray]:
    """(quaternions integrated from the CSV's q(t) with eq (9) written out here, the CSV's quaternions)."""
    model, data = free_flyer_model(root / "robots/spatial_3dof.urdf")
    return integrated_attitude(model, data, table, 3)


def integrated_attitude(model, data, table, joints: int) -> tuple[np.ndarray, np.ndarray]:
    """(quaternions integrated from the CSV's q(t) of a ``joints``-joint arm on the free-flyer ``model``, with
    ω0 from its centroidal momentum and eq (9) written out here; the CSV's quaternions)."""
    t, q, qdot, quat = csv_arrays(table, joints)
    omega = np.array(
        [
            base_velocity_from_momentum(
                model, data, full_configuration(model, quat[k], q[k]), qdot[k], np.zeros(3), False
            )
            for k in range(t.size)
        ]
    )
    spline = CubicSpline(t, omega, axis=0)

    def rhs(time, y):
        e, n = y[:3], y[3]
        w = spline(time)
        return np.concatenate([0.5 * (np.cross(e, w) + n * w), [-0.5 * e @ w]])

    solution = solve_ivp(rhs, (t[0], t[-1]), quat[0], t_eval=t, rtol=1e-10, atol=1e-12)
    return solution.y.T, quat


def angle_between(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    dots = np.abs(np.sum(a * b, axis=1)) / (np.linalg.norm(a, axis=1) * np.linalg.norm(b, axis=1))
    return 2.0 * np.arccos(np.clip(dots, -1.0, 1.0))


def _run_once(argv: list[str]) -> dict:
    """The command's JSON (a module fixture runs it once: the default target costs a plan)."""
    import contextlib
    import io

    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        status = main([*argv, "--json", "--no-progress"])
    assert status == 0
    return json.loads(out.getvalue())


# -- Example 1 -----------------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def example1_run(tmp_path_factory, root):
    folder = tmp_path_factory.mktemp("reorient1")
    csv_path = folder / "r1.csv"
    return _run_once(
        ["reorient", str(root / "configs/example1.yaml"), "--from-theta0", "150", "--csv", str(csv_path)]
    ), csv_path


def test_example1_from_150_ends_at_an_admissible_start(example1_run, root, plan_json):
    # θ0 = 150° at A meets the DS at C; the default target is the plan's recommended start
    study = ffsr_pin.load(root / "configs/example1.yaml")
    assert study.follow(theta0_deg=150.0).reached is False
    out = example1_run[0]
    assert out["from"]["theta0_deg"] == pytest.approx(150.0)
    recommended = plan_json("example1")["recommended"]  # ffsr plan's, the session's one run
    assert out["target"]["theta0_deg"] == pytest.approx(recommended["theta0_deg"])
    assert out["target"]["tolerance_deg"] == pytest.approx(min(1.0, recommended["robustness_deg"] / 10.0))
    assert out["attitude_error_deg"] <= out["target"]["tolerance_deg"]
    assert (
        abs((out["end"]["theta0_deg"] - out["target"]["theta0_deg"] + 180.0) % 360.0 - 180.0)
        <= out["target"]["tolerance_deg"]
    )
    # at rest at A on the configured branch: q_end is the IK solution at A for the target attitude
    target = np.array(out["target"]["quaternion"])
    np.testing.assert_allclose(out["end"]["q"], study.problem.start_joint_angles(target), atol=1e-9)
    assert out["end"]["q"][1] > 0.0  # the paper's elbow branch q2 > 0
    np.testing.assert_allclose(out["end"]["ee"], [2.0, 0.0], atol=1e-6)
    assert out["joint_limit_violation"] == 0.0
    assert out["momentum_drift"] < 1e-9
    assert out["coefficients"] >= 2 and out["duration"] == pytest.approx(10.0)
    then = out["then"]
    assert then["admissible"] is True and then["reached"] is True
    assert then["min_abs_measure"] >= 5.0 and then["stop_fraction"] == pytest.approx(1.0)
    np.testing.assert_allclose(then["end"]["ee"], [-1.0, 1.5], atol=1e-6)
    for key in (
        "from",
        "target",
        "end",
        "attitude_error_deg",
        "duration",
        "coefficients",
        "max_abs_joint_rate",
        "max_abs_torque",
        "joint_limit_violation",
        "momentum_drift",
        "then",
    ):
        assert key in out


def test_example1_csv_attitude_agrees_with_an_independent_integration(example1_run, root):
    table = read_csv(example1_run[1])
    for column in (
        "time_s",
        "q1_rad",
        "q2_rad",
        "qdot1_rad_s",
        "qdot2_rad_s",
        "e1",
        "e2",
        "e3",
        "n",
        "tau1_Nm",
        "tau2_Nm",
    ):
        assert column in table
    integrated, reported = independent_planar_angle(root, table)
    assert np.max(np.abs(integrated - reported)) < 1e-6
    assert abs(reported[-1] - reported[0]) > np.radians(30.0)  # the base really turned
    # starts and ends at rest
    for i in (1, 2):
        rates = table[f"qdot{i}_rad_s"]
        # q̇(0) = q̇(T) = 0 by construction: at τ = 1 the trajectory gives its end state's own rate, not the power
        # series' cancelling sum (a few 1e-12 rad/s with K = 4)
        assert rates[0] == 0.0 and abs(rates[-1]) < 1e-12
        assert abs(table[f"tau{i}_Nm"][0]) < 1e-9 and abs(table[f"tau{i}_Nm"][-1]) < 1e-9


@pytest.fixture(scope="module")
def example1_150_to_10(root) -> dict:
    """``ffsr reorient configs/example1.yaml --from-theta0 150 --to-theta0 10 --json``, which two tests read."""
    return _run_once(["reorient", str(root / "configs/example1.yaml"), "--from-theta0", "150", "--to-theta0", "10"])


def test_the_rate_limit_sets_the_duration(capsys, root, example1_150_to_10):
    free = example1_150_to_10
    limited = run_json(
        capsys,
        "reorient",
        str(root / "configs/example1.yaml"),
        "--from-theta0",
        "150",
        "--to-theta0",
        "10",
        "--max-rate",
        "0.5",
    )
    assert max(limited["max_abs_joint_rate"]) <= 0.5 * (1 + 1e-6)
    assert max(limited["max_abs_joint_rate"]) == pytest.approx(0.5, rel=1e-3)  # the shortest duration within the limit
    assert limited["duration"] == pytest.approx(free["duration"] * max(free["max_abs_joint_rate"]) / 0.5, rel=1e-6)
    assert limited["attitude_error_deg"] <= limited["target"]["tolerance_deg"] and limited["then"]["admissible"]
    torque = run_json(
        capsys,
        "reorient",
        str(root / "configs/example1.yaml"),
        "--from-theta0",
        "150",
        "--to-theta0",
        "10",
        "--max-torque",
        "5",
    )
    assert max(torque["max_abs_torque"]) <= 5.0 * (1 + 1e-6)


def test_from_given_joint_angles(capsys, root):
    out = run_json(
        capsys,
        "reorient",
        str(root / "configs/example1.yaml"),
        "--from-theta0",
        "150",
        "--from-q",
        "-3.0",
        "1.2",
        "--to-theta0",
        "355.7",
        "--tolerance-deg",
        "0.5",
    )
    assert out["from"]["q"] == [-3.0, 1.2]
    assert out["target"]["tolerance_deg"] == 0.5 and out["attitude_error_deg"] <= 0.5
    assert out["then"]["admissible"] is True


# -- Example 2 -----------------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def example2_run(tmp_path_factory, root):
    folder = tmp_path_factory.mktemp("reorient2")
    csv_path = folder / "r2.csv"
    return _run_once(
        ["reorient", str(root / "configs/example2.yaml"), "--from-quat", *EPS0, "--csv", str(csv_path)]
    ), csv_path


def test_example2_from_the_singular_attitude_ends_at_an_admissible_start(example2_run, root, plan_json):
    study = ffsr_pin.load(root / "configs/example2.yaml")
    start = np.array([float(x) for x in EPS0])
    assert study.follow(quaternion=start).reached is False  # meets the DS at C (paper Fig. 9)
    out = example2_run[0]
    recommended = np.array(plan_json("example2")["recommended"]["initial_quaternion"])  # ffsr plan's
    target = np.array(out["target"]["quaternion"])
    assert (
        min(
            np.max(np.abs(target - recommended)),
            np.max(np.abs(target + recommended)),
        )
        < 1e-9
    )
    assert "theta0_deg" not in out["target"]
    radius = plan_json("example2")["recommended"]["robustness_deg"]  # the default tolerance is the plan's radius's
    assert out["target"]["tolerance_deg"] == pytest.approx(min(1.0, radius / 10.0))
    assert out["attitude_error_deg"] <= out["target"]["tolerance_deg"] <= 1.0
    np.testing.assert_allclose(out["end"]["q"], study.problem.start_joint_angles(target), atol=1e-9)
    np.testing.assert_allclose(out["end"]["ee"], [1.0, 0.0, 0.0], atol=1e-6)
    assert out["joint_limit_violation"] == 0.0 and out["momentum_drift"] < 1e-9
    then = out["then"]
    assert then["admissible"] is True and abs(then["min_abs_measure"]) >= 5.0


def test_example2_csv_attitude_agrees_with_an_independent_integration(example2_run, root):
    integrated, reported = independent_spatial_attitude(root, read_csv(example2_run[1]))
    assert np.max(angle_between(integrated, reported)) < 1e-6
    assert angle_between(reported[:1], reported[-1:])[0] > np.radians(30.0)


# -- non-zero momentum -----------------------------------------------------------------------------------------------


def test_non_zero_momentum(tmp_path, root):
    raw = yaml.safe_load((root / "configs/example1.yaml").read_text())
    raw["momentum"] = [0.0, 0.0, 5.0]
    study = ffsr_pin.load(raw, folder=root / "configs")
    result = study.reorient(from_theta0_deg=150.0, to_theta0_deg=10.0)
    out = result.to_json()
    assert out["momentum"] == [0.0, 0.0, 5.0]
    assert out["attitude_error_deg"] <= out["target"]["tolerance_deg"]
    assert out["momentum_drift"] < 1e-8
    np.testing.assert_allclose(out["end"]["ee"], [2.0, 0.0], atol=1e-6)
    np.testing.assert_allclose(out["end"]["q"], study.problem.start_joint_angles(result.target_quaternion), atol=1e-9)
    assert out["then"]["start"]["fraction"] == pytest.approx(0.0, abs=1e-6)
    # the momentum turns the base even where the arm is still: the independent integration with h_z = 5
    csv_path = tmp_path / "h.csv"
    with open(csv_path, "w", newline="") as stream:
        result.write_csv(stream)
    integrated, reported = independent_planar_angle(root, read_csv(csv_path), h_z=5.0)
    assert np.max(np.abs(integrated - reported)) < 1e-6


def test_the_api_returns_what_the_cli_prints(root, example1_150_to_10):
    study = ffsr_pin.load(root / "configs/example1.yaml")
    mine = study.reorient(from_theta0_deg=150.0, to_theta0_deg=10.0).to_json()
    printed = example1_150_to_10
    assert (
        mine["coefficients"] == printed["coefficients"] and mine["then"]["admissible"] == printed["then"]["admissible"]
    )
    np.testing.assert_allclose(mine["end"]["quaternion"], printed["end"]["quaternion"], atol=1e-12)


def test_the_table_and_the_plot(capsys, tmp_path, root):
    plot = tmp_path / "r.png"
    status, out, err = run(
        capsys,
        "reorient",
        str(root / "configs/example1.yaml"),
        "--from-theta0",
        "150",
        "--to-theta0",
        "10",
        "--plot",
        str(plot),
    )
    assert status == 0, err
    assert "ADMISSIBLE" in out and "not modelled: self-collision" in out
    assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "ffsr reorient:" in err  # progress lines
    status, _, err = run(
        capsys,
        "reorient",
        str(root / "configs/example1.yaml"),
        "--from-theta0",
        "150",
        "--to-theta0",
        "10",
        "--plot",
        str(plot),
    )
    assert status == 2 and "--force" in err


# -- bad input ---------------------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "args, words",
    [
        (["--tolerance-deg", "0"], "positive"),
        (["--tolerance-deg", "-1"], "positive"),
        (["--from-q", "0.1"], "--from-q"),
        (["--from-q", "0.1", "0.2", "0.3"], "--from-q"),
        (["--from-q", "150", "1.0"], "joint limits"),
        (["--from-quat", "1", "1", "1", "1"], "norm"),
        (["--to-quat", "0", "0", "0.5", "0.5"], "norm"),
        (["--duration", "1", "--max-rate", "0.01"], "rate limit binds"),
    ],
)
def test_bad_input_is_one_line_and_status_2(capsys, root, args, words):
    extra = ([] if "--to-quat" in args else ["--to-theta0", "10"]) + (
        [] if "--from-quat" in args else ["--from-theta0", "150"]
    )
    status, out, err = run(capsys, "reorient", str(root / "configs/example1.yaml"), *extra, *args, "--no-progress")
    assert status == 2 and out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("ffsr: error:") and words in lines[0], err


def test_no_manoeuvre_within_the_limits_says_what_to_relax(capsys, root):
    status, _, err = run(
        capsys,
        "reorient",
        str(root / "configs/example1.yaml"),
        "--from-theta0",
        "150",
        "--to-theta0",
        "10",
        "--duration",
        "2",
        "--max-torque",
        "1",
        "--no-progress",
    )
    assert (
        status == 2 and "torque limit binds" in err and "longer duration" in err and len(err.strip().splitlines()) == 1
    )


def test_a_search_out_of_time_is_one_line_naming_the_budget(capsys, root, monkeypatch):
    from ffsr_pin.manoeuvre import search

    monkeypatch.setattr(search, "SEARCH_BUDGET_S", 0.0)
    status, out, err = run(
        capsys,
        "reorient",
        str(root / "configs/example1.yaml"),
        "--from-theta0",
        "150",
        "--to-theta0",
        "10",
        "--no-progress",
    )
    lines = err.strip().splitlines()
    assert status == 2 and out == "" and len(lines) == 1, err
    assert "stopped at its 0 s budget" in lines[0] and "relax the tolerance" in lines[0]


def test_ctrl_c_stops_a_long_search_cleanly(root, tmp_path):
    import os
    import signal
    import subprocess
    import sys

    csv_path = tmp_path / "never.csv"
    env = dict(os.environ, PYTHONPATH=str(root))
    process = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "ffsr_pin",
            "reorient",
            str(root / "configs/example2.yaml"),
            "--from-quat",
            *EPS0,
            "--to-quat",
            "-0.4624",
            "0.3305",
            "-0.3135",
            "-0.7607",
            "--tolerance-deg",
            "1e-12",
            "--csv",
            str(csv_path),
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=tmp_path,
        env=env,
    )
    first = process.stderr.readline()  # the search's first progress line: past the imports, inside the search
    assert "coefficients per joint" in first, first  # (the search is fast now: a fixed sleep could outlast it)
    process.send_signal(signal.SIGINT)
    out, err = process.communicate(timeout=60)
    err = first + err
    assert process.returncode == 130, err
    assert err.strip().splitlines()[-1] == "ffsr: interrupted"
    assert "Traceback" not in err and out == ""
    assert list(tmp_path.iterdir()) == []  # no output file, no temporary file left


# -- pointing cones ------------------------------------------------------------------------------------------------


def _with_cone(root, centre_deg: float, within_deg: float, base: str = "configs/example1.yaml") -> dict:
    """``base`` with a keep-in cone on the base x axis: within ``within_deg`` of the inertial direction at ``centre_deg``."""
    config = yaml.safe_load((root / base).read_text())
    c = np.radians(centre_deg)
    config["pointing"] = [
        {
            "name": "antenna",
            "body_axis": [1, 0],
            "toward": [float(np.cos(c)), float(np.sin(c))],
            "within_deg": within_deg,
        }
    ]
    return config


def test_a_planar_manoeuvre_keeps_the_base_inside_the_cone(root):
    # Example 1 from θ0 = 150° to 100°: without a cone the least-travel manoeuvre swings the base above 155° on the
    # way. A keep-in cone allowing θ0 in [95°, 155°] (both ends 5° inside) must hold all the way: the search's
    # penalty finds a loop that keeps it, and the economy keeps it too.
    plain = ffsr_pin.load(root / "configs/example1.yaml").reorient(
        from_theta0_deg=150.0, to_theta0_deg=100.0, samples=201
    )
    theta0 = np.degrees(np.unwrap([2.0 * np.arctan2(q[2], q[3]) for q in plain.trajectory.quaternions]))
    assert theta0.max() > 155.0  # the plain manoeuvre would break the cone
    study = ffsr_pin.load(_with_cone(root, 125.0, 30.0), folder=root / "configs")
    result = study.reorient(from_theta0_deg=150.0, to_theta0_deg=100.0, samples=201)
    payload = result.to_json()
    assert [p["name"] for p in payload["pointing"]] == ["antenna"]
    assert payload["pointing"][0]["min_margin_deg"] >= 0.0
    assert payload["attitude_error_deg"] <= payload["target"]["tolerance_deg"]
    # independently of the reported summary: the angle of the base x axis from the cone's direction, sample by sample
    theta0 = np.degrees(np.unwrap([2.0 * np.arctan2(q[2], q[3]) for q in result.trajectory.quaternions]))
    assert (
        np.all(np.abs(theta0 - 125.0) <= 30.0)
        and theta0[0] == pytest.approx(150.0)
        and theta0[-1] == pytest.approx(100.0, abs=1.0)
    )
    assert np.min(result.pointing_margins) == pytest.approx(payload["pointing"][0]["min_margin_deg"])


@pytest.mark.parametrize(
    "flags, words",
    [
        (["--from-theta0", "150", "--to-theta0", "60"], "target attitude"),
        (["--from-theta0", "60", "--to-theta0", "120"], "start attitude"),
    ],
)
def test_a_target_or_start_outside_a_cone_is_one_line_naming_it(capsys, root, tmp_path, flags, words):
    path = tmp_path / "cone.yaml"
    config = _with_cone(root, 135.0, 35.0)
    config["robot"]["urdf"] = str((root / "robots/planar_2dof.urdf").resolve())
    path.write_text(yaml.safe_dump(config))
    status, out, err = run(capsys, "reorient", str(path), *flags, "--no-progress")
    assert status == 2 and out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and words in lines[0] and "antenna" in lines[0] and "pointing limit" in lines[0], err


# -- the UR5 spacecraft: a 30° turn about base z inside an antenna's keep-in cone ----------------------------------


def test_ur5_turns_30_degrees_inside_its_antenna_cone(capsys, tmp_path, root):
    # configs/ur5_spacecraft_pointing.yaml starts with the base turned −30° about z; its antenna (base x) must stay
    # within 20° of a direction halfway, so both ends are 5° inside the cone and the base may not wobble out of it
    config = root / "configs/ur5_spacecraft_pointing.yaml"
    csv_path = tmp_path / "ur5.csv"
    out = run_json(capsys, "reorient", str(config), "--to-quat", "0", "0", "0", "1", "--csv", str(csv_path))
    assert out["turn_deg"] == pytest.approx(30.0, abs=1e-4)
    assert out["attitude_error_deg"] <= out["target"]["tolerance_deg"]
    assert [p["name"] for p in out["pointing"]] == ["antenna"] and out["pointing"][0]["min_margin_deg"] >= 0.0
    assert out["joint_limit_violation"] == 0.0 and out["momentum_drift"] < 1e-9
    assert out["then"]["admissible"] is True
    study = ffsr_pin.load(config)
    np.testing.assert_allclose(
        out["end"]["q"], study.problem.start_joint_angles(np.array([0.0, 0.0, 0.0, 1.0])), atol=1e-9
    )
    table = read_csv(csv_path)
    t, q, qdot, quat = csv_arrays(table, 6)
    # inside the URDF's joint limits at every sample
    model = study.problem.robot.model
    assert np.all(q >= model.lowerPositionLimit[7:]) and np.all(q <= model.upperPositionLimit[7:])
    # the antenna's angle from its inertial direction, from the CSV's quaternions with scipy's rotations
    from scipy.spatial.transform import Rotation

    cone = yaml.safe_load(config.read_text())["pointing"][0]
    axis = Rotation.from_quat(quat).apply(cone["body_axis"])
    toward = np.asarray(cone["toward"]) / np.linalg.norm(cone["toward"])
    angle = np.degrees(np.arccos(np.clip(axis @ toward, -1.0, 1.0)))
    assert np.all(angle <= cone["within_deg"]) and angle[0] == pytest.approx(15.0, abs=1e-3)
    # the base attitude integrated here from the CSV's q(t): Pinocchio's centroidal momentum of the composed model
    # solved for ω0, eq (9) written out (not the project's D, Dq or its integrators)
    integrated, quat = integrated_attitude(model, model.createData(), table, 6)
    assert np.max(angle_between(integrated, quat)) < 1e-6
    assert angle_between(quat[:1], quat[-1:])[0] == pytest.approx(
        np.radians(30.0), abs=np.radians(out["target"]["tolerance_deg"])
    )


# -- the search's fixed-step integrator against the accurate one --------------------------------------------------


@pytest.mark.parametrize(
    "config, momentum",
    [
        ("configs/ur5_spacecraft_pointing.yaml", [0.0, 0.0, 0.0]),
        ("configs/ur5_spacecraft_pointing.yaml", [0.3, -0.2, 1.0]),
        ("configs/example1.yaml", [0.0, 0.0, 5.0]),
    ],
)
def test_the_batched_integration_agrees_with_the_accurate_one(root, config, momentum):
    from ffsr_pin.manoeuvre.attitude import integrate_attitude
    from ffsr_pin.manoeuvre.batched_attitude import BatchedAttitude
    from ffsr_pin.manoeuvre.trajectory import JointTrajectory

    raw = yaml.safe_load((root / config).read_text())
    raw["momentum"] = momentum
    problem = ffsr_pin.load(raw, folder=root / "configs").problem
    follower = problem.follower
    start = problem.attitude()
    q_from = problem.start_joint_angles(start)
    q_end = q_from + 0.3
    count, duration = 3, 12.0
    C = np.random.default_rng(7).normal(scale=1.5, size=(4, q_from.size * count))
    batch = BatchedAttitude(
        follower.robot, q_from, q_end, count, duration, start, np.asarray(momentum, dtype=float)
    ).solve(C)
    for row in (0, 3):  # the first and the last candidate of the batch, each against its own accurate integration
        joints = JointTrajectory.make(q_from, q_end, C[row], duration)
        solution = integrate_attitude(follower, joints, start, np.asarray(momentum, dtype=float), dense=True)
        accurate = solution.sol(batch.times).T
        assert np.max(angle_between(batch.quaternions[row], accurate)) < 1e-6
        np.testing.assert_allclose(batch.joint_angles[row], joints.position(batch.times), atol=1e-12)
    assert (
        np.max(angle_between(batch.quaternions[0], batch.quaternions[0][:1].repeat(batch.times.size, 0))) > 0.01
    )  # it turned


def test_the_joint_family_ends_in_the_given_moving_state(root):
    # the end rate and acceleration terms (quintic Hermite) against finite differences of q(t), and the batched
    # integrator of such a family against the accurate one (the search and the reported numbers must agree)
    from ffsr_pin.manoeuvre.attitude import integrate_attitude
    from ffsr_pin.manoeuvre.batched_attitude import BatchedAttitude
    from ffsr_pin.manoeuvre.trajectory import EndState, JointTrajectory

    problem = ffsr_pin.load(root / "configs/example1.yaml").problem
    start = problem.attitude()
    q_from = problem.start_joint_angles(start)
    end = EndState(q_from + 0.4, np.array([0.05, -0.03]), np.array([0.002, 0.004]))
    C = np.random.default_rng(3).normal(scale=0.5, size=(2, q_from.size * 2))
    joints = JointTrajectory.make(q_from, end, C[1], 12.0)
    np.testing.assert_allclose(joints.position(0.0), q_from, atol=1e-12)
    np.testing.assert_allclose(joints.velocity(0.0), 0.0, atol=1e-12)
    np.testing.assert_allclose(joints.acceleration(0.0), 0.0, atol=1e-12)
    np.testing.assert_allclose(joints.position(12.0), end.q, atol=1e-12)
    np.testing.assert_allclose(joints.velocity(12.0), end.rate, atol=1e-12)
    np.testing.assert_allclose(joints.acceleration(12.0), end.acceleration, atol=1e-12)
    # at t = T those are the end state's own values; one ulp earlier the power series gives them too
    just_before = np.nextafter(12.0, 0.0)
    np.testing.assert_allclose(joints.position(just_before), end.q, atol=1e-12)
    np.testing.assert_allclose(joints.velocity(just_before), end.rate, atol=1e-12)
    np.testing.assert_allclose(joints.acceleration(just_before), end.acceleration, atol=1e-12)
    h = 1e-4
    for t in (1.0, 6.5, 11.9):
        np.testing.assert_allclose(
            joints.velocity(t), (joints.position(t + h) - joints.position(t - h)) / (2 * h), atol=1e-7
        )
    momentum = np.array([0.0, 0.0, 5.0])
    batch = BatchedAttitude(problem.follower.robot, q_from, end, 2, 12.0, start, momentum).solve(C)
    np.testing.assert_allclose(batch.joint_angles[1], joints.position(batch.times), atol=1e-12)
    accurate = integrate_attitude(problem.follower, joints, start, momentum, dense=True).sol(batch.times).T
    assert np.max(angle_between(batch.quaternions[1], accurate)) < 1e-6
    for t in (0.0, 3.7, 12.0):  # the right-hand side's (q, q̇) is the power series' value at t
        q, qdot = joints.state(t)
        np.testing.assert_allclose(q, joints.position(np.nextafter(t, 0.0) if t else t), atol=1e-12)
        np.testing.assert_allclose(qdot, joints.velocity(np.nextafter(t, 0.0) if t else t), atol=1e-12)


def test_eq_1s_small_solve_is_numpys():
    # the base rate's 3×3 (and planar 1×1) solve of ⁰D ω = b by the adjugate, against numpy's LU, on inertias of
    # condition up to 1e6 (⁰D is symmetric positive definite)
    from ffsr_pin.model.linalg import solve_small

    rng = np.random.default_rng(7)
    for condition in (1.0, 1e3, 1e6):
        Q = np.linalg.qr(rng.normal(size=(3, 3)))[0]
        D = Q @ np.diag([1.0, np.sqrt(condition), condition]) @ Q.T
        b = rng.normal(size=3)
        expected = np.linalg.solve(D, b)
        np.testing.assert_allclose(solve_small(D, b), expected, rtol=0, atol=1e-13 * condition * np.abs(expected).max())
    np.testing.assert_allclose(solve_small(np.array([[2.5]]), np.array([1.0])), [0.4], rtol=1e-15)
    two = np.array([[2.0, 1.0], [1.0, 3.0]])  # any other size: numpy's
    np.testing.assert_allclose(solve_small(two, np.array([1.0, 2.0])), np.linalg.solve(two, [1.0, 2.0]), rtol=1e-15)
    with pytest.raises(np.linalg.LinAlgError):  # a singular 3×3 as numpy says it, not a ZeroDivisionError
        solve_small(np.ones((3, 3)), np.ones(3))
