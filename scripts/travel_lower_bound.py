"""An estimate of the least joint travel Σⱼ ∫|q̇ⱼ| dt of any arm-only manoeuvre of a planar 2-joint arm (Example 1).

    python scripts/travel_lower_bound.py [CONFIG] [--from-theta0 150] [--to-theta0 355.703107464] [--step 0.1]
        [--bin 0.0025] [--path] [--refine [--tolerance-deg 1]] [--random-seeds K]

With zero momentum, eq (1) gives dθ0 = a1(q) dq1 + a2(q) dq2: the base angle a joint path reaches depends on the
path only, not on its timing. A breadth-first search over a grid of (q1, q2) of spacing ``--step`` [rad] (q2
periodic) that carries the base angle added along each grid step (a_j at the step's midpoint, from Pinocchio's
centroidal map, in bins of ``--bin`` [rad]) reaches, after k steps, every (q, θ0) that a staircase path of L1
length k·step reaches; the first k at which the end state (the path's start at the target, each joint's angle also
one turn either way, q2 modulo 2π) is reached at the target angle (θ_target + 2πm, within 6 bins) is the least
travel of such paths. Any path's travel is approximated by staircases of the same L1 length as the grid shrinks,
so this estimates the least travel of every motion of the joints; it is not a bound: the grid snaps the start and
the end by up to half a step, and the bins round each step's angle. It takes about a quarter of an hour at the
default resolution; ``--path`` also keeps every step's reached set (bit-packed, about 20 MB per step at the
default resolution, so use it with a coarser grid) and prints the staircase found: each joint's net turns and
travel, and its corners.

Example 1 from 150° to the recommended start: 13.4 rad at --step 0.2 --bin 0.005 (a minute and a half), 13.9 rad
at the default, 13.60 rad at --step 0.08 --bin 0.002 --max-travel 16 (47 minutes, 7 GB): the estimate does not
converge monotonically. The staircase found winds joint 2 (the elbow) one whole turn (+2π) while q1 dips to −4.3 rad and
comes back, θ0 turning −152.7° (−154.3° wanted, 1.7° inside the coarse grid's window); the shipped manoeuvre
keeps q2 inside one turn, and its family cannot wind a joint (the end state is the path's start, q2 = 2.07 rad).
Allowing joint 1 a whole turn either way at the end does not shorten it.

``--refine`` turns the staircase into a motion: the least-travel polyline near it that reaches the target within
``--tolerance-deg`` (:mod:`ffsr_pin.manoeuvre.least_travel`), with the base angle it reaches by the manoeuvre's accurate
integrator of eq (9). Example 1 from 150°, seeded at --step 0.2 --bin 0.005 (two minutes): 13.909 rad, 1° short of
the target's turn, the accurate integrator within 1e-7°; 13.974 rad with --tolerance-deg 1e-7. ``--random-seeds K``
skips the grid and refines K random smooth paths in each of the nine winding classes of the end state instead (each
joint −1, 0 or +1 turn; about a minute per path), to show how the grid's seed compares.
"""

from __future__ import annotations

