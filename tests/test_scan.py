"""The scan engine: the fast follower equals the core's eq (8), and its classification is right."""

from __future__ import annotations

import numpy as np
import pytest

from ffsr_pin.analysis.classify import classify, classify_chunk, scan_problem
from ffsr_pin.analysis.scan import scan_attitudes
from ffsr_pin.config import load_config
from ffsr_pin.follow.accurate import PathFollower
from ffsr_pin.model import attitude as att
from ffsr_pin.model.linalg import cofactors3, inverse_small
from ffsr_pin.model.so3 import so3_grid

EPS0 = [0.2, 0.5, 0.3, -0.7874]  # the paper's random attitude (singular at C)
PAPER_INITIAL = [0.0431, -0.3657, -0.3598, -0.8573]
EXACT_INITIAL = [0.0367, -0.3687, -0.3638, -0.8546]  # back from the exact tangent state (paper-facts.md)


@pytest.fixture(scope="module")
def config2(root):
    return load_config(root / "configs" / "example2.yaml")


@pytest.fixture(scope="module")
def scan_problem2(config2):
    return scan_problem(config2)


@pytest.fixture(scope="module")
def small_scan(config2):
    return scan_attitudes(config2, so3_grid(256), workers=2, progress=False)


def test_cofactors_give_adjugate_and_determinant():
    M = np.random.default_rng(3).normal(size=(3, 3))
    C = cofactors3(M)
    np.testing.assert_allclose(C.T, np.linalg.det(M) * np.linalg.inv(M), atol=1e-12)
    assert abs(M[0] @ C[0] - np.linalg.det(M)) < 1e-12
    np.testing.assert_allclose(inverse_small(M), np.linalg.inv(M), atol=1e-12)


def test_scan_follower_rates_equal_the_accurate_followers(example2, scan_problem2):
    """The scan's follower differs only in tolerances and diagnostics: the same eq (8)."""
    core: PathFollower = example2.follower
    fast: PathFollower = scan_problem2.follower
    assert not fast.diagnostics and fast.tolerances != core.tolerances
    rng = np.random.default_rng(7)
    for quaternion in so3_grid(8):
        q = rng.uniform(-np.pi, np.pi, 3)
        for a, b in zip(core.scaled_rates(0.3, q, quaternion), fast.scaled_rates(0.3, q, quaternion)):
            np.testing.assert_allclose(a, b, rtol=1e-10, atol=1e-12)
        assert fast.measure(q) == pytest.approx(core.measure(q), rel=1e-12)


def test_paper_attitudes_are_classified(scan_problem2):
    singular = classify(scan_problem2, att.check_quaternion(EPS0))
    assert not singular.admissible and not singular.reached
    assert singular.stop_reason == "margin" and singular.stop_fraction < 0.568
    # Without the early stop the run meets S = 0 near the paper's C, 0.568 of the way.
    full = classify(scan_problem2, att.check_quaternion(EPS0), stop_at_margin=False)
    assert full.stop_reason == "singularity" and full.stop_fraction == pytest.approx(0.568, abs=2e-3)

    paper = classify(scan_problem2, att.check_quaternion(PAPER_INITIAL), stop_at_margin=False)
    # The paper's start is free of dynamic singularities; its approximate tangency dips to |S| = 4.975,
    # just under |S0| = 5 (paper-facts.md), so with the configured margin it is not admissible.
    assert paper.reached and paper.stop_reason == "reached"
    assert paper.min_abs_measure == pytest.approx(4.975, abs=3e-3)
    # The dip lies inside one integrator step: the follower stops there at the margin all the same, where the
    # batched engine does (follow/interior.py; scipy's events alone saw no sign change and reported 'reached').
    stopped = classify(scan_problem2, att.check_quaternion(PAPER_INITIAL))
    engine = classify_chunk(scan_problem2, att.check_quaternion(PAPER_INITIAL)[None])[0]
    assert (stopped.stop_reason, engine.stop_reason) == ("margin", "margin")
    assert stopped.stop_fraction == pytest.approx(engine.stop_fraction, abs=1e-4)
    exact = classify(scan_problem2, att.check_quaternion(EXACT_INITIAL))
    assert exact.admissible and exact.min_abs_measure >= 5.0 - 2e-3


