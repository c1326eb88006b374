"""The batched engine's cost per lockstep at small batches, this tree against a baseline, and their results compared.

    python scripts/bench_lockstep.py [--baseline REV] [--rounds 5] [--compare N] [--no-timing]

The planners call the engine with small batches, one after the other (the spatial robust start classifies 128
attitudes, then pattern-search iterations of 24; issue 30): there a lockstep's cost is its steps' fixed cost, the
numpy calls per right-hand side, not its rows. For Examples 1 and 2 this times, on one process, the lockstep of 24
and of 128 attitudes (the engine's follow from their IK starts, stopping at the margin) and the whole
``classify_chunk`` (IK at A, then that follow), in this tree and in the tree at ``--baseline`` (default 67c910b,
main when this work began, extracted with ``git archive``, with this tree's compiled Pinocchio pass copied in), each
in a child process with ``PYTHONPATH`` set to its tree, alternated, ``--rounds`` times each. It prints the medians
and the median of the rounds' ratios (machines are shared and noisy: no absolute claims).

``--compare N``: the classifications of N attitudes of Examples 1 and 2, the UR5 and the xArm7 from both trees and
their largest differences (verdicts, stop reasons, min |measure|, stop fraction, pointing margins); then every array
of the engine's result followed to the end (no margin stop) from the same IK starts, on those and on the pointing,
pose, arc, polyline and spline configs, compared bit for bit.
"""

from __future__ import annotations

import argparse
import json
import os
import pickle
import subprocess
import sys
from pathlib import Path

import numpy as np
from trees import baseline_tree  # this folder's module (a script's folder is on sys.path)

ROOT = Path(__file__).resolve().parents[1]
TIMED = ("example1", "example2")
COMPARED = ("example1", "example2", "ur5_spacecraft", "xarm7_spacecraft")
FOLLOWED = COMPARED + (
    "example2_pointing",
    "ur5_spacecraft_pose",
    "example1_arc",
    "example1_polyline",
    "example2_spline",
)
SIZES = (24, 128)

CHILD = r"""
import pickle, sys, time, warnings
warnings.simplefilter("ignore")
import numpy as np
from ffsr_pin.analysis.classify import classify_chunk, scan_problem
from ffsr_pin.config import load_config
from ffsr_pin.model import attitude as att
from ffsr_pin.model.so3 import so3_grid
from ffsr_pin.problem import Problem

def attitudes(problem, count):
    if problem.robot.planar:
        return np.array([att.planar_quaternion(t) for t in np.arange(count) * 2 * np.pi / count])
    return so3_grid(count)

mode, root, names, count = sys.argv[1], sys.argv[2], sys.argv[3].split(","), int(sys.argv[4])
out = {}
for name in names:
    problem = scan_problem(Problem.from_config(load_config(f"{root}/configs/{name}.yaml")))
    quaternions = attitudes(problem, max(count, 8))
    classify_chunk(problem, quaternions[:8])  # built: the engine, its pass, the IK tables
    if mode == "time":  # the lockstep alone (the engine's follow from the IK starts), then the whole chunk
        from ffsr_pin.follow.engine import engine_for
        from ffsr_pin.follow.ik.start import start_states
        joints, _ = start_states(problem, quaternions[:count])
        ok = [k for k, q in enumerate(joints) if q is not None]
        starts = np.array([joints[k] for k in ok]), quaternions[ok]
        start = time.perf_counter()
        engine_for(problem).follow(*starts, stop_at_margin=True)
        lockstep = time.perf_counter() - start
        start = time.perf_counter()
        classify_chunk(problem, quaternions[:count])
        out[name] = (lockstep, time.perf_counter() - start)
    elif mode == "results":
        out[name] = [s.to_json() for s in classify_chunk(problem, quaternions[:count])]
    else:  # followed to the end (no margin stop) from the IK starts: every array of the engine's result
        from ffsr_pin.follow.engine import engine_for
        from ffsr_pin.follow.ik.start import start_states
        joints, _ = start_states(problem, quaternions[:count])
        ok = [k for k, q in enumerate(joints) if q is not None]
        result = engine_for(problem).follow(np.array([joints[k] for k in ok]), quaternions[ok], stop_at_margin=False)
        out[name] = {k: np.asarray(v) for k, v in vars(result).items() if not isinstance(v, (str, float))}
sys.stdout.buffer.write(pickle.dumps(out))
"""


