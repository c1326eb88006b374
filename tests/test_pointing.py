"""Pointing limits of the base (``pointing:``): the configuration, the margins, and every command honouring them.

The planar checks use Example 1 with a keep-in cone of 100° about the inertial direction at −45°: along its
path the base turns by about −160° to −186° (monotonically), so the cone keeps only the starts whose whole
turn fits in [−145°, 55°]. The spatial checks use ``configs/example2_pointing.yaml`` (an antenna along base z
within 60° of [0.6, 0.3, 0.75]).
"""

from __future__ import annotations

import copy
import json

import numpy as np
import pytest
import yaml
from scipy.optimize import brentq
from scipy.spatial.transform import Rotation

from ffsr_pin.analysis.classify import classify, classify_chunk, scan_problem, start_states
from ffsr_pin.analysis.scan import scan_attitudes, scan_theta0
from ffsr_pin.cli import main
from ffsr_pin.config import load_config, parse_config
from ffsr_pin.errors import ConfigError
from ffsr_pin.follow.engine import BatchFollower
from ffsr_pin.model import attitude as att
from ffsr_pin.model.pointing import KeepIn, KeepOut, margins_deg
from ffsr_pin.model.so3 import so3_grid
from ffsr_pin.planners import plan
from ffsr_pin.planners.intervals import complement, intersect
from ffsr_pin.problem import Problem

CONE_DIRECTION_DEG = -45.0
CONE_DEG = 100.0
EXAMPLE1_CONE = {
    "name": "antenna",
    "body_axis": [1, 0],
    "toward": [float(np.cos(np.radians(CONE_DIRECTION_DEG))), float(np.sin(np.radians(CONE_DIRECTION_DEG)))],
    "within_deg": CONE_DEG,
}
PLAIN_BAND = (270.960, 80.446)  # Example 1's admissible θ0 at A without cones (paper-facts: 80.45°, 270.96°)
TIGHT = dict(rtol=1e-10, atol=1e-12)


def with_pointing(config, cones, source="cones.yaml"):
    raw = copy.deepcopy(config.raw)
    raw["pointing"] = cones
    return parse_config(raw, source, config.folder)


@pytest.fixture(scope="module")
def coned1(root):
    return Problem.from_config(with_pointing(load_config(root / "configs" / "example1.yaml"), [EXAMPLE1_CONE]))


@pytest.fixture(scope="module")
def coned2(root):
    return Problem.from_config(load_config(root / "configs" / "example2_pointing.yaml"))


@pytest.fixture(scope="module")
def plan1(coned1):
    return plan(coned1)


def angle_by_hand(quaternion, body_axis, direction) -> float:
    """angle(R0 a, d) [deg], R0 from the Euler parameters by the paper's formula (paper-facts), numpy only."""
    e, n = np.asarray(quaternion[:3], float), float(quaternion[3])
    e, n = e / np.linalg.norm(quaternion), n / np.linalg.norm(quaternion)
    R0 = (
        (n * n - e @ e) * np.eye(3)
        + 2.0 * np.outer(e, e)
        + 2.0 * n * np.array([[0, -e[2], e[1]], [e[2], 0, -e[0]], [-e[1], e[0], 0]])
    )
    a = R0 @ (np.asarray(body_axis, float) / np.linalg.norm(body_axis))
    d = np.asarray(direction, float) / np.linalg.norm(direction)
    return float(np.degrees(np.arccos(np.clip(a @ d, -1.0, 1.0))))


def inside(theta: float, interval) -> bool:
    a, b = interval
    return 0.0 <= (theta - a) % 360.0 <= (b - a) % 360.0


