"""The robustness radius δ and the boundary refinement of scans."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from ffsr_pin.analysis.classify import classify_chunk, scan_problem
from ffsr_pin.analysis.refine import wilson_interval
from ffsr_pin.analysis.robustness import robustness_radius, rotate, shell, sphere_directions
from ffsr_pin.config import load_config
from ffsr_pin.model import attitude as att
from ffsr_pin.model.so3 import so3_grid


@pytest.fixture(scope="module")
def scan1(root):
    return scan_problem(load_config(root / "configs" / "example1.yaml"))


@pytest.fixture(scope="module")
def scan2(root):
    return scan_problem(load_config(root / "configs" / "example2.yaml"))


def _admissible(problem):
    return lambda quats: np.array([s.admissible for s in classify_chunk(problem, quats)])


def test_shells_lie_at_their_geodesic_distance():
    centre = att.normalised(np.array([0.2, -0.4, 0.1, 0.8]))
    for degrees in (0.5, 30.0, 120.0):
        for q in shell(centre, degrees, planar=False, directions=16):
            assert np.degrees(att.same_attitude_distance(q, centre)) == pytest.approx(degrees, abs=1e-9)
    planar = shell(att.planar_quaternion(np.radians(10.0)), 5.0, planar=True)
    assert sorted(np.degrees([att.planar_angle(q) for q in planar])) == pytest.approx([5.0, 15.0])
    assert np.allclose(np.linalg.norm(sphere_directions(48), axis=1), 1.0)


def test_planar_radius_is_the_distance_to_the_band(scan1):
    """θ0 = 10° lies 70.45° below the band (80.45°, 270.96°) of paper-facts.md; ±δ just inside and outside."""
    admissible = _admissible(scan1)
    centre = att.planar_quaternion(np.radians(10.0))
    radius = robustness_radius(admissible, centre, planar=True)
    assert radius.directions == 2
    assert radius.degrees == pytest.approx(70.45, abs=0.3)
    inside = np.array(
        [att.planar_quaternion(np.radians(10.0 + s * f * radius.degrees)) for s in (1, -1) for f in (0.3, 0.7, 0.99)]
    )
    assert admissible(inside).all()
    assert not admissible(radius.outside[None])[0]
    assert radius.outside_deg - radius.degrees <= 0.25 + 1e-9


def test_a_centre_known_admissible_is_not_classified_again(scan1):
    """``centre_admissible``: the same δ, and no batch of the classifier holds the centre itself."""
    admissible = _admissible(scan1)
    centre = att.planar_quaternion(np.radians(10.0))
    batches = []

    def recording(quats):
        batches.append(np.asarray(quats))
        return admissible(quats)

    checked = robustness_radius(admissible, centre, planar=True)
    known = robustness_radius(recording, centre, planar=True, centre_admissible=True)
    assert known.degrees == checked.degrees and known.shells == checked.shells
    assert batches and not any(np.any(np.all(np.isclose(batch, centre), axis=1)) for batch in batches)


def test_spatial_radius_inside_and_outside(scan2):
    """Random attitudes strictly inside δ (directions other than the shells') are admissible; just outside, one is not."""
    admissible = _admissible(scan2)
    samples = classify_chunk(scan2, so3_grid(128))
    best = max((s for s in samples if s.admissible), key=lambda s: s.min_abs_measure)
    radius = robustness_radius(admissible, best.quaternion, planar=False, directions=24)
    assert 1.0 < radius.degrees < 180.0 and radius.directions == 24
    rng = np.random.default_rng(4)
    vectors = rng.normal(size=(48, 3))
    vectors *= (np.radians(radius.degrees) * rng.uniform(0.2, 0.95, 48) / np.linalg.norm(vectors, axis=1))[:, None]
    assert admissible(rotate(best.quaternion, vectors)).all()
    outside = radius.outside
    assert outside is not None and not admissible(outside[None])[0]
    distance = np.degrees(att.same_attitude_distance(outside, best.quaternion))
    assert radius.degrees < distance <= radius.degrees + 0.25 + 1e-6


@pytest.mark.parametrize("upper_deg", [None, 60.0])
@pytest.mark.parametrize("limit_deg", [37.3, 58.9, 200.0])
def test_the_round_told_ahead_is_the_one_asked_next_when_every_shell_passes(upper_deg, limit_deg):
    """``ahead`` is told each round before it is asked for, then the round that follows if all of its shells
    pass; when they do, that is the round the search asks for next (bit for bit, so a caller's batch answers it),
    and the radius and shells are those of the search without ``ahead``. A pocket inside δ (here a failing cap
    at 20° in one direction, which the inner shells find) restarts the bracket as without it."""
    centre = att.normalised(np.array([0.2, -0.4, 0.1, 0.8]))
    pocket = rotate(centre, np.radians(20.0) * sphere_directions(32)[5][None])[0]

    def admissible(quaternions):
        far = np.array([att.same_attitude_distance(q, centre) for q in quaternions])
        near_pocket = np.array([att.same_attitude_distance(q, pocket) for q in quaternions])
        return (np.degrees(far) < limit_deg) & ~((np.degrees(near_pocket) < 1.0) & (limit_deg > 100.0))

    events: list[tuple[str, bytes, bool]] = []  # ("ahead", batch, _) and ("ask", batch, every shell passed)

    def recording(quaternions):
        verdicts = admissible(quaternions)
        events.append(("ask", np.asarray(quaternions).tobytes(), bool(verdicts.all())))
        return verdicts

    def ahead(round_, following):
        events.append(("ahead", round_.tobytes(), False))
        if following is not None:
            events.append(("ahead", following.tobytes(), False))

    guessed = robustness_radius(recording, centre, False, upper_deg=upper_deg, ahead=ahead)
    plain = robustness_radius(admissible, centre, False, upper_deg=upper_deg)
    assert (guessed.degrees, guessed.shells, guessed.outside_deg) == (plain.degrees, plain.shells, plain.outside_deg)
    asks = [i for i, event in enumerate(events) if event[0] == "ask"]
    right = 0
    for previous, i in zip([-1] + asks, asks):
        told = [batch for kind, batch, _ in events[previous + 1 : i]]
        assert told[0] == events[i][1] and len(told) <= 2  # the round itself, then at most its guess
        following = next((j for j in asks if j > i), None)
        if events[i][2] and following is not None:
            assert told[1:] == [events[following][1]]  # every shell passed: the guess is the next round
            right += 1
    assert right >= 1


def test_wilson_interval():
    lo, hi = wilson_interval(818, 1000)
    assert lo < 0.818 < hi and hi - lo == pytest.approx(2 * 1.96 * np.sqrt(0.818 * 0.182 / 1000), rel=0.02)
    assert wilson_interval(0, 10)[0] == pytest.approx(0.0, abs=1e-12) and wilson_interval(10, 10)[1] == pytest.approx(
        1.0
    )


def test_scan_cli_refines_the_planar_band_and_reports_robustness(root):
    """--refine puts the extra samples at the band's two edges, and they agree with the plan's edges."""
    out = subprocess.run(
        [
            sys.executable,
            "-m",
            "ffsr_pin",
            "scan",
            str(root / "configs" / "example1.yaml"),
            "--samples",
            "72",
            "--refine",
            "16",
            "--workers",
            "1",
            "--no-progress",
            "--json",
        ],
        capture_output=True,
        text=True,
        check=True,
    )
    payload = json.loads(out.stdout)
    assert payload["samples"] == 72 and payload["refined_samples"] == 16
    lo, hi = payload["admissible_fraction_ci95"]
    assert lo < payload["admissible_fraction"] < hi
    thetas = np.array([r["theta0_deg"] for r in payload["refined_results"]])
    near = np.minimum(np.abs(thetas - 80.45), np.abs(thetas - 270.96))
    assert near.max() < 5.0 and near.min() < 0.1  # every refined sample is at an edge, the last within 0.1°
    band = (270.96 - 80.45) / 360.0
    assert payload["refined_admissible_fraction"] == pytest.approx(1.0 - band, abs=0.001)
    assert payload["robustness_deg"] > 60.0 and payload["robustness_directions"] == 2


def test_planar_plan_recommends_the_middle_of_the_widest_interval(plan_json):
    payload = plan_json("example1")  # ffsr plan configs/example1.yaml --json
    ((lo, hi),) = payload["admissible_deg"]
    half = ((hi - lo) % 360.0) / 2.0
    recommended = payload["recommended"]
    assert recommended["theta0_deg"] == pytest.approx((lo + half) % 360.0)
    assert recommended["half_width_deg"] == pytest.approx(half)
    assert half - recommended["robustness_tolerance_deg"] - 1e-9 <= recommended["robustness_deg"] <= half


def test_the_refined_fraction_weights_each_sample_by_its_voronoi_cell_on_so3():
    """A known set: attitudes within 30° of the identity, of volume (θ − sin θ)/π = 0.0075 on SO(3) (the rotation
    angle has density (1 − cos θ)/π), smaller than a few cells of a 512-attitude grid. The grid plus 1024
    samples crowding its boundary (25°…35°, as a refinement puts them): the estimate stays at the volume, where
    the mean over the grid's cells the crowd falls in gives each cut cell about one half (0.013)."""
    from ffsr_pin.analysis.classify import ScanSample
    from ffsr_pin.analysis.refine import fraction_estimate

    def sample(q: np.ndarray) -> ScanSample:
        inside = 2.0 * np.degrees(np.arccos(min(1.0, abs(q[3])))) < 30.0
        return ScanSample(q, bool(inside), bool(inside), 1.0, 1.0, "reached")

    rng = np.random.default_rng(7)
    axes = rng.normal(size=(1024, 3))
    crowd = rotate(
        np.array([0.0, 0.0, 0.0, 1.0]),
        axes / np.linalg.norm(axes, axis=1)[:, None] * np.radians(rng.uniform(25.0, 35.0, 1024))[:, None],
    )
    estimate = fraction_estimate([sample(q) for q in so3_grid(512)], [sample(q) for q in crowd])
    assert estimate["refined_admissible_fraction"] == pytest.approx((np.pi / 6 - 0.5) / np.pi, abs=0.002)
    assert estimate["refined_samples"] == 1024


def test_negative_refine_is_refused(root):
    out = subprocess.run(
        [sys.executable, "-m", "ffsr_pin", "scan", str(root / "configs" / "example1.yaml"), "--refine", "-1"],
        capture_output=True,
        text=True,
    )
    assert out.returncode == 2 and out.stderr.startswith("ffsr: error:") and "--refine" in out.stderr
    assert "Traceback" not in out.stderr
