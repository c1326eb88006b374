"""Time of the section IV plan against a 720-sample θ0 scan on Example 1, as a ratio.

    python scripts/bench_planar.py [--config configs/example1.yaml] [--samples 720] [--workers 0]

Both give the band of inadmissible θ0; the plan to ~1e-6°, the scan to its grid step (0.5° for 720 samples).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", default=str(ROOT / "configs" / "example1.yaml"))
    parser.add_argument("--samples", type=int, default=720)
    parser.add_argument("--workers", type=int, default=0, help="scan processes (0: every core)")
    args = parser.parse_args()

    from ffsr_pin.analysis.scan import scan_theta0
    from ffsr_pin.config import load_config
    from ffsr_pin.planners.planar import plan_planar
    from ffsr_pin.problem import Problem

    config = load_config(args.config)
    problem = Problem.from_config(config)
    started = time.perf_counter()
    plan = plan_planar(problem)
    plan_seconds = time.perf_counter() - started
    started = time.perf_counter()
    scan = scan_theta0(config, args.samples, args.workers, progress=False)
    scan_seconds = time.perf_counter() - started
    print(f"plan  {plan_seconds:8.3f} s   inadmissible {plan.inadmissible_deg}")
    print(f"scan  {scan_seconds:8.3f} s   {args.samples} samples, admissible fraction {scan.admissible_fraction:.4f}")
    print(f"scan / plan = {scan_seconds / plan_seconds:.1f}")


if __name__ == "__main__":
    main()
