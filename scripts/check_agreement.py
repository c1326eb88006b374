"""Issue 23's agreement check: the batched engine against the accurate per-sample follower on random attitudes.

    python scripts/check_agreement.py [CONFIG ...] [--samples N] [--margin S0]

For each configuration (default: the UR5 on a position task and on a 6-D task), N random attitudes of a 4096-point
SO(3) grid (seeded) are classified by the batched engine (``classify_chunk``, the scan's path) and, one by one, by the
accurate follower (``Problem.from_config``'s tolerances). It prints the agreement and, for each disagreement, the
accurate follower's smallest measure followed through the margin, as a fraction of S0 off it (issue 23 asks ≥ 99.5 %
agreement, disagreements within 1 % of S0). Not a test: it follows hundreds of attitudes accurately (minutes).
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from ffsr_pin.analysis.classify import classify, classify_chunk, scan_problem  # noqa: E402
from ffsr_pin.config import load_config  # noqa: E402
from ffsr_pin.model.so3 import so3_grid  # noqa: E402
from ffsr_pin.problem import Problem  # noqa: E402

DEFAULTS = ("configs/ur5_spacecraft.yaml", "configs/ur5_spacecraft_pose.yaml")


def agreement(config_path: Path, samples: int, margin: float | None) -> None:
    config = load_config(config_path)
    if margin is not None:
        config = dataclasses.replace(config, singularity=dataclasses.replace(config.singularity, margin=margin))
    accurate = Problem.from_config(config)
    batched_problem = scan_problem(accurate)
    quats = so3_grid(4096)[np.random.default_rng(0).choice(4096, samples, replace=False)]
    started = time.perf_counter()
    batched = classify_chunk(batched_problem, quats)
    t_batched = time.perf_counter() - started
    started = time.perf_counter()
    reference = [classify(accurate, q) for q in quats]
    t_accurate = time.perf_counter() - started
    S0 = abs(accurate.follower.margin)
    disagreements = [(b, a) for b, a in zip(batched, reference) if b.admissible != a.admissible]
    followed = sum(
        a.reached or a.stop_reason not in ("out_of_reach", "no_branch", "ambiguous_branch") for a in reference
    )
    agree = 1.0 - len(disagreements) / samples
    print(
        f"{config_path.name}: {samples} attitudes ({followed} with a start), S0 = {S0:g}: agreement {agree:.2%} "
        f"({len(disagreements)} disagree); admissible {sum(a.admissible for a in reference)} (accurate), "
        f"{sum(b.admissible for b in batched)} (engine); {t_batched:.1f} s engine, {t_accurate:.1f} s accurate"
    )
    for b, a in disagreements:
        through = classify(accurate, b.quaternion, stop_at_margin=False)
        print(
            f"  {np.round(b.quaternion, 4).tolist()}: engine {b.stop_reason}, accurate {a.stop_reason}; accurate min "
            f"|measure| through the margin {through.min_abs_measure:.6g}, {abs(through.min_abs_measure - S0) / S0:.2%} of S0 off it"
        )


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("configs", nargs="*", default=list(DEFAULTS))
    parser.add_argument("--samples", type=int, default=512)
    parser.add_argument("--margin", type=float, help="override singularity.margin (S0)")
    args = parser.parse_args()
    for name in args.configs:
        agreement(ROOT / name if not Path(name).is_absolute() else Path(name), args.samples, args.margin)
    return 0


if __name__ == "__main__":
    sys.exit(main())