def run(tree: Path, mode: str, names: tuple[str, ...], count: int) -> dict:
    env = {**os.environ, "PYTHONPATH": str(tree), "PYTHONDONTWRITEBYTECODE": "1"}
    done = subprocess.run(
        [sys.executable, "-c", CHILD, mode, str(ROOT), ",".join(names), str(count)],
        env=env,
        capture_output=True,
        check=True,
        cwd=tree,
    )
    return pickle.loads(done.stdout)


def timings(trees: dict[str, Path], rounds: int) -> None:
    print(f"one process, median of {rounds} alternated rounds [ms]: the lockstep (the engine's follow from the IK")
    print("starts, stopping at the margin), and classify_chunk (IK at A, then that follow); the ratio is the median")
    print("of the rounds' ratios (this tree / baseline, each pair timed one after the other)")
    print(f"{'config':<12} {'size':>5} {'what':<15} {'baseline':>10} {'this tree':>10} {'ratio':>7}")
    for count in SIZES:
        seen: dict[str, list[dict]] = {label: [] for label in trees}
        for _ in range(rounds):
            for label, tree in trees.items():
                seen[label].append(run(tree, "time", TIMED, count))
        for name in TIMED:
            for part, what in enumerate(("lockstep", "classify_chunk")):
                base = np.array([r[name][part] for r in seen["baseline"]]) * 1e3
                new = np.array([r[name][part] for r in seen["this tree"]]) * 1e3
                ratio = np.median(new / base)  # of the pairs timed one after the other
                print(
                    f"{name:<12} {count:>5} {what:<15} {np.median(base):>10.1f} {np.median(new):>10.1f} {ratio:>7.2f}"
                )


def compare(trees: dict[str, Path], count: int) -> None:
    print(f"\nclassifications of {count} attitudes, this tree against the baseline")
    results = {label: run(tree, "results", COMPARED, count) for label, tree in trees.items()}
    for name in COMPARED:
        a, b = results["baseline"][name], results["this tree"][name]
        verdicts = sum(x["admissible"] != y["admissible"] or x["stop_reason"] != y["stop_reason"] for x, y in zip(a, b))
        worst = {}
        for key in ("min_abs_measure", "stop_fraction", "pointing_margin_deg"):
            pairs = [(x.get(key), y.get(key)) for x, y in zip(a, b) if x.get(key) is not None]
            diffs = [abs(x - y) for x, y in pairs if not (np.isnan(x) and np.isnan(y))]
            worst[key] = max(diffs, default=0.0)
        same = sum(json.dumps(x) == json.dumps(y) for x, y in zip(a, b))
        print(
            f"{name:<18} verdicts/reasons differing {verdicts}, bit-identical samples {same}/{len(a)}, max |Δ| "
            + ", ".join(f"{k} {v:.3g}" for k, v in worst.items())
        )
    print(f"\nfollowed to the end (stop_at_margin=False) from the IK starts of {count} attitudes: every result array")
    followed = {label: run(tree, "follow", FOLLOWED, count) for label, tree in trees.items()}
    for name in FOLLOWED:
        a, b = followed["baseline"][name], followed["this tree"][name]
        differing = [k for k in a if not np.array_equal(a[k], b[k], equal_nan=a[k].dtype.kind == "f")]
        worst = max((np.nanmax(np.abs(a[k] - b[k])) for k in differing if a[k].dtype.kind == "f"), default=0.0)
        print(f"{name:<20} arrays differing: {differing or 'none'} (max |Δ| {worst:.3g})")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--baseline", default="main")
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--compare", type=int, default=0, metavar="N")
    parser.add_argument("--no-timing", action="store_true")
    args = parser.parse_args()
    trees = {"baseline": baseline_tree(args.baseline, with_compiled_pass=True), "this tree": ROOT}
    if not args.no_timing:
        timings(trees, args.rounds)
    if args.compare:
        compare(trees, args.compare)


if __name__ == "__main__":
    main()
