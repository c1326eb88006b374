"""An estimate of the least joint travel Σⱼ ∫|q̇ⱼ| dt of any arm-only manoeuvre of a planar 2-joint arm (Example 1).

    python scripts/travel_lower_bound.py [CONFIG] [--from-theta0 150] [--to-theta0 355.703107464] [--step 0.1]
        [--bin 0.0025]

With zero momentum, eq (1) gives dθ0 = a1(q) dq1 + a2(q) dq2: the base angle a joint path reaches depends on the
path only, not on its timing. A breadth-first search over a grid of (q1, q2) of spacing ``--step`` [rad] (q2
periodic) that carries the base angle added along each grid step (a_j at the step's midpoint, from Pinocchio's
centroidal map, in bins of ``--bin`` [rad]) reaches, after k steps, every (q, θ0) that a staircase path of L1
length k·step reaches; the first k at which the end state (the path's start at the target, q2 modulo 2π) is reached
at the target angle (θ_target + 2πm, within 6 bins) is the least travel of such paths. Any path's travel is
approximated by staircases of the same L1 length as the grid shrinks, so this estimates the least travel of every
motion of the joints; it is not a bound: the grid snaps the start and the end by up to half a step, and the bins
round each step's angle (Example 1 from 150°: 13.4 rad at --step 0.2 --bin 0.005, 13.9 rad at the default). It takes
about a quarter of an hour at the default resolution.
"""

from __future__ import annotations

import argparse
import warnings

import numpy as np


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("config", nargs="?", default="configs/example1.yaml")
    parser.add_argument("--from-theta0", type=float, default=150.0)
    parser.add_argument("--to-theta0", type=float, default=355.703107464)
    parser.add_argument("--step", type=float, default=0.1)
    parser.add_argument("--bin", type=float, default=0.0025)
    parser.add_argument("--max-travel", type=float, default=20.0)
    args = parser.parse_args()
    warnings.simplefilter("ignore")
    import ffsr_pin
    from ffsr_pin.manoeuvre.attitude import BaseRate
    from ffsr_pin.manoeuvre.join import path_start_state
    from ffsr_pin.model import attitude as att

    problem = ffsr_pin.load(args.config).problem
    if not problem.robot.planar or problem.robot.dof != 2:
        raise SystemExit("travel_lower_bound: a planar robot with 2 joints only")
    rate = BaseRate(problem.follower)
    q_from = problem.start_joint_angles(att.planar_quaternion(np.radians(args.from_theta0)))
    q_end = path_start_state(problem, att.planar_quaternion(np.radians(args.to_theta0))).q
    h, n2 = args.step, int(round(2.0 * np.pi / args.step))
    h2 = 2.0 * np.pi / n2
    turn = np.radians(args.to_theta0 - args.from_theta0)
    reach = args.max_travel / 2.0 + abs(q_end[0] - q_from[0])
    q1 = q_from[0] + h * np.arange(-int(reach / h), int(reach / h) + 1)
    q2 = q_from[1] + h2 * np.arange(n2)

    def slope(q: np.ndarray, joint: int) -> float:
        unit = np.zeros(2)
        unit[joint] = 1.0
        return float(rate(q, unit, np.eye(3), np.zeros(3))[2])

    shift1 = np.rint(np.array([[slope(np.array([a + h / 2, b]), 0) for b in q2] for a in q1]) * h / args.bin)
    shift2 = np.rint(np.array([[slope(np.array([a, b + h2 / 2]), 1) for b in q2] for a in q1]) * h2 / args.bin)
    span = np.arange(-args.max_travel, args.max_travel, args.bin)
    bins = np.arange(span.size)
    zero = int(np.argmin(np.abs(span)))
    i_end = int(np.argmin(np.abs(q1 - q_end[0])))
    j_end = int(np.argmin(np.abs((q2 - q_end[1] + np.pi) % (2.0 * np.pi) - np.pi)))
    goals = [int(round((turn + 2.0 * np.pi * m - span[0]) / args.bin)) for m in range(-3, 4)]
    goals = [g for g in goals if 0 <= g < span.size]

    def shifted(block: np.ndarray, shift: np.ndarray) -> np.ndarray:  # out[..., t] = block[..., t − shift]
        index = bins[None, None, :] - shift[..., None].astype(int)
        inside = (index >= 0) & (index < span.size)
        return np.take_along_axis(block, np.clip(index, 0, span.size - 1), axis=2) & inside

    reached = np.zeros((q1.size, n2, span.size), dtype=bool)
    reached[int(np.argmin(np.abs(q1 - q_from[0]))), 0, zero] = True
    for k in range(1, int(args.max_travel / h) + 1):
        new = np.zeros_like(reached)
        new[1:] |= shifted(reached[:-1], shift1[:-1])
        new[:-1] |= shifted(reached[1:], -shift1[:-1])
        new |= np.roll(shifted(reached, shift2), 1, axis=1)
        new |= shifted(np.roll(reached, -1, axis=1), -shift2)
        reached = new
        if any(reached[i_end, j_end, max(g - 6, 0) : g + 7].any() for g in goals):
            print(f"least joint travel about {k * h:.2f} rad ({k} grid steps of {h:g} rad)")
            return
    print(f"the end state is not reached within {args.max_travel:g} rad of travel")


if __name__ == "__main__":
    main()