import argparse
import warnings
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from ffsr_pin.problem import Problem


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("config", nargs="?", default="configs/example1.yaml")
    parser.add_argument("--from-theta0", type=float, default=150.0)
    parser.add_argument("--to-theta0", type=float, default=355.703107464)
    parser.add_argument("--step", type=float, default=0.1)
    parser.add_argument("--bin", type=float, default=0.0025)
    parser.add_argument("--max-travel", type=float, default=20.0)
    parser.add_argument("--path", action="store_true", help="print the staircase found (memory: see the docstring)")
    parser.add_argument("--refine", action="store_true", help="also the least-travel path near it (implies --path)")
    parser.add_argument("--tolerance-deg", type=float, default=1.0, help="the target's tolerance, for --refine")
    parser.add_argument(
        "--random-seeds", type=int, default=0, help="only refine K random paths in each winding class, no grid search"
    )
    args = parser.parse_args()
    args.path = args.path or args.refine
    warnings.simplefilter("ignore")
    import ffsr_pin
    from ffsr_pin.manoeuvre.join import path_start_state
    from ffsr_pin.manoeuvre.least_travel import Connection
    from ffsr_pin.model import attitude as att

    problem = ffsr_pin.load(args.config).problem
    if not problem.robot.planar or problem.robot.dof != 2:
        raise SystemExit("travel_lower_bound: a planar robot with 2 joints only")
    try:
        connection = Connection(problem)
    except ValueError as refused:
        raise SystemExit(f"travel_lower_bound: {refused}") from None
    q_from = problem.start_joint_angles(att.planar_quaternion(np.radians(args.from_theta0)))
    q_end = path_start_state(problem, att.planar_quaternion(np.radians(args.to_theta0))).q
    h, n2 = args.step, int(round(2.0 * np.pi / args.step))
    h2 = 2.0 * np.pi / n2
    turn = np.radians(args.to_theta0 - args.from_theta0)
    reach = args.max_travel / 2.0 + abs(q_end[0] - q_from[0])
    q1 = q_from[0] + h * np.arange(-int(reach / h), int(reach / h) + 1)
    q2 = q_from[1] + h2 * np.arange(n2)
    if args.random_seeds:
        return random_seeds(problem, q_from, q_end, args)

    def slopes(offset: np.ndarray, joint: int) -> np.ndarray:  # a_joint at each grid point + offset
        grid = np.stack(np.meshgrid(q1, q2, indexing="ij"), axis=-1).reshape(-1, 2) + offset
        return connection.rates(grid)[:, joint].reshape(q1.size, q2.size)

    shift1 = np.rint(slopes(np.array([h / 2, 0.0]), 0) * h / args.bin)
    shift2 = np.rint(slopes(np.array([0.0, h2 / 2]), 1) * h2 / args.bin)
    shift1, shift2 = shift1.astype(int), shift2.astype(int)
    span = np.arange(-args.max_travel, args.max_travel, args.bin)
    bins = np.arange(span.size)
    zero = int(np.argmin(np.abs(span)))
    ends = [q_end[0] + 2.0 * np.pi * w for w in (0, -1, 1)]  # joint 1 at the end, also one turn either way
    i_ends = [int(np.argmin(np.abs(q1 - e))) for e in ends if q1[0] <= e <= q1[-1]]
    j_end = int(np.argmin(np.abs((q2 - q_end[1] + np.pi) % (2.0 * np.pi) - np.pi)))
    goals = [int(round((turn + 2.0 * np.pi * m - span[0]) / args.bin)) for m in range(-3, 4)]
    goals = [g for g in goals if 0 <= g < span.size]

    def shifted(block: np.ndarray, shift: np.ndarray) -> np.ndarray:  # out[..., t] = block[..., t − shift]
        index = bins[None, None, :] - shift[..., None]
        inside = (index >= 0) & (index < span.size)
        return np.take_along_axis(block, np.clip(index, 0, span.size - 1), axis=2) & inside

    reached = np.zeros((q1.size, n2, span.size), dtype=bool)
    reached[int(np.argmin(np.abs(q1 - q_from[0]))), 0, zero] = True
    layers = [np.packbits(reached, axis=2)] if args.path else []
    for k in range(1, int(args.max_travel / h) + 1):
        new = np.zeros_like(reached)
        new[1:] |= shifted(reached[:-1], shift1[:-1])
        new[:-1] |= shifted(reached[1:], -shift1[:-1])
        new |= np.roll(shifted(reached, shift2), 1, axis=1)
        new |= shifted(np.roll(reached, -1, axis=1), -shift2)
        reached = new
        if args.path:
            layers.append(np.packbits(reached, axis=2))
        hits = [(i, b) for i in i_ends for g in goals for b in range(max(g - 6, 0), g + 7) if reached[i, j_end, b]]
        if hits:
            print(f"least joint travel about {k * h:.2f} rad ({k} grid steps of {h:g} rad)")
            if args.path:
                path = staircase(layers, hits[0], j_end, shift1, shift2, q1, q2, span)
                if args.refine:
                    refine(problem, q_from, path[:, :2], args)
            return
    print(f"the end state is not reached within {args.max_travel:g} rad of travel")


