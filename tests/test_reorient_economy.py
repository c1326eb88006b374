"""The economy of a reorientation (ffsr_pin.manoeuvre.economy): the objective chooses the manoeuvre, and ``effort``
is what the reported trajectory costs.

Each objective is checked against the other: the manoeuvre chosen by least joint travel travels less than the one
chosen by least torque, which needs less Σ∫τ² dt; both still reach the target inside every limit, end on the path's
start and give an admissible ``then``. ``effort`` is checked against the trapezoid rule on the CSV's own columns.
"""

from __future__ import annotations

import csv
import io

import numpy as np
import pytest

import ffsr_pin
from ffsr_pin.cli import main
from ffsr_pin.errors import InputValueError
from tests.test_least_travel import LEAST_TRAVEL_RAD  # the least travel found for any motion to that target

TARGET_DEG = 355.703107464
"""Example 1's recommended start (``ffsr plan configs/example1.yaml``), given so that no plan runs."""


@pytest.fixture(scope="module")
def runs(root) -> dict:
    study = ffsr_pin.load(root / "configs/example1.yaml")
    return {
        objective: study.reorient(from_theta0_deg=150.0, to_theta0_deg=TARGET_DEG, samples=401, objective=objective)
        for objective in ("travel", "torque")
    }


def test_each_objective_chooses_its_own_least_effort(runs):
    travel, torque = runs["travel"].to_json(), runs["torque"].to_json()
    assert travel["objective"] == "travel" and torque["objective"] == "torque"
    for out in (travel, torque):
        assert out["attitude_error_deg"] <= out["target"]["tolerance_deg"]
        assert out["joint_limit_violation"] == 0.0 and out["then"]["admissible"] is True
        np.testing.assert_allclose(out["end"]["ee"], [2.0, 0.0], atol=1e-6)
    assert travel["effort"]["joint_travel_rad"] < torque["effort"]["joint_travel_rad"]
    assert torque["effort"]["torque_squared_integral"] < travel["effort"]["torque_squared_integral"]


def test_the_travel_is_within_13_percent_of_the_least_of_any_joint_motion(runs):
    # 15.65 rad (16.84 before the economy, 20.94 where it starts): the least travel near the search's run,
    # with joint 2 inside one turn as the end state has it; the least-travel path winds it once (economy.py)
    travel = runs["travel"].to_json()["effort"]["joint_travel_rad"]
    assert travel <= 1.13 * LEAST_TRAVEL_RAD  # 15.72 rad: 4 coefficients per joint (15.90) fail it


def test_the_effort_is_the_integral_of_the_csv_columns(runs):
    for result in runs.values():
        stream = io.StringIO()
        result.write_csv(stream)
        rows = list(csv.DictReader(io.StringIO(stream.getvalue())))
        time_s = np.array([float(r["time_s"]) for r in rows])

        def integral(prefix: str, suffix: str, power: int) -> float:
            columns = [k for k in rows[0] if k.startswith(prefix) and k.endswith(suffix)]
            values = np.array([[abs(float(r[k])) ** power for k in columns] for r in rows])
            return float(np.sum(0.5 * (values[1:] + values[:-1]) * np.diff(time_s)[:, None]))

        effort = result.to_json()["effort"]
        assert effort["joint_travel_rad"] == pytest.approx(integral("qdot", "_rad_s", 1), rel=1e-9)
        assert effort["torque_squared_integral"] == pytest.approx(integral("tau", "_Nm", 2), rel=1e-9)


def test_an_unknown_objective_is_refused_in_one_line(root, capsys):
    study = ffsr_pin.load(root / "configs/example1.yaml")
    with pytest.raises(InputValueError) as refused:
        study.reorient(from_theta0_deg=150.0, to_theta0_deg=TARGET_DEG, objective="fuel")
    assert refused.value.option == "objective" and "travel, torque" in str(refused.value)
    with pytest.raises(SystemExit) as stopped:
        main(["reorient", str(root / "configs/example1.yaml"), "--objective", "fuel"])
    assert stopped.value.code == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "--objective" in err and "Traceback" not in err
