"""A reorientation within each joint's URDF ``<limit velocity effort>`` (ffsr_pin.model.actuators), as a capture.

Without --max-rate and --max-torque the URDF bounds every joint: a manoeuvre that breaks a bound in the default
duration is the same path retimed (zero momentum: its coefficients unchanged, its duration the shortest that meets
them all, by the 1/T and 1/T² scalings), a given --duration that breaks one is refused naming the joint, and a flag
replaces the URDF's bound as before.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import yaml

from ffsr_pin.cli import main
from ffsr_pin.model.actuators import ActuatorLimits

RATE, EFFORT = 1.5, 60.0
"""The slow arm's URDF bounds [rad/s], [N m]: below Example 1's manoeuvre from 150° in 10 s (about 2.17 rad/s and
94 N m at joint 1), above what the same path needs in 15 s."""


def slow_example1(root: Path, folder: Path, momentum: float = 0.0, rate: float = RATE) -> Path:
    urdf = (root / "robots" / "planar_2dof.urdf").read_text()
    assert urdf.count('effort="1000.0" velocity="100.0"') == 2
    (folder / "slow.urdf").write_text(
        urdf.replace('effort="1000.0" velocity="100.0"', f'effort="{EFFORT}" velocity="{rate}"')
    )
    config = yaml.safe_load((root / "configs" / "example1.yaml").read_text())
    config["robot"]["urdf"] = str(folder / "slow.urdf")
    config["momentum"] = [0.0, 0.0, momentum]
    path = folder / "slow.yaml"
    path.write_text(yaml.safe_dump(config))
    return path


def reorient(capsys, config: Path, *extra: str) -> tuple[int, dict | None, str]:
    capsys.readouterr()
    status = main(["reorient", str(config), "--from-theta0", "150", "--no-progress", "--json", *extra])
    out, err = capsys.readouterr()
    return status, (json.loads(out) if status == 0 else None), err


@pytest.fixture(scope="module")
def unbounded(root):
    """Example 1's default manoeuvre from 150° (its URDF's bounds, 100 rad/s and 1000 N m, do not bind)."""
    import contextlib
    import io

    out = io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(io.StringIO()):
        assert (
            main(["reorient", str(root / "configs/example1.yaml"), "--from-theta0", "150", "--no-progress", "--json"])
            == 0
        )
    return json.loads(out.getvalue())


def test_the_urdf_limits_retime_the_same_path_to_the_shortest_duration_that_meets_them(
    capsys, root, tmp_path, unbounded
):
    status, slow, err = reorient(capsys, slow_example1(root, tmp_path))
    assert status == 0, err
    assert slow["limits"]["rate_source"] == slow["limits"]["torque_source"] == "urdf"
    assert (slow["limits"]["duration_from"], unbounded["limits"]["duration_from"]) == ("urdf", "path")
    assert slow["limits"]["max_joint_rate"] == [RATE, RATE] and slow["limits"]["max_joint_torque"] == [EFFORT, EFFORT]
    # the same joint path (zero momentum: its coefficients), retimed by the independent scalings of the peaks at 10 s
    assert slow["coefficients"] == unbounded["coefficients"]
    rates, torques = np.array(unbounded["max_abs_joint_rate"]), np.array(unbounded["max_abs_torque"])
    expected = unbounded["duration"] * max(np.max(rates / RATE), np.sqrt(np.max(torques / EFFORT)))
    assert expected > unbounded["duration"]
    assert slow["duration"] == pytest.approx(expected, rel=1e-8)
    assert np.max(slow["max_abs_joint_rate"]) <= RATE * (1 + 1e-6)
    assert np.max(slow["max_abs_torque"]) <= EFFORT * (1 + 1e-6)
    assert np.array(slow["max_abs_joint_rate"]) == pytest.approx(
        rates * unbounded["duration"] / slow["duration"], rel=1e-6
    )
    assert slow["attitude_error_deg"] <= slow["target"].get("tolerance_deg", 1.0) and slow["then"]["admissible"]


def test_a_given_duration_that_breaks_a_urdf_limit_is_refused_naming_the_joint(capsys, root, tmp_path):
    status, _, err = reorient(capsys, slow_example1(root, tmp_path), "--duration", "10")
    lines = err.strip().splitlines()
    assert status == 2 and len(lines) == 1, err
    assert "joint1" in lines[0] and "its URDF <limit effort>" in lines[0] and "longer duration" in lines[0], err
    assert "raise the max" not in lines[0]  # a URDF bound is the hardware's: not one to raise


def test_a_flag_replaces_the_urdf_bound_and_the_other_bound_stays_the_urdfs(capsys, root, tmp_path, unbounded):
    config = slow_example1(root, tmp_path)
    rates, torques = np.array(unbounded["max_abs_joint_rate"]), np.array(unbounded["max_abs_torque"])
    status, both, err = reorient(capsys, config, "--max-rate", "5", "--max-torque", "1000")
    assert status == 0, err
    assert both["limits"]["rate_source"] == both["limits"]["torque_source"] == "flag"
    assert both["limits"]["duration_from"] == "flags"
    assert both["limits"]["max_joint_rate"] == [5.0, 5.0]
    # the flags' shortest duration, under what the URDF's 1.5 rad/s and 60 N m would allow
    shortest = unbounded["duration"] * max(np.max(rates / 5.0), np.sqrt(np.max(torques / 1000.0)))
    assert both["duration"] == pytest.approx(shortest, rel=1e-6) and shortest < unbounded["duration"]
    status, rate_only, err = reorient(capsys, config, "--max-rate", "5")
    assert status == 0, err
    assert (rate_only["limits"]["rate_source"], rate_only["limits"]["torque_source"]) == ("flag", "urdf")
    expected = unbounded["duration"] * max(np.max(rates / 5.0), np.sqrt(np.max(torques / EFFORT)))
    assert rate_only["duration"] == pytest.approx(expected, rel=1e-6)
    assert np.max(rate_only["max_abs_torque"]) <= EFFORT * (1 + 1e-6)


def test_with_momentum_the_manoeuvre_is_planned_again_in_a_longer_duration(capsys, root, tmp_path):
    """Under momentum the drift depends on T, so the retry is planned again, lengthened while a bound still binds
    (velocity 1 rad/s: the first retry's 24.9 s still needed 1.08 rad/s), as the flag's own search does."""
    status, slow, err = reorient(capsys, slow_example1(root, tmp_path, momentum=2.0, rate=1.0))
    assert status == 0, err
    assert slow["duration"] > 10.0 and slow["limits"]["rate_source"] == "urdf"
    assert np.all(np.array(slow["max_abs_joint_rate"]) <= 1.0 * (1 + 1e-6))
    assert np.all(np.array(slow["max_abs_torque"]) <= EFFORT * (1 + 1e-6))
    assert slow["then"]["admissible"]


def test_a_retimed_manoeuvre_that_ends_beyond_the_tolerance_is_refused():
    """The same path retimed ends where the accurate integration of the retimed motion takes it (a few 1e-10°
    from the anchored end): beyond the tolerance, a refusal naming the retiming, not a silent miss."""
    from ffsr_pin.errors import ManoeuvreNotFound
    from ffsr_pin.manoeuvre.refusals import raise_if_retimed_misses
    from ffsr_pin.model import attitude as att

    target = att.planar_quaternion(np.radians(355.7))
    off = att.planar_quaternion(np.radians(355.7 + 3e-10))
    raise_if_retimed_misses(target, off, 1e-9, 14.46)  # within: nothing
    with pytest.raises(ManoeuvreNotFound, match="retimed to 14.46 s .* beyond the tolerance of 1e-10°"):
        raise_if_retimed_misses(target, off, 1e-10, 14.46)


def test_a_tolerance_tighter_than_the_polish_reaches_is_one_line(capsys, root, tmp_path):
    """Once an internal error: the economised best (one more coefficient per joint) padded into the next basis."""
    status, _, err = reorient(capsys, slow_example1(root, tmp_path), "--tolerance-deg", "1e-12")
    lines = err.strip().splitlines()
    assert status == 2 and len(lines) == 1 and "relax the tolerance" in lines[0] and "internal" not in err, err


def test_the_duration_that_meets_every_bound_scales_rates_as_one_over_t_and_torques_as_its_square():
    limits = ActuatorLimits(np.array([1.0, np.inf]), np.array([np.inf, 4.0]), "urdf", "urdf")
    assert limits.duration_for(10.0, np.array([2.0, 50.0]), np.array([1e6, 1.0])) == pytest.approx(20.0)
    assert limits.duration_for(10.0, np.array([0.5, 50.0]), np.array([1e6, 16.0])) == pytest.approx(20.0)
    assert limits.within(np.array([1.0, 9.0]), np.array([7.0, 4.0])) and not limits.within(
        np.array([1.1, 0]), np.zeros(2)
    )
    assert limits.worst(np.array([2.0, 0.0]), np.array([0.0, 4.0])) == ("rate", 0, 2.0, 1.0)
    assert limits.worst(np.array([1.0, 0.0]), np.array([0.0, 16.0])) == ("torque", 1, 16.0, 4.0)
    unbounded = ActuatorLimits(np.full(2, np.inf), np.full(2, np.inf), "none", "none")
    assert not unbounded.bounded and unbounded.duration_for(10.0, np.ones(2), np.ones(2)) == 0.0


def test_a_mission_whose_path_phase_breaks_a_urdf_bound_is_not_admissible(capsys, root, tmp_path):
    """The path's time law is fixed: the reorientation is retimed within the bounds, but a path phase that breaks
    one (here 0.95 rad/s at joint 1 against 0.5) makes the mission not admissible, and says why."""
    config = slow_example1(root, tmp_path, rate=0.5)
    capsys.readouterr()
    status = main(["mission", str(config), "--from-theta0", "150", "--no-progress", "--json"])
    out, err = capsys.readouterr()
    assert status == 0, err
    mission = json.loads(out)
    assert np.max(mission["reorient"]["max_abs_joint_rate"]) <= 0.5 * (1 + 1e-6)  # the reorientation, retimed
    assert mission["path_within_limits"] is False and mission["admissible"] is False
    assert "path phase" in mission["path_over_limits"] and "joint1" in mission["path_over_limits"]
    status = main(["mission", str(root / "configs/example1.yaml"), "--from-theta0", "150", "--no-progress", "--json"])
    out, err = capsys.readouterr()
    assert status == 0 and json.loads(out)["path_within_limits"] is True, err


def test_a_peak_that_is_not_a_number_breaks_a_bound_and_an_unbounded_joint_never_does():
    limits = ActuatorLimits(np.array([1.0, np.inf]), np.array([10.0, np.inf]), "urdf", "urdf")
    assert limits.rate_exceeded(np.array([np.nan, 0.0])) and not limits.rate_exceeded(np.array([0.5, np.inf]))
    assert limits.breach(np.array([2.0, np.inf]), np.array([1.0, np.inf]), ["j1", "j2"]).startswith("|q̇| of j1 up to 2")
    assert limits.breach(np.array([0.5, 1e9]), np.array([1.0, 1e9]), ["j1", "j2"]) == ""