def staircase(layers, hit, j_end, shift1, shift2, q1, q2, span) -> np.ndarray:
    """Trace the staircase back from ``hit`` (q1 index, bin) through the reached sets ``layers``, and print it."""
    n2, size = q2.size, span.size

    def was_reached(k: int, i: int, j: int, b: int) -> bool:
        return 0 <= i < q1.size and 0 <= b < size and bool(np.unpackbits(layers[k][i, j], count=size)[b])

    (i, b), j = hit, j_end
    cells = [(i, j, b)]
    for k in range(len(layers) - 2, -1, -1):  # each step's predecessor, as the search's four moves undone
        before = [
            (i - 1, j, b - shift1[i - 1, j]) if i > 0 else None,
            (i + 1, j, b + shift1[i, j]) if i + 1 < q1.size else None,
        ]
        before += [(i, (j - 1) % n2, b - shift2[i, (j - 1) % n2]), (i, (j + 1) % n2, b + shift2[i, j])]
        i, j, b = next(c for c in before if c is not None and was_reached(k, *c))
        cells.append((i, j, b))
    cells.reverse()
    turns = np.cumsum([0] + [(cells[s + 1][1] - cells[s][1] + n2 // 2) % n2 - n2 // 2 for s in range(len(cells) - 1)])
    path = np.array([(q1[i], q2[0] + (q2[1] - q2[0]) * t, span[b]) for (i, _, b), t in zip(cells, turns)])
    travel = np.abs(np.diff(path[:, :2], axis=0)).sum(axis=0)
    net = (path[-1, :2] - path[0, :2]) / (2.0 * np.pi)
    print(f"joint travel {travel[0]:.2f} + {travel[1]:.2f} rad; net turns of q1, q2: {net[0]:+.2f}, {net[1]:+.2f}")
    print(f"theta0 turns {np.degrees(path[-1, 2]):+.1f} deg; corners (q1, q2 unwrapped [rad], theta0 - start [rad]):")
    moving = np.sign(np.diff(path[:, :2], axis=0))
    corners = [0] + [s for s in range(1, len(path) - 1) if np.any(moving[s] != moving[s - 1])] + [len(path) - 1]
    for s in corners:
        print(f"  {path[s, 0]:+.3f} {path[s, 1]:+.3f} {path[s, 2]:+.3f}")
    return path


def refine(
    problem: Problem, q_from: np.ndarray, staircase: np.ndarray, args: argparse.Namespace, steps: int = 60
) -> None:
    """The least-travel polyline near ``staircase`` (:mod:`ffsr_pin.manoeuvre.least_travel`, seeded with the staircase
    resampled to ``steps`` steps), and the base angle it reaches by the manoeuvre's accurate integrator."""
    from ffsr_pin.manoeuvre.least_travel import least_travel, resampled, sequence_end_attitude

    seed = resampled(staircase, steps)
    seed[0] = q_from
    theta_from, theta_target = np.radians(args.from_theta0), np.radians(args.to_theta0)
    found = least_travel(problem, q_from, seed, theta_from, theta_target, np.radians(args.tolerance_deg))
    reached = sequence_end_attitude(problem, found.corners, theta_from)
    print(
        f"refined: joint travel {found.travel:.3f} rad ({'converged' if found.converged else found.message}); "
        f"theta0 turns {np.degrees(found.turn):+.4f} deg, {np.degrees(found.delta):+.4f} deg from the target "
        f"(tolerance {args.tolerance_deg:g}); the accurate integrator: {np.degrees(reached - theta_from):+.4f} deg"
    )
    print(
        f"end state q = {np.round(found.end_q, 4).tolist()} rad (net turns of q1, q2: "
        f"{', '.join(f'{v:+.2f}' for v in (found.end_q - q_from) / (2.0 * np.pi))})"
    )


def random_seeds(
    problem: Problem, q_from: np.ndarray, q_end: np.ndarray, args: argparse.Namespace, steps: int = 60
) -> None:
    """The least-travel path from ``args.random_seeds`` random smooth paths (a straight line plus three random sine
    modes per joint, of normal amplitudes scaled by a factor drawn in [0.5, 4] rad) in each winding class of the end state, each joint −1, 0 or +1 turn:
    which optimum the refinement finds depends on its seed, so this shows how the grid search's compares."""
    from ffsr_pin.manoeuvre.least_travel import least_travel

    rng = np.random.default_rng(0)
    theta_from, theta_target = np.radians(args.from_theta0), np.radians(args.to_theta0)
    tau = np.linspace(0.0, 1.0, steps + 1)[:, None]
    best: dict = {}
    for winding in [np.array(w, dtype=float) for w in np.ndindex(3, 3)]:
        winding -= 1.0
        end = q_end + 2.0 * np.pi * winding
        for _ in range(args.random_seeds):
            modes = rng.normal(size=(3, 2)) * rng.uniform(0.5, 4.0)
            seed = q_from + tau * (end - q_from) + sum(m * np.sin((k + 1) * np.pi * tau) for k, m in enumerate(modes))
            found = least_travel(
                problem, q_from, seed, theta_from, theta_target, np.radians(args.tolerance_deg), winding
            )
            shown = f"{found.travel:.3f} rad" if found.converged else f"not converged ({found.message})"
            print(f"winding {winding.astype(int).tolist()}: {shown}", flush=True)
            key = tuple(winding.astype(int))
            if found.converged and found.travel < best.get(key, np.inf):
                best[key] = found.travel
    for key, travel in sorted(best.items(), key=lambda item: item[1]):
        print(f"least in winding {[int(v) for v in key]}: {travel:.3f} rad")


if __name__ == "__main__":
    main()
