"""The engine's Pinocchio pass, compiled against the Python loop, alternated in one process (ratios only: the
machine is shared).

    python scripts/bench_pass.py [CONFIG ...] [--attitudes N] [--rounds R]

For each configuration (default: Examples 1 and 2), R rounds, each of them by both paths in turn
(:mod:`ffsr_pin.model.pinocchio_pass`, switched as ``FFSR_PIN_COMPILED=0`` would): the pass per configuration on
256 random joint angles, and one scan chunk's classification of N attitudes (IK at A, follow, stop at the margin)
per attitude, with the passes it made. It prints the medians, the ratio compiled / Python of the classification
pair by pair, and the engine's time per attitude over its passes timed bare by each path (issue 30: the floor).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "scripts"))

from bench import _attitudes  # noqa: E402 (the scripts folder, put on the path above)

from ffsr_pin.analysis.classify import classify_chunk, scan_problem  # noqa: E402
from ffsr_pin.config import load_config  # noqa: E402
from ffsr_pin.follow.engine import engine_for  # noqa: E402
from ffsr_pin.model import pinocchio_pass as pp  # noqa: E402


def compare(config_name: str, count: int, rounds: int) -> None:
    compiled = pp._load()
    if compiled[0] is None:
        print(f"  {config_name}: no compiled pass to compare ({compiled[1].describe()})")
        return
    paths = {"compiled": compiled, "Python": (None, pp.PassPath(False, "bench_pass.py"))}
    problem = scan_problem(load_config(ROOT / "configs" / config_name))
    quats = _attitudes(problem, count)
    classify_chunk(problem, quats[:4])  # the engine and any seed table, built outside the timing
    bm = engine_for(problem).bm
    Q = np.random.default_rng(0).uniform(-np.pi, np.pi, (256, bm.dof))
    per_pass: dict[str, list[float]] = {name: [] for name in paths}
    per_attitude: dict[str, list[float]] = {name: [] for name in paths}
    passes = 0.0
    original = pp._load
    try:
        for _ in range(rounds):
            for name, path in paths.items():
                pp._load = lambda path=path: path
                bm._runner = None  # the next pass builds its runner on this path
                bm._pinocchio_pass(Q[:1], positions=False)  # its first check, outside the timing
                started = time.perf_counter()
                for _ in range(5):
                    bm._pinocchio_pass(Q, positions=False)
                per_pass[name].append((time.perf_counter() - started) / (5 * len(Q)))
                bm.passes = 0
                started = time.perf_counter()
                classify_chunk(problem, quats)
                per_attitude[name].append((time.perf_counter() - started) / count)
                passes = bm.passes / count
    finally:
        pp._load = original
        bm._runner = None

    def median(values: list[float]) -> float:
        return float(np.median(values))

    pairs = [a / b for a, b in zip(per_attitude["compiled"], per_attitude["Python"])]
    engine = median(per_attitude["compiled"])
    print(
        f"  {config_name}: pass per configuration, compiled {median(per_pass['compiled']) * 1e6:5.2f} µs, "
        f"Python loop {median(per_pass['Python']) * 1e6:5.2f} µs"
    )
    print(
        f"  {config_name}: classification per attitude, compiled {engine * 1e3:6.3f} ms, Python loop "
        f"{median(per_attitude['Python']) * 1e3:6.3f} ms: ratio {median(pairs):.3f} "
        f"(pairs {min(pairs):.3f}–{max(pairs):.3f}), {passes:.0f} passes per attitude"
    )
    print(
        f"  {config_name}: the compiled engine per attitude over its passes timed bare: "
        f"{engine / (passes * median(per_pass['compiled'])):5.1f}x the compiled pass, "
        f"{engine / (passes * median(per_pass['Python'])):5.1f}x the Python loop's "
        f"(the Python engine: {median(per_attitude['Python']) / (passes * median(per_pass['Python'])):4.1f}x)"
    )


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("configs", nargs="*", default=["example1.yaml", "example2.yaml"])
    parser.add_argument("--attitudes", type=int, default=512)
    parser.add_argument("--rounds", type=int, default=5)
    args = parser.parse_args()
    print(f"the engine's Pinocchio pass ({pp.pass_path().describe()}), {args.rounds} alternated rounds")
    for name in args.configs:
        compare(name, args.attitudes, args.rounds)
    return 0


if __name__ == "__main__":
    sys.exit(main())
