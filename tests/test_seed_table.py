"""The IK seed table over the base-frame target sphere (follow/ik/seed_table.py) against the exhaustive search.

The seeded search must give the exhaustive multi-start search's branch (and reason where there is none) at every
attitude, whatever batch it is in; where it is inconclusive the exhaustive search decides.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest
import yaml
from test_ik import _random_attitudes as random_attitudes  # the same random attitudes as the IK tests

import ffsr_pin.follow.ik.batched as batched_ik
from ffsr_pin.analysis.classify import start_states
from ffsr_pin.config import parse_config
from ffsr_pin.follow.engine.rates import BatchModel
from ffsr_pin.follow.ik.batched import (
    isolated_solution_bound,
    seed_count,
    seed_table_for,
    start_targets,
)
from ffsr_pin.follow.ik.seed_table import grid_directions
from ffsr_pin.follow.ik.start import batch_start_joint_angles
from ffsr_pin.problem import Problem

ROOT = Path(__file__).resolve().parents[1]


def exhaustive(problem, quats, monkeypatch):
    """Today's whole search (classify.start_states: quick, then thorough where it finds no branch or several)
    without the table."""
    monkeypatch.setattr(batched_ik, "seed_table_for", lambda problem, bm, bound: None)
    try:
        return start_states(problem, quats)
    finally:
        monkeypatch.undo()


def assert_same(found, reference):
    (q, reasons), (q_ref, reasons_ref) = found, reference
    assert reasons == reasons_ref
    for a, b in zip(q, q_ref):
        assert (a is None) == (b is None)
        if a is not None:
            np.testing.assert_allclose(a, b, atol=1e-9)


@pytest.mark.parametrize("name, count, seed", [("example1", 400, 11), ("example2", 600, 11), ("example2", 600, 7)])
def test_the_seeded_search_picks_the_exhaustive_searchs_branch(name, count, seed, request, monkeypatch):
    """Among the second 600 of Example 2 is an attitude where the quick exhaustive search misses the branch's
    root and the thorough one finds it; the seeded search finds all four roots at once."""
    problem = request.getfixturevalue(name)
    bm = BatchModel(problem.follower.mm)
    quats = random_attitudes(problem, count, seed)
    table = seed_table_for(problem, bm, isolated_solution_bound(problem.robot))
    targets, dims = start_targets(problem, quats)
    conclusive, _, _ = table.search(bm, targets, dims)
    assert conclusive.mean() > 0.95  # the table, not the fallback, decides almost everywhere
    assert_same(start_states(problem, quats), exhaustive(problem, quats, monkeypatch))


def test_the_table_lies_on_the_target_sphere_and_holds_every_root(example2):
    """Its grid points are targets R0ᵀ A of some attitude (|t| = |A|), and its roots solve p(q) = t."""
    bm = BatchModel(example2.follower.mm)
    table = seed_table_for(example2, bm, 4)
    assert seed_table_for(example2, bm, 4) is table  # built once per problem
    np.testing.assert_allclose(np.linalg.norm(table.points, axis=1), np.linalg.norm(example2.path.start), atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(grid_directions(7, 2), axis=1), 1.0, atol=1e-12)
    assert table.complete.all()
    X, _ = bm.positions_and_jacobians(table.roots.reshape(-1, 3))
    np.testing.assert_allclose(X.reshape(table.roots.shape), np.repeat(table.points[:, None], 4, axis=1), atol=1e-9)


def test_the_nearest_grid_point_is_a_k_d_trees(example1, example2):
    """The exhaustive nearest point against scipy's k-d tree, on the table's targets (sphere and circle) and on
    more targets than one chunk, off the sphere too."""
    from scipy.spatial import cKDTree

    from ffsr_pin.follow.ik.seed_table import NEAREST_CHUNK

    rng = np.random.default_rng(5)
    for problem, bound in ((example1, 2), (example2, 4)):
        table = seed_table_for(problem, BatchModel(problem.follower.mm), bound)
        dimension = table.points.shape[1]
        targets = rng.normal(size=(2 * NEAREST_CHUNK + 37, dimension)) * np.linalg.norm(table.points[0])
        targets[::2] *= np.linalg.norm(table.points[0]) / np.linalg.norm(targets[::2], axis=1, keepdims=True)
        np.testing.assert_array_equal(table.nearest(targets), cKDTree(table.points).query(targets)[1])


@pytest.mark.parametrize("bad", [np.nan, np.inf])
def test_a_target_that_is_not_finite_has_no_nearest_point(example2, bad):
    """A NaN's distances are all NaN, whose argmin is 0: refused, not seeded from the table's first point."""
    table = seed_table_for(example2, BatchModel(example2.follower.mm), 4)
    targets = np.repeat(table.points[:1], 3, axis=0)
    targets[1, 0] = bad
    with pytest.raises(ValueError, match="not finite"):
        table.nearest(targets)


def test_the_answer_does_not_depend_on_the_batch(example2):
    bm = BatchModel(example2.follower.mm)
    quats = random_attitudes(example2, 90, 5)
    whole = batch_start_joint_angles(example2, quats, bm)
    order = np.random.default_rng(0).permutation(len(quats))
    parts = [batch_start_joint_angles(example2, quats[order[i : i + 7]], bm) for i in range(0, len(quats), 7)]
    shuffled = [q for part in parts for q in part]
    for i, k in enumerate(order):
        assert (whole[k] is None) == (shuffled[i] is None)
        if whole[k] is not None:
            assert np.array_equal(whole[k], shuffled[i])


def test_an_inconclusive_seeded_search_falls_back_to_the_exhaustive_one(example2, monkeypatch):
    """A table whose seeds all lead to one root leaves every attitude inconclusive: the exhaustive search decides."""
    bm = BatchModel(example2.follower.mm)
    quats = random_attitudes(example2, 40, 8)
    table = seed_table_for(example2, bm, 4)
    one_root = dataclasses.replace(
        table, roots=np.repeat(table.roots[:, :1], 4, axis=1), jacobians=np.repeat(table.jacobians[:, :1], 4, axis=1)
    )
    targets, dims = start_targets(example2, quats)
    assert not one_root.search(bm, targets, dims)[0].any()
    problem = dataclasses.replace(example2)  # a problem of its own, to hold the broken table
    problem.caches.ik_seed_table = one_root
    assert_same(start_states(problem, quats), exhaustive(example2, quats, monkeypatch))


def test_example2_needs_few_passes_per_attitude_for_its_ik(example2):
    """A count, not a time: 210 Pinocchio passes per attitude before the table, 4 roots × about 3 now."""
    bm = BatchModel(example2.follower.mm)
    seed_table_for(example2, bm, 4)
    quats = random_attitudes(example2, 200, 2)
    bm.passes = 0
    batch_start_joint_angles(example2, quats, bm)
    assert bm.passes / len(quats) < 20
    bm.passes = 0
    batch_start_joint_angles(example2, quats, bm, seeds=seed_count(3))  # the exhaustive search alone
    assert bm.passes / len(quats) > 100


def test_the_table_is_not_used_with_angular_momentum_nor_for_a_redundant_arm(example2):
    raw = yaml.safe_load((ROOT / "configs" / "example2.yaml").read_text())
    raw["momentum"] = [0.0, 0.0, 0.3]
    spinning = Problem.from_config(parse_config(raw, "example2 (h ≠ 0)", ROOT / "configs"))
    assert seed_table_for(spinning, BatchModel(spinning.follower.mm), 4) is None
    assert seed_table_for(example2, BatchModel(example2.follower.mm), None) is None
