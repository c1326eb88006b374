"""``ffsr capture`` judges the approach against the actuators' limits even when no flag gives one.

The fault: a window a millisecond from now asked for 2,060 rad/s and 2.3e8 N m, and every (T, attitude) was called
admissible, as no ``--max-rate`` / ``--max-torque`` was given. Now each joint is bounded by its URDF ``<limit
velocity effort>`` (read here independently, by Pinocchio from the URDF), a flag replaces that bound, and the JSON's
``limits`` says what bounded the verdict (:mod:`ffsr_pin.model.actuators`).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
import yaml

from ffsr_pin.cli import main
from ffsr_pin.model.actuators import declared

ROOT = Path(__file__).resolve().parents[1]
URDF = ROOT / "robots" / "planar_2dof.urdf"
ARM = slice(6, None)


def urdf_limits() -> tuple[np.ndarray, np.ndarray]:
    model = pin.buildModelFromUrdf(str(URDF), pin.JointModelFreeFlyer())
    return np.asarray(model.velocityLimit)[ARM], np.asarray(model.effortLimit)[ARM]


def window_config(tmp_path: Path, window: list[float], samples: int) -> Path:
    data = yaml.safe_load((ROOT / "configs" / "example1_capture.yaml").read_text())
    data["robot"]["urdf"] = str(URDF)
    data["capture"].update(window=window, samples=samples)
    path = tmp_path / "capture.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def capture(capsys, config: Path, *flags) -> dict:
    status = main(["capture", str(config), "--attitudes", "4", "--no-progress", "--json", *map(str, flags)])
    out, err = capsys.readouterr()
    assert status == 0, err
    return json.loads(out)


def test_a_millisecond_window_is_not_admissible_at_the_rates_it_needs(capsys, tmp_path):
    velocity, effort = urdf_limits()
    assert np.all(velocity == 100.0) and np.all(effort == 1000.0)  # what the file declares
    config = window_config(tmp_path, [0.001, 0.002], 4)
    for flags in ((), ("--per-sample",)):  # the engine's peak rates and the per-sample follower's
        result = capture(capsys, config, *flags)
        assert result["capture_time"] is None
        assert all(not row["admissible"] and "max_rate" in row["reason"] for row in result["window"])
        assert result["limits"] == {
            "max_joint_rate": velocity.tolist(),
            "max_joint_torque": effort.tolist(),
            "rate_source": "urdf",
            "torque_source": "urdf",
        }
    # the flags replace the URDF's bounds: the same window then flies at far more than the URDF's rate
    result = capture(capsys, config, "--max-rate", "1e4", "--max-torque", "1e9")
    assert result["capture_time"] is not None and result["approach"]["max_joint_rate"] > velocity.max()
    assert result["limits"]["rate_source"] == result["limits"]["torque_source"] == "flag"
    assert result["limits"]["max_joint_rate"] == [1e4, 1e4]


def test_a_short_window_is_not_admissible_at_the_torques_it_needs(capsys, tmp_path):
    _, effort = urdf_limits()
    config = window_config(tmp_path, [0.05, 0.3], 3)
    result = capture(capsys, config)
    assert result["capture_time"] is None and "torque" in result["approach"]["stop_reason"]
    assert all(not row["admissible"] and "max_torque" in row["reason"] for row in result["window"])
    flown = capture(capsys, config, "--max-torque", "1e9")  # the rates are within the URDF's: only the torque failed
    assert flown["capture_time"] is not None and flown["limits"]["rate_source"] == "urdf"
    assert np.any(np.array(flown["approach"]["max_abs_torque"]) > effort)


def test_a_window_within_the_limits_is_admissible_and_stays_within_them(capsys, tmp_path):
    velocity, effort = urdf_limits()
    result = capture(capsys, window_config(tmp_path, [0.5, 3.0], 3))
    assert result["capture_time"] is not None and result["window_admissible_fraction"] == 1.0
    assert result["approach"]["max_joint_rate"] <= velocity.min()
    assert np.all(np.array(result["approach"]["max_abs_torque"]) <= effort)


def test_the_table_says_what_bounded_the_rates(capsys, tmp_path):
    config = window_config(tmp_path, [0.001, 0.002], 2)
    assert main(["capture", str(config), "--attitudes", "2", "--no-progress", "--max-torque", "5"]) == 0
    out = capsys.readouterr().out
    assert "|q̇| ≤ [100, 100] rad/s (the URDF <limit>), |τ| ≤ [5, 5] N m (--max-torque)" in out


@pytest.mark.parametrize(
    "urdf, expected",
    [
        ([np.finfo(float).max, 3.0], [np.inf, 3.0]),  # Pinocchio's value for a joint without <limit>
        ([0.0, -1.0], [np.inf, np.inf]),
        ([np.nan, np.inf], [np.inf, np.inf]),
    ],
)
def test_an_undeclared_limit_bounds_nothing(urdf, expected):
    assert declared(np.array(urdf)).tolist() == expected


def test_a_braking_of_the_configured_duration_is_judged_against_each_joints_urdf_effort(capsys, tmp_path):
    """Without --max-torque the braking lasts capture.braking_s; a joint whose URDF effort it breaks makes the
    braking's verdict false, naming the joint, and --max-torque gives the shortest braking within a limit instead."""
    baseline = capture(capsys, window_config(tmp_path, [20.0, 40.0], 4))
    peaks = np.array(baseline["after"]["max_abs_torque"])
    assert baseline["after"]["within_torque_limit"] and baseline["after"]["torque_bounds"] == [1000.0, 1000.0]
    weak = float(0.5 * peaks[1])  # joint 2's effort: half of what the braking needs (the approach needs less)
    text = URDF.read_text()
    at = text.rindex('effort="1000.0"')
    (tmp_path / "weak.urdf").write_text(text[:at] + f'effort="{weak!r}"' + text[at + len('effort="1000.0"') :])
    data = yaml.safe_load(window_config(tmp_path, [20.0, 40.0], 4).read_text())
    data["robot"]["urdf"] = str(tmp_path / "weak.urdf")
    (tmp_path / "weak.yaml").write_text(yaml.safe_dump(data))
    judged = capture(capsys, tmp_path / "weak.yaml")
    after = judged["after"]
    assert (
        judged["capture_time"] == baseline["capture_time"]
        and after["max_abs_torque"] == baseline["after"]["max_abs_torque"]
    )
    assert after["torque_bounds"] == [1000.0, weak] and after["within_torque_limit"] is False
    assert "joint2" in after["reason"] and "URDF <limit effort>" in after["reason"]
    within = capture(capsys, tmp_path / "weak.yaml", "--max-torque", weak)
    assert within["after"]["within_torque_limit"] and np.max(within["after"]["max_abs_torque"]) <= weak * (1 + 1e-6)
    assert within["after"]["braking_duration"] > baseline["after"]["braking_duration"]
