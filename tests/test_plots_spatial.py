"""The spatial snapshots figure: its snapshots are evenly spread in time and its legend names each once.

The follower's samples are its integrator's steps, which crowd where the rates grow. Snapshots taken at evenly
spread *indices* bunched there: the UR5 report's motion legend listed "t = 15 s" twice, and a UR5 motion that runs
into a DS at t = 10 s gave "t = 10 s" four times.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from ffsr_pin.config import load_config
from ffsr_pin.plots.spatial import snapshot_samples, snapshots_figure, time_labels
from ffsr_pin.problem import Problem

ROOT = Path(__file__).resolve().parent.parent


def test_snapshots_of_steps_that_crowd_near_a_singularity_are_evenly_spread_in_time():
    times = 10.0 * (1.0 - np.geomspace(1.0, 1e-4, 400))  # steps shrinking towards t = 10 s, as near a DS
    picks = snapshot_samples(times, 6)
    assert np.allclose(times[picks], np.linspace(0.0, times[-1], 6), atol=np.max(np.diff(times)))
    labels = time_labels(times[picks])
    assert labels == ["t = 0 s", "t = 2 s", "t = 4 s", "t = 6 s", "t = 8 s", "t = 10 s"]


def test_time_labels_take_the_decimals_that_tell_instants_apart():
    assert time_labels(np.array([0.0, 0.4, 0.8])) == ["t = 0.0 s", "t = 0.4 s", "t = 0.8 s"]
    assert time_labels(np.array([14.6, 15.4])) == ["t = 14.6 s", "t = 15.4 s"]  # not "t = 15 s" twice
    assert time_labels(np.array([0.0, 20.0])) == ["t = 0 s", "t = 20 s"]


@pytest.mark.filterwarnings("ignore:.*triangle inequality")
def test_the_figure_of_a_followed_motion_names_evenly_spread_instants_once():
    problem = Problem.from_config(load_config(ROOT / "configs" / "example2.yaml"))
    quaternion = np.array([0.2, 0.5, 0.3, np.sqrt(1.0 - 0.38)])
    result = problem.follower.follow(problem.start_joint_angles(quaternion), quaternion)
    assert np.ptp(np.diff(result.times)) > 1.0  # the steps are uneven: evenly spread indices are not even in time
    figure = snapshots_figure(problem, result, None, "snapshots")
    labels = [text.get_text() for text in figure.axes[0].get_legend().get_texts()]
    assert len(labels) == 6 and len(set(labels)) == 6
    shown = np.array([float(label.split()[2]) for label in labels])
    assert np.allclose(shown, np.linspace(0.0, result.times[-1], 6), atol=np.max(np.diff(result.times)))
