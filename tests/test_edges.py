"""The planar edge finder (roots of min_σ S(θ0) − S0) against section IV's tangency method and against scans."""

from __future__ import annotations

import pytest

from ffsr_pin.analysis.scan import scan_theta0
from ffsr_pin.config import parse_config
from ffsr_pin.planners import AGREEMENT_DEG, plan
from ffsr_pin.planners.edges import MarginGap, edge_problem, planar_edges
from ffsr_pin.planners.planar import plan_planar
from ffsr_pin.problem import Problem


def variant(example1, **sections):
    """Example 1 with some sections replaced (a coarse 5° bracketing grid keeps these runs short)."""
    raw = {**example1.config.raw, "plan": {"edge_samples": 72}, **sections}
    return Problem.from_config(parse_config(raw, "example1 (variant)", example1.config.folder))


def inside(theta: float, intervals: list[list[float]]) -> bool:
    return any((theta - a) % 360.0 <= (b - a) % 360.0 for a, b in intervals)


def distance_to_edges(theta: float, edges: list[float]) -> float:
    return min(abs((theta - e + 180.0) % 360.0 - 180.0) for e in edges)


def test_example1_edge_finder_agrees_with_the_tangency_method(example1):
    result = plan(example1)
    check = result.extras["cross_check"]
    assert len(check["edge_finder_edges_deg"]) == 2
    assert check["agree"] and check["max_difference_deg"] <= AGREEMENT_DEG
    assert result.extras["edge_finder"]["inadmissible_deg"][0] == pytest.approx(
        result.inadmissible_deg[0], abs=AGREEMENT_DEG
    )
    # Each edge is located to 1e-3°: f changes sign across it.
    gap = MarginGap(edge_problem(example1))
    for edge in result.extras["edge_finder"]["edges"]:
        assert edge["kind"] == "margin"
        below, above = gap(edge["theta0_deg"] - 1e-3), gap(edge["theta0_deg"] + 1e-3)
        assert below * above < 0


@pytest.mark.parametrize(
    "sections",
    [
        {"singularity": {"measure": "augmented", "margin": 20.0}},  # a wider margin
        {"momentum": [0.0, 0.0, 0.5]},  # h_CM ≠ 0: integrated in time under the quintic law
    ],
    ids=["margin-20", "h_cm-0.5"],
)
def test_edge_finder_agrees_with_the_tangency_method_on_other_straight_lines(example1, sections):
    result = plan(variant(example1, **sections))
    check = result.extras["cross_check"]
    assert len(check["tangency_edges_deg"]) == 2 and check["agree"], check


def test_tangency_with_momentum_agrees_with_a_scan(example1):
    """Section IV with h_CM ≠ 0 (the integration in time, eqs 29–32) against a scan that knows nothing of it."""
    problem = variant(example1, momentum=[0.0, 0.0, -2.0])
    band = plan_planar(problem)
    still = plan_planar(example1)
    assert len(band.edges_deg) == 2
    assert distance_to_edges(band.edges_deg[0], still.edges_deg) > 1.0  # the momentum really moves the band
    scan = scan_theta0(problem.config, 180, progress=False)
    step = 360.0 / 180
    for sample in scan.samples:
        if distance_to_edges(sample.theta0_deg, band.edges_deg) < 1e-3:
            continue
        assert sample.admissible == (not inside(sample.theta0_deg, band.inadmissible_deg)), sample.theta0_deg
    # The scan's class changes exactly in the grid cells that hold the band's edges.
    changes = [
        s.theta0_deg for s, t in zip(scan.samples, scan.samples[1:] + scan.samples[:1]) if s.admissible != t.admissible
    ]
    assert len(changes) == 2
    for theta in changes:
        assert 0.0 <= min((e - theta) % 360.0 for e in band.edges_deg) <= step


def test_edges_without_a_margin_are_refused(example1):
    from ffsr_pin.errors import FfsrError

    with pytest.raises(FfsrError, match="margin"):
        planar_edges(variant(example1, singularity={"measure": "augmented", "margin": 0.0}))


def test_the_root_searches_split_over_two_processes_give_what_one_process_gives(example1, monkeypatch):
    """``beside``: the second half of the brackets in a forked child (CallBeside), the first here; the same
    edges, evaluations and intervals, and the child really refined some (its MarginGap's follows are not ours)."""
    from tqdm import tqdm

    import ffsr_pin.processes as processes
    from ffsr_pin.planners import edges as edges_module

    if tqdm.monitor is not None:  # an earlier test's progress bar left tqdm's monitor thread: CallBeside would not fork
        tqdm.monitor.exit()
    monkeypatch.setattr(tqdm, "monitor", None)
    monkeypatch.setattr(tqdm, "monitor_interval", 0)
    problem = variant(example1)
    alone = planar_edges(problem, workers=1)
    forked = []
    original = processes.CallBeside.__init__

    def spy(self, function, *args, parallel=True):
        original(self, function, *args, parallel=parallel)
        forked.append(self.pid)

    monkeypatch.setattr(processes.CallBeside, "__init__", spy)
    follows = []
    original_gap = edges_module.MarginGap.__init__

    def gap_spy(self, problem):
        original_gap(self, problem)
        follows.append(self)

    monkeypatch.setattr(edges_module.MarginGap, "__init__", gap_spy)
    split = planar_edges(problem, workers=1, beside=True)
    assert len(alone.edges) == 2 and forked and forked[0] is not None
    assert [e.to_json() for e in split.edges] == [e.to_json() for e in alone.edges]
    assert (split.inadmissible_deg, split.admissible_deg) == (alone.inadmissible_deg, alone.admissible_deg)
    here = follows[0].follows
    assert 0 < here < sum(e.evaluations for e in alone.edges)  # only the first bracket's follows ran here
