"""Benchmark of the capture window, as a ratio measured in one run (machines are shared and noisy).

    python scripts/bench_capture.py [--times 256] [--attitudes 64] [--config configs/example1_capture.yaml]

A window of ``--times`` capture times × ``--attitudes`` initial attitudes (ffsr_pin.intercept.window: the inverse
kinematics once per attitude, then every (T, attitude) approach in the batched engine) against a plain scan of as
many attitudes (ffsr_pin.analysis.scan, the engine on the configuration's path), both on one process, timed in
this process's CPU time (the machine is shared). It prints the time per (T, attitude) over the time per scanned
attitude; issue 29 asks for at most 1.5 (exit status 1 above it). The scan's count includes its inverse kinematics
per attitude, which the window does once per attitude for every T.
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
    started = time.process_time()
    window = classify_window(problem, setup.approach, times, attitude_grid(problem, args.attitudes))
    capture_s = time.process_time() - started
    started = time.process_time()
    scan = scan_attitudes(problem, attitude_grid(problem, pairs), workers=1, progress=False)
    scan_s = time.process_time() - started
    per_pair, per_attitude = capture_s / pairs, scan_s / pairs
    ratio = per_pair / per_attitude
    print(f"config                {args.config}")
    print(
        f"window                {args.times} T × {args.attitudes} attitudes = {pairs} pairs in {capture_s:.2f} s "
        f"({per_pair * 1e3:.3f} ms per pair; {window.admissible_fraction:.2f} of the T admissible)"
    )
    print(
        f"plain scan            {pairs} attitudes in {scan_s:.2f} s ({per_attitude * 1e3:.3f} ms per attitude; "
        f"{scan.admissible_fraction:.2f} admissible)"
    )
    print(f"ratio                 {ratio:.3f} per (T, attitude) / per scanned attitude (issue 29: at most 1.5)")
    return 0 if ratio <= 1.5 else 1


if __name__ == "__main__":
    raise SystemExit(main())