def test_parallel_scan_equals_serial(config2, small_scan):
    serial = scan_attitudes(config2, so3_grid(256)[:24], workers=1, progress=False)
    for a, b in zip(serial.samples, small_scan.samples[:24]):
        assert a.admissible == b.admissible
        assert a.min_abs_measure == pytest.approx(b.min_abs_measure, rel=1e-12)
    assert 0.0 < small_scan.admissible_fraction < 1.0
    payload = small_scan.to_json()
    assert payload["samples"] == 256 and len(payload["results"]) == 256
    assert set(payload["results"][0]) >= {"quaternion", "admissible", "min_abs_measure", "stop_fraction"}


def test_scan_agrees_with_accurate_reintegration(example2, small_scan):
    """A random subset, re-integrated with the ACCURATE tolerances and no early stop."""
    rng = np.random.default_rng(2024)
    picked = rng.choice(len(small_scan.samples), size=16, replace=False)
    for k in picked:
        sample = small_scan.samples[k]
        accurate = classify(example2, sample.quaternion, stop_at_margin=False)
        assert accurate.admissible == sample.admissible, sample.quaternion
        if accurate.admissible:
            assert sample.min_abs_measure == pytest.approx(accurate.min_abs_measure, abs=0.03)
        else:
            assert sample.min_abs_measure <= abs(small_scan.margin) + 1e-9


def test_early_stop_catches_a_margin_crossed_within_one_step(example1):
    """θ0 = 150°: S falls from > 5 through 0 within few regularised steps; the scan must stop at S = S0,
    not at the DS (|S| − S0 does not change sign across such a step, a smooth event does)."""
    problem = scan_problem(example1.config)
    sample = classify(problem, att.planar_quaternion(np.radians(150)))
    assert sample.stop_reason == "margin"
    assert sample.min_abs_measure == pytest.approx(5.0, abs=1e-6)
    accurate = example1.follow_from_attitude(att.planar_quaternion(np.radians(150)))
    assert sample.stop_fraction < accurate.stop_fraction  # S = 5 comes before S = 0 along the path


def test_scan_plot_cli(tmp_path, root, capsys):
    from ffsr_pin.cli import main

    figure = tmp_path / "scan.png"
    assert (
        main(["scan", str(root / "configs/example1.yaml"), "--samples", "36", "--no-progress", "--plot", str(figure)])
        == 0
    )
    assert figure.read_bytes()[:4] == b"\x89PNG"
    assert (
        main(["scan", str(root / "configs/example1.yaml"), "--samples", "36", "--no-progress", "--plot", str(figure)])
        == 2
    )
    assert "--force" in capsys.readouterr().err


def test_the_spatial_table_lists_admissible_attitudes_only_and_says_why_the_others_fail():
    from ffsr_pin.cli.scan import _intervals_table

    def sample(admissible, value, reason):
        return {
            "quaternion": [0.0, 0.0, 0.0, 1.0],
            "admissible": admissible,
            "min_abs_measure": value,
            "stop_fraction": 1.0,
            "stop_reason": reason,
        }

    results = [
        sample(False, 9.0, "joint_limit"),
        sample(True, 2.0, "reached"),
        sample(False, float("nan"), "out_of_reach"),
        sample(True, 3.0, "reached"),
        sample(False, float("nan"), "out_of_reach"),
    ]
    payload = {
        "samples": 5,
        "admissible_fraction": 0.4,
        "measure": "manipulability",
        "margin": 0.01,
        "admissible_fraction_ci95": [0.1, 0.8],
        "results": results,
    }
    table = _intervals_table(payload)
    assert "why the others are not: path start out of reach 2, left the joint limits 1" in table
    listed = table.split("the 2 admissible initial attitudes of largest min |measure|:\n")[1].splitlines()
    assert listed == ["  [0.0, 0.0, 0.0, 1.0]  min |measure| 3.0000", "  [0.0, 0.0, 0.0, 1.0]  min |measure| 2.0000"]