# -- the configuration ------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "entry, message",
    [
        (
            {"body_axis": [0, 0, 1], "toward": [0, 0, 1], "within_deg": 40, "colour": "red"},
            "pointing[0]: unknown key colour",
        ),
        (
            {"body_axis": [0, 0, 0], "toward": [0, 0, 1], "within_deg": 40},
            "pointing[0].body_axis is [0.0, 0.0, 0.0]; give a non-zero direction",
        ),
        ({"body_axis": [0, 0, 1], "away_from": [0, 0, 0], "beyond_deg": 40}, "pointing[0].away_from is"),
        (
            {"body_axis": [0, 0, 1], "toward": [0, 0, 1], "within_deg": 0},
            "pointing[0].within_deg is 0; it must lie strictly between 0 and 180",
        ),
        ({"body_axis": [0, 0, 1], "away_from": [0, 0, 1], "beyond_deg": 180}, "pointing[0].beyond_deg is 180"),
        (
            {"body_axis": [0, 0, 1], "toward": [0, 0, 1], "within_deg": "wide"},
            "pointing[0].within_deg must be a number",
        ),
        (
            {"body_axis": [0, 0, 1], "toward": [0, 0, 1], "away_from": [1, 0, 0], "within_deg": 40},
            "either toward with within_deg",
        ),
        (
            {"body_axis": [0, 0, 1], "toward": [0, 0, 1], "beyond_deg": 40},
            "pointing[0].beyond_deg does not go with toward",
        ),
        ({"body_axis": [0, 0, 1], "toward": [0, 0, 1]}, "toward needs within_deg"),
        ({"toward": [0, 0, 1], "within_deg": 40}, "missing body_axis"),
        (
            {"body_axis": [0, 1], "toward": [0, 0, 1, 0], "within_deg": 40},
            "pointing[0].toward must have 2 or 3 entries",
        ),
        ("antenna", "pointing[0] must be a mapping"),
    ],
)
def test_bad_cones_are_one_line_errors_naming_file_and_key(root, entry, message):
    base = load_config(root / "configs" / "example2.yaml")
    with pytest.raises(ConfigError) as error:
        with_pointing(base, [entry], "bad.yaml")
    text = str(error.value)
    assert message in text and text.startswith("bad.yaml: ") and "\n" not in text


def test_cones_are_normalised_and_named(root):
    config = with_pointing(
        load_config(root / "configs" / "example2.yaml"),
        [
            {"name": "antenna", "body_axis": [0, 0, 2], "toward": [3, 0, 4], "within_deg": 40},
            {"body_axis": [1, 0, 0], "away_from": [0.6, 0.8, 0], "beyond_deg": 30},
        ],
    )
    antenna, tracker = config.pointing
    assert isinstance(antenna, KeepIn) and isinstance(tracker, KeepOut)
    np.testing.assert_allclose(antenna.body_axis, [0, 0, 1])
    np.testing.assert_allclose(antenna.direction, [0.6, 0, 0.8])
    assert tracker.name == "pointing 2" and tracker.limit_deg == 30.0
    with pytest.raises(ConfigError, match="used twice"):
        with_pointing(config, [{"name": "a", "body_axis": [0, 0, 1], "toward": [0, 0, 1], "within_deg": 40}] * 2)
    with pytest.raises(ConfigError, match="pointing must be a list"):
        with_pointing(config, {"name": "a"})


def test_planar_cones_lie_in_the_plane(root):
    config = with_pointing(
        load_config(root / "configs" / "example1.yaml"),
        [{"name": "antenna", "body_axis": [1, 0, 0], "toward": [0, 0.6, 0.8], "within_deg": 40}],
        "planar.yaml",
    )
    with pytest.raises(ConfigError) as error:
        Problem.from_config(config)
    assert str(error.value).startswith("planar.yaml: pointing[0].toward has a z component but the robot is planar")


