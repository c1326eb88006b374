"""Scan throughput on Example 2 (attitudes/s) on one and two cores, and the cost of one follow.

    .venv/bin/python scripts/bench_spatial.py [--samples 512] [--full 4096]

Prints: the SO(3) scan throughput with 1 and 2 worker processes; the time of ``ffsr scan --samples FULL``'s
engine on 2 cores (the issue asks < 60 s for 4096); and the ratio of one follow (the scan's fast follower,
paper attitude, A → B) to one bare evaluation of the rates of eq (8).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from ffsr_pin.analysis.classify import scan_problem
from ffsr_pin.analysis.scan import scan_attitudes
from ffsr_pin.config import load_config
from ffsr_pin.model import attitude as att
from ffsr_pin.model.so3 import so3_grid

ROOT = Path(__file__).resolve().parents[1]


def throughput(config, samples: int, workers: int) -> tuple[float, float]:
    started = time.perf_counter()
    result = scan_attitudes(config, so3_grid(samples), workers=workers, progress=False)
    seconds = time.perf_counter() - started
    return samples / seconds, result.admissible_fraction


def follow_to_rates_ratio(config, repeats: int = 20) -> tuple[float, float, float]:
    problem = scan_problem(config)
    follower = problem.follower
    quaternion = att.check_quaternion(config.initial.quaternion)
    q = problem.start_joint_angles(quaternion)
    started = time.perf_counter()
    for _ in range(repeats):
        follower.follow(q, quaternion)
    follow_time = (time.perf_counter() - started) / repeats
    qs = q + np.random.default_rng(0).normal(scale=1e-3, size=(2000, q.size))  # defeat the terms cache
    started = time.perf_counter()
    for qk in qs:
        follower.rates(0.3, qk, quaternion)
    rates_time = (time.perf_counter() - started) / len(qs)
    return follow_time, rates_time, follow_time / rates_time


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=512)
    parser.add_argument("--full", type=int, default=4096, help="samples of the full 2-core scan (0: skip)")
    args = parser.parse_args()
    config = load_config(ROOT / "configs" / "example2.yaml")
    follow_time, rates_time, ratio = follow_to_rates_ratio(config)
    print(
        f"one follow A→B {follow_time * 1e3:.1f} ms, one rates evaluation {rates_time * 1e6:.1f} µs, ratio {ratio:.0f}"
    )
    for workers in (1, 2):
        rate, fraction = throughput(config, args.samples, workers)
        print(
            f"scan {args.samples} samples, {workers} core(s): {rate:.1f} attitudes/s (admissible fraction {fraction:.3f})"
        )
    if args.full:
        started = time.perf_counter()
        scan_attitudes(config, so3_grid(args.full), workers=2, progress=False)
        print(f"scan {args.full} samples on 2 cores: {time.perf_counter() - started:.1f} s")


if __name__ == "__main__":
    main()