def test_a_scan_without_its_progress_bar_starts_no_thread(root):
    """A switched-off bar starts no thread (tqdm's monitor would never exit, and a second thread keeps
    CallBeside from forking); in a fresh interpreter, where no earlier bar has started tqdm's monitor."""
    import subprocess
    import sys

    script = (
        "import threading\n"
        "from ffsr_pin.analysis.scan import scan_attitudes\n"
        "from ffsr_pin.config import load_config\n"
        "from ffsr_pin.model.so3 import so3_grid\n"
        f"config = load_config({str(root / 'configs' / 'example2.yaml')!r})\n"
        "before = threading.active_count()\n"
        "scan_attitudes(config, so3_grid(8), workers=1, progress=False)\n"
        "print(before, threading.active_count())\n"
    )
    done = subprocess.run([sys.executable, "-W", "ignore", "-c", script], capture_output=True, text=True, check=True)
    before, after = done.stdout.split()
    assert (before, after) == ("1", "1")


def test_a_shown_progress_bar_is_tqdms_and_a_hidden_one_is_not():
    from ffsr_pin.progress import NoBar, progress_bar

    hidden = progress_bar(False, total=3, desc="scan")
    assert isinstance(hidden, NoBar)
    hidden.update(2)
    hidden.close()
    shown = progress_bar(True, total=3, desc="scan", disable=True)  # tqdm's own switch still passes through
    from tqdm import tqdm

    assert isinstance(shown, tqdm)
    shown.close()


def test_a_shown_progress_bar_starts_no_monitor_thread():
    """A shown bar has no monitor thread either (the search shows one and still forks beside it), in a fresh
    interpreter; a plain tqdm bar there starts one, so the count can tell."""
    import subprocess
    import sys

    script = (
        "import io, threading\n"
        "from ffsr_pin.progress import progress_bar\n"
        "bar = progress_bar(True, total=3, desc='scan')\n"
        "bar.update(1); bar.close()\n"
        "ours = threading.active_count()\n"
        "from tqdm import tqdm\n"
        "plain = tqdm(total=3, file=io.StringIO()); plain.close()\n"
        "print(ours, threading.active_count())\n"
    )
    done = subprocess.run([sys.executable, "-W", "ignore", "-c", script], capture_output=True, text=True, check=True)
    assert done.stdout.split() == ["1", "2"]


def _worker_tables() -> tuple[int, int]:
    from ffsr_pin.analysis import scan

    caches = scan._WORKER_PROBLEM.caches
    return id(caches.batch_follower), id(caches.ik_seed_table)


def test_pool_workers_fork_with_the_engine_and_seed_table_built_once(config2, monkeypatch):
    """A classifier over a pool, given a problem, builds its scan variant's engine and IK seed table before the
    processes fork: each worker's are the parent's objects (the same ids in a forked copy), not built again."""
    import ffsr_pin.processes
    from ffsr_pin.analysis.scan import Classifier
    from ffsr_pin.problem import Problem

    monkeypatch.setattr(ffsr_pin.processes, "available_cores", lambda: 2)  # a pool of two on any machine
    problem = Problem.from_config(config2)
    with Classifier(problem, workers=2) as classifier:
        caches = problem.caches.scan_variant.caches
        assert caches.batch_follower is not None and caches.ik_seed_table is not None
        assert classifier.pool is not None
        assert classifier.pool._mp_context.get_start_method() == "fork"  # named, whatever Python's default
        seen = {classifier.pool.submit(_worker_tables).result() for _ in range(4)}
    assert seen == {(id(caches.batch_follower), id(caches.ik_seed_table))}