def test_a_bad_cone_exits_2_with_one_line(tmp_path, root, capsys):
    data = yaml.safe_load((root / "configs" / "example1.yaml").read_text())
    data["robot"]["urdf"] = str(root / "robots" / "planar_2dof.urdf")
    data["pointing"] = [{"name": "antenna", "body_axis": [1, 0], "toward": [1, 0], "within_deg": 200}]
    config = tmp_path / "cone.yaml"
    config.write_text(yaml.safe_dump(data))
    assert main(["follow", str(config)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and str(config) in err and "pointing[0].within_deg is 200" in err


# -- the margins ---------------------------------------------------------------------------------------------


def test_margins_equal_an_independent_numpy_computation():
    rng = np.random.default_rng(3)
    rotations = Rotation.random(200, random_state=4)
    R = rotations.as_matrix()
    quats = rotations.as_quat()  # scipy's (x, y, z, w) = [e1, e2, e3, n]
    axis, direction = rng.normal(size=3), rng.normal(size=3)
    keep_in = KeepIn("antenna", axis / np.linalg.norm(axis), direction / np.linalg.norm(direction), 40.0)
    keep_out = KeepOut("tracker", axis / np.linalg.norm(axis), direction / np.linalg.norm(direction), 30.0)
    by_hand = np.array([angle_by_hand(q, axis, direction) for q in quats])
    np.testing.assert_allclose(keep_in.margin_deg(R), 40.0 - by_hand, atol=1e-9)
    np.testing.assert_allclose(keep_out.margin_deg(R), by_hand - 30.0, atol=1e-9)
    assert keep_in.margin_deg(R[7]) == pytest.approx(40.0 - by_hand[7], abs=1e-9)  # one rotation: a float
    np.testing.assert_allclose(
        margins_deg([keep_in, keep_out], R.reshape(20, 10, 3, 3)).reshape(200, 2),
        np.stack([40.0 - by_hand, by_hand - 30.0], axis=1),
        atol=1e-9,
    )
    assert margins_deg([], R).shape == (200, 0)


@pytest.mark.parametrize("kind", [KeepIn, KeepOut])
def test_a_planar_cone_is_an_interval_of_theta0(kind):
    c = kind("c", np.array([0.0, 1.0, 0.0]), np.array([np.cos(0.3), np.sin(0.3), 0.0]), 50.0)
    interval = c.theta0_interval_deg()
    for theta in np.arange(0.0, 360.0, 0.5):
        margin = c.margin_deg(att.rotation_matrix(att.planar_quaternion(np.radians(theta))))
        if abs(margin) > 1e-6:
            assert (margin > 0) == inside(theta, interval), theta


def test_interval_arithmetic_on_the_circle():
    assert intersect([[270.0, 80.0]], [[30.0, 55.0]]) == [[30.0, 55.0]]
    assert intersect([[270.0, 80.0]], [[60.0, 300.0]]) == [[60.0, 80.0], [270.0, 300.0]]
    assert intersect([[0.0, 360.0]], [[350.0, 10.0]]) == [[350.0, 10.0]]
    assert intersect([[10.0, 20.0]], [[30.0, 40.0]]) == []
    assert complement([[30.0, 55.0]]) == [[55.0, 30.0]]
    assert complement([]) == [[0.0, 360.0]] and complement([[0.0, 360.0]]) == []


# -- follow ---------------------------------------------------------------------------------------------


def test_follow_stops_where_the_base_leaves_its_cone(coned1):
    """θ0 = 10°: the base turns past −145°, out of the cone. The stop is the event's root, on the path."""
    quaternion = att.planar_quaternion(np.radians(10.0))
    result = coned1.follow_from_attitude(quaternion)
    assert result.stop_reason == "pointing" and not result.reached and not result.admissible
    stop = result.pointing_stop
    assert stop["name"] == "antenna" and stop["limit_deg"] == CONE_DEG
    assert stop["angle_deg"] == pytest.approx(CONE_DEG, abs=1e-7)
    assert np.degrees(att.planar_angle(result.end.quaternion)) % 360.0 == pytest.approx(
        (CONE_DIRECTION_DEG - CONE_DEG) % 360.0, abs=1e-7
    )
    np.testing.assert_allclose(stop["ee"], coned1.path.position(stop["fraction"]), atol=1e-7)
    assert 0.0 < stop["fraction"] == result.stop_fraction < 1.0
    through = coned1.follower.follow(result.start.joint_angles, quaternion, stop_at_pointing=False)
    assert through.reached and not through.admissible and through.stop_reason == "reached"
    theta_end = np.degrees(att.planar_angle(through.end.quaternion))
    assert through.pointing[0].min_margin_deg == pytest.approx(
        CONE_DEG - abs((theta_end - CONE_DIRECTION_DEG + 180) % 360 - 180), abs=1e-6
    )
    assert through.pointing[0].fraction_at_min == 1.0  # the base turns one way: the worst is at B


def test_follow_json_has_the_pointing_keys(root, capsys):
    config = str(root / "configs" / "example2_pointing.yaml")
    assert main(["follow", config, "--json"]) == 0
    payload = json.loads(capsys.readouterr().out)
    assert payload["admissible"] is False and payload["stop_reason"] == "reached"  # inside S0 (−4.975), inside the cone
    assert payload["pointing_stop"] is None
    (antenna,) = payload["pointing"]
    assert set(antenna) == {"name", "min_margin_deg", "fraction_at_min"} and antenna["name"] == "antenna"
    assert 0.0 < antenna["min_margin_deg"] < 60.0 and 0.0 <= antenna["fraction_at_min"] <= 1.0
    assert main(["follow", config, "--quat", "0.2", "0.5", "0.3", "-0.7874", "--json"]) == 0
    payload = json.loads(capsys.readouterr().out)
    assert payload["stop_reason"] == "pointing" and payload["pointing"][0]["min_margin_deg"] < 0.0  # it starts outside
    assert payload["pointing_stop"]["fraction"] == payload["stop_fraction"] == 0.0
    assert set(payload["pointing_stop"]) == {"name", "kind", "fraction", "ee", "angle_deg", "limit_deg"}
    assert main(["follow", config, "--quat", "0.2", "0.5", "0.3", "-0.7874", "--through-pointing"]) == 0
    assert "smallest margin -" in capsys.readouterr().out
    assert main(["follow", str(root / "configs" / "example2.yaml"), "--through-pointing"]) == 2
    assert "--through-pointing is not used without pointing" in capsys.readouterr().err


def test_a_start_outside_its_cone_stops_at_once(coned1):
    quaternion = att.planar_quaternion(np.radians(150.0))  # 195° from the cone's direction
    result = coned1.follow_from_attitude(quaternion)
    assert result.stop_reason == "pointing" and result.stop_fraction == 0.0
    batched = BatchFollower(coned1.follower).follow(result.start.joint_angles[None], quaternion[None])
    assert (
        batched.stop_reason == ["pointing"] and batched.pointing_stop == ["antenna"] and batched.stop_fraction[0] == 0.0
    )


# -- the batched engine against the per-sample follower ---------------------------------------------------


def test_batched_and_per_sample_agree_on_64_attitudes_with_a_cone(coned2):
    """Example 2 with its antenna cone: the same class and stop reason for 64 attitudes (or the decisive margin
    within 1 % of its scale), and with tight tolerances the same smallest margins and stops."""
    fast = scan_problem(coned2)
    quats = so3_grid(64)
    batched = classify_chunk(fast, quats)
    per_sample = [classify(fast, q) for q in quats]
    reasons = {s.stop_reason for s in per_sample}
    assert {"pointing", "reached"} <= reasons  # both kinds of outcome are represented
    disagree = [
        k
        for k, (a, b) in enumerate(zip(batched, per_sample))
        if (a.admissible, a.stop_reason) != (b.admissible, b.stop_reason)
    ]
    assert len(disagree) <= 1
    joints, _ = start_states(coned2, quats)
    ok = [k for k, q in enumerate(joints) if q is not None]
    engine = BatchFollower(coned2.follower, tolerances=TIGHT)
    result = engine.follow(np.array([joints[k] for k in ok]), quats[ok], stop_at_margin=True)
    for i, k in enumerate(ok):
        reference = coned2.follower.follow(joints[k], quats[k], stop_at_margin=True)
        assert result.stop_reason[i] == reference.stop_reason, k
        assert result.admissible[i] == reference.admissible, k
        assert result.stop_fraction[i] == pytest.approx(reference.stop_fraction, abs=1e-6)
        # Both are minima over samples of the motion (the engine's 3 per step, the follower's), not of a polished vertex.
        assert result.pointing_min_deg[i, 0] == pytest.approx(reference.pointing[0].min_margin_deg, abs=1e-3)
        assert result.pointing_stop[i] == (reference.pointing_stop or {}).get("name")
    assert sum(r == "pointing" for r in result.stop_reason) >= 10


# -- scan -----------------------------------------------------------------------------------------------


def test_a_keep_in_cone_lowers_the_admissible_fraction_of_example_1(example1, coned1):
    plain = scan_theta0(example1, 72, workers=1, progress=False)
    coned = scan_theta0(coned1, 72, workers=1, progress=False)
    assert 0.0 < coned.admissible_fraction < plain.admissible_fraction
    for a, b in zip(plain.samples, coned.samples):
        assert not b.admissible or a.admissible  # a cone only removes starts
        if a.admissible and not b.admissible:
            assert b.stop_reason == "pointing" and b.to_json()["pointing_stop"] == "antenna"
    allowed = [s.theta0_deg for s in coned.samples if s.admissible]
    assert all(31.0 < t < 55.5 for t in allowed)


def test_a_keep_in_cone_lowers_the_admissible_fraction_of_example_2(example2, coned2):
    quats = so3_grid(256)
    plain = scan_attitudes(example2, quats, workers=1, progress=False)
    coned = scan_attitudes(coned2, quats, workers=1, progress=False)
    assert 0.0 < coned.admissible_fraction < 0.5 * plain.admissible_fraction
    failed = [s for s in coned.samples if not s.admissible]
    assert all(s.stop_reason for s in failed)
    assert sum(s.stop_reason == "pointing" for s in failed) > 0.5 * len(failed)
    cone = coned2.follower.pointing[0]
    for s in coned.samples:  # no admissible start begins outside the cone
        if s.admissible:
            assert angle_by_hand(s.quaternion, cone.body_axis, cone.direction) <= cone.limit_deg


# -- plan ---------------------------------------------------------------------------------------------------


def test_planar_band_with_a_cone_is_the_intersection_by_hand(coned1, plan1):
    """θ0(σ) from the follower (without the cone) on a 4° grid of starts, the cone checked on every sample of
    each motion by hand, intersected with the plain band: the plan's intervals, to the grid; the cone's lower
    edge found by bisection on the by-hand check agrees with the plan's to 0.01°."""
    plain = coned1.without_pointing()
    assert not plain.follower.pointing and coned1.follower.pointing

    def keeps_cone(theta0_deg: float) -> bool:
        quaternion = att.planar_quaternion(np.radians(theta0_deg))
        run = plain.follow_from_attitude(quaternion)
        angles = [
            angle_by_hand(
                q, [1, 0, 0], [np.cos(np.radians(CONE_DIRECTION_DEG)), np.sin(np.radians(CONE_DIRECTION_DEG)), 0]
            )
            for q in run.quaternions
        ]
        return max(angles) <= CONE_DEG

    admissible = plan1.admissible_deg
    (without,) = plan1.extras["pointing"]["admissible_without_pointing_deg"]
    assert without == pytest.approx(list(PLAIN_BAND), abs=1e-2)
    assert len(admissible) == 1
    for theta in np.arange(0.0, 360.0, 4.0):
        in_band = inside(theta, PLAIN_BAND)
        by_hand = in_band and keeps_cone(theta)
        near_edge = min(abs((theta - e + 180) % 360 - 180) for e in admissible[0] + list(PLAIN_BAND)) < 0.5
        if not near_edge:
            assert by_hand == inside(theta, admissible[0]), theta
    lower = brentq(lambda t: 1.0 if keeps_cone(t) else -1.0, 28.0, 34.0, xtol=1e-3)
    assert admissible[0][0] == pytest.approx(lower, abs=0.01)
    assert admissible[0][1] == pytest.approx(
        CONE_DIRECTION_DEG + CONE_DEG, abs=0.01
    )  # the start itself on the cone's edge
    assert plan1.inadmissible_deg == [[admissible[0][1], admissible[0][0]]]
    assert plan1.extras["cross_check"]["agree"]  # the singularity methods still agree with each other


def test_recommended_start_under_the_cone_keeps_it_at_every_sample(coned1, plan1):
    recommended = plan1.recommendation.to_json()
    assert inside(recommended["theta0_deg"], plan1.admissible_deg[0])
    quaternion = att.planar_quaternion(np.radians(recommended["theta0_deg"]))
    run = coned1.follow_from_attitude(quaternion)
    assert run.admissible and run.reached
    cone = coned1.follower.pointing[0]
    angles = [angle_by_hand(q, cone.body_axis, cone.direction) for q in run.quaternions]
    assert max(angles) <= CONE_DEG
    assert run.pointing[0].min_margin_deg == pytest.approx(CONE_DEG - max(angles), abs=1e-6)
    assert 0.0 < recommended["robustness_deg"] <= recommended["half_width_deg"] + 0.25


def test_spatial_recommendation_keeps_the_cone(coned2):
    """The most robust start of a small SO(3) search under Example 2's cone keeps the antenna in it all the way."""
    from ffsr_pin.planners.robust_start import most_robust_attitude

    best = most_robust_attitude(coned2, samples=128, evaluations=30, workers=1, radius=False)
    assert best.admissible
    run = coned2.follow_from_attitude(np.asarray(best.initial_quaternion))
    cone = coned2.follower.pointing[0]
    assert max(angle_by_hand(q, cone.body_axis, cone.direction) for q in run.quaternions) <= cone.limit_deg


def test_spatial_recommendation_keeps_room_inside_the_cone(coned2):
    """min |S| alone put the recommended start on the cone's edge (0.05° inside, robustness radius 0°): under
    pointing limits the search discounts starts within POINTING_PADDING_DEG of an edge, so the start it recommends
    keeps room there and has a positive robustness radius, the cones included."""
    from ffsr_pin.planners.robust_start import POINTING_PADDING_DEG, most_robust_attitude

    best = most_robust_attitude(coned2, samples=128, evaluations=30, workers=1, radius=True)
    run = coned2.follow_from_attitude(np.asarray(best.initial_quaternion))
    cone = coned2.follower.pointing[0]
    room = cone.limit_deg - max(angle_by_hand(q, cone.body_axis, cone.direction) for q in run.quaternions)
    assert best.admissible and room >= 0.2 * POINTING_PADDING_DEG, room
    assert best.robustness is not None and best.robustness.degrees > 0.0


# -- campaign and report ---------------------------------------------------------------------------------


def test_a_campaign_sweeps_the_pointing_limits(tmp_path, root):
    from ffsr_pin.campaign import load_campaign

    cone = {"name": "antenna", "body_axis": [0, 0, 1], "toward": [0.6, 0.3, 0.75], "within_deg": 60}
    path = tmp_path / "c.yaml"
    path.write_text(
        yaml.safe_dump(
            {
                "configuration": str(root / "configs" / "example2.yaml"),
                "samples": 16,
                "chunk": 16,
                "axes": {"pointing": [[], [cone], {"name": "wide", "cones": [{**cone, "within_deg": 90}]}]},
            }
        )
    )
    campaign = load_campaign(path)
    assert campaign.axes == ["pointing"]
    assert [c.name for c in campaign.cases] == ["pointing=none", "pointing=antenna", "pointing=wide"]
    limits = [[p.limit_deg for p in c.config().pointing] for c in campaign.cases]
    assert limits == [[], [60.0], [90.0]]
    assert len({c.key for c in campaign.cases}) == 3
    bad = tmp_path / "bad.yaml"
    bad.write_text(
        yaml.safe_dump(
            {
                "configuration": str(root / "configs" / "example2.yaml"),
                "axes": {"pointing": [[{**cone, "within_deg": 0}]]},
            }
        )
    )
    with pytest.raises(Exception, match="within_deg is 0"):
        load_campaign(bad)


def test_report_verdict_names_the_cones_and_their_margins(coned1):
    from types import SimpleNamespace

    from ffsr_pin.report.sections import _pointing_paragraph

    run = coned1.follow_from_attitude(att.planar_quaternion(np.radians(43.0)))
    text = _pointing_paragraph(SimpleNamespace(problem=coned1, recommended_run=run))
    assert "antenna: body axis [1, 0, 0] within 100° of" in text
    assert f"smallest margin {run.pointing[0].min_margin_deg:.2f}°" in text and "(kept)" in text
    assert _pointing_paragraph(SimpleNamespace(problem=coned1.without_pointing(), recommended_run=run)) == ""
