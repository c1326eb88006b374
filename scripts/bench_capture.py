"""Benchmark of the capture window, as a ratio measured in one run (machines are shared and noisy).

    python scripts/bench_capture.py [--times 256] [--attitudes 64] [--rounds 4] [--config configs/example1_capture.yaml]

A window of ``--times`` capture times × ``--attitudes`` initial attitudes (ffsr_pin.intercept.window: the inverse
kinematics once per attitude, then every (T, attitude) approach in the batched engine) against a plain scan of as
many attitudes (ffsr_pin.analysis.scan, the engine on the configuration's path), both on one process, timed in
this process's CPU time (the machine is shared). The work is split into ``--rounds`` rounds, each a slice of the
capture times and the same number of scanned attitudes, the two alternated (A B, then B A, ...) so that a change in
the machine's load falls on both (with the default 4 rounds of 64 T × 64 attitudes, each round's window is one
engine batch of ENGINE_CHUNK = 4096 pairs, as the whole window's batches are). It prints the time per
(T, attitude) over the time per scanned attitude; issue 29 asks for at most 1.5 (exit status 1 above it). The
scan's count includes its inverse kinematics per attitude, which the window does once per attitude for every T
(once per round here).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--times", type=int, default=256)
    parser.add_argument("--attitudes", type=int, default=64)
    parser.add_argument("--config", default=str(ROOT / "configs" / "example1_capture.yaml"))
    parser.add_argument("--rounds", type=int, default=4)
    args = parser.parse_args()

    from ffsr_pin.analysis.scan import scan_attitudes
    from ffsr_pin.config import load_config
    from ffsr_pin.intercept.plan import attitude_grid, capture_setup
    from ffsr_pin.intercept.window import classify_window
    from ffsr_pin.problem import Problem

    problem = Problem.from_config(load_config(args.config))
    setup = capture_setup(problem)
    times = np.linspace(*setup.settings.window, args.times)
    pairs = args.times * args.attitudes
    quaternions, scanned = attitude_grid(problem, args.attitudes), attitude_grid(problem, pairs)
    capture_s = scan_s = 0.0
    admissible = scan_admissible = 0.0
    for r, (slice_t, slice_a) in enumerate(
        zip(np.array_split(np.arange(args.times), args.rounds), np.array_split(np.arange(pairs), args.rounds))
    ):
        for part in ("window", "scan") if r % 2 == 0 else ("scan", "window"):
            started = time.process_time()
            if part == "window":
                window = classify_window(problem, setup.approach, times[slice_t], quaternions)
                capture_s += time.process_time() - started
                admissible += window.admissible_fraction * slice_t.size / args.times
            else:
                scan = scan_attitudes(problem, scanned[slice_a], workers=1, progress=False)
                scan_s += time.process_time() - started
                scan_admissible += scan.admissible_fraction * slice_a.size / pairs
    per_pair, per_attitude = capture_s / pairs, scan_s / pairs
    ratio = per_pair / per_attitude
    print(f"config                {args.config} ({args.rounds} alternated rounds)")
    print(
        f"window                {args.times} T × {args.attitudes} attitudes = {pairs} pairs in {capture_s:.2f} s "
        f"({per_pair * 1e3:.3f} ms per pair; {admissible:.2f} of the T admissible)"
    )
    print(
        f"plain scan            {pairs} attitudes in {scan_s:.2f} s ({per_attitude * 1e3:.3f} ms per attitude; "
        f"{scan_admissible:.2f} admissible)"
    )
    print(f"ratio                 {ratio:.3f} per (T, attitude) / per scanned attitude (issue 29: at most 1.5)")
    return 0 if ratio <= 1.5 else 1


if __name__ == "__main__":
    raise SystemExit(main())
