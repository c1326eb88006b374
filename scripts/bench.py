"""Benchmarks, printed as ratios measured in one run (machines are shared and noisy: no absolute claims).

    python scripts/bench.py [--quick] [--baseline REV]

Core: µs per singularity-measure evaluation and per rate evaluation (eq 8) for both paper robots, each as a
ratio to one bare ``pin.computeCentroidalMap`` call timed in the same run; one rate evaluation amortised over
a batch of 256 (the batched engine's eq 8) against the same bare call.

Engine (issue 11), per attitude on one core, Examples 1 and 2: the batched engine (one scan chunk,
``ffsr_pin.analysis.scan.CHUNK`` attitudes, in both modes) against the per-sample
follower (both classify: IK at A, follow, stop at the margin), and against a naive peer written here
(multi-start ``fsolve`` IK, then one ``solve_ivp`` per attitude on eq (8) with ``np.linalg.solve``, stopping at
the margin); and the engine's Pinocchio loop alone (the passes it makes, Pinocchio's calls from Python each timed
bare, as issue 30 timed them; and the engine's own pass, the compiled loop where it is built), the floor its
numpy work sits on, with the engine's time per attitude per core as a multiple of it (issue 30: within 3×). Both
are the best of a few rounds, on the wall clock and again in CPU seconds of this process (the figure a loaded
machine distorts least).

Real arms (issue 23), per attitude on one core: the UR5 (configs/ur5_spacecraft.yaml) and the xArm7
(configs/xarm7_spacecraft.yaml, skipped with a note where this tree has none) classified by the batched engine,
as ratios to Example 2 classified in the same run, with the Pinocchio passes per attitude of each (the counter
of ``BatchModel``: IK at A and follow); and the admissible fraction of each arm's scan with its default
redundancy resolution against ``start: first, null_space: none``, at a raised margin.

Without ``--quick``: ``ffsr scan configs/example2.yaml --samples 4096`` on 2 cores with the engine and with
``--per-sample``, and ``ffsr plan configs/example2.yaml`` of this tree against the tree at ``--baseline``
(default: the last commit before the engine), then the planner benchmarks (scripts/bench_planar.py,
scripts/bench_spatial.py, scripts/bench_dynamics.py) when present.
"""

from __future__ import annotations

import os
import runpy
import subprocess
import sys
import tempfile
import time
import timeit
from pathlib import Path

import numpy as np
import pinocchio as pin

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from ffsr_pin.config import load_config  # noqa: E402
from ffsr_pin.model.pinocchio_pass import pass_path  # noqa: E402
from ffsr_pin.problem import Problem  # noqa: E402


def best_of(fn, number: int, repeat: int = 5, timer=time.perf_counter) -> float:
    """Best per-call time [µs] over ``repeat`` rounds of ``number`` calls (``timer``: the wall clock by default)."""
    return min(timeit.repeat(fn, number=number, repeat=repeat, timer=timer)) / number * 1e6


def core_ratios(config_name: str, measure_names: list[str], scale: float = 1.0) -> None:
    problem = Problem.from_config(load_config(ROOT / "configs" / config_name))
    robot, follower = problem.robot, problem.follower
    rng = np.random.default_rng(0)
    q_arm = rng.uniform(-np.pi, np.pi, robot.dof)
    quat = problem.attitude()
    q = robot.pinocchio_configuration(q_arm, quat)
    data = robot.model.createData()
    bare = best_of(lambda: pin.computeCentroidalMap(robot.model, data, q), int(20000 * scale))
    print(f"\n{config_name} ({robot.dof} joints, {'planar' if robot.planar else 'spatial'})")
    print(f"  pin.computeCentroidalMap            {bare:8.2f} µs   (ratio 1)")
    terms = best_of(lambda: follower.mm.terms(q_arm), int(5000 * scale))
    print(f"  momentum terms D, Dq, J11, J12      {terms:8.2f} µs   ratio {terms / bare:6.1f}")
    for name in measure_names:
        t = best_of(lambda: follower.mm.measure(name, q_arm), int(3000 * scale))
        print(f"  measure {name:<27} {t:8.2f} µs   ratio {t / bare:6.1f}")

    def rates_uncached():
        follower._cache_key = None  # the follower caches the terms of the last configuration
        return follower.rates(0.0, q_arm, quat)

    t = best_of(rates_uncached, int(3000 * scale))
    print(f"  rates of eq (8)                     {t:8.2f} µs   ratio {t / bare:6.1f}")


def batched_rates_ratio(config_name: str, batch: int = 256) -> None:
    """One rate evaluation of eq (8), amortised over a batch, against one bare computeCentroidalMap."""
    from ffsr_pin.follow.engine.rates import BatchModel

    problem = Problem.from_config(load_config(ROOT / "configs" / config_name))
    robot, bm = problem.robot, BatchModel(problem.follower.mm)
    rng = np.random.default_rng(0)
    joints = rng.uniform(-np.pi, np.pi, (batch, robot.dof))
    quats = np.tile(problem.attitude(), (batch, 1))
    velocity = np.tile(np.r_[problem.path.tangent(0.0), np.zeros(3 - robot.task_dimension)], (batch, 1))
    data = robot.model.createData()
    q = robot.pinocchio_configuration(joints[0], quats[0])
    bare = best_of(lambda: pin.computeCentroidalMap(robot.model, data, q), 20000)
    h_cm = problem.follower.h_cm
    batched = best_of(lambda: bm.scaled_rates(bm.terms(joints), quats, h_cm, velocity), 20, repeat=5) / batch
    print(
        f"  {config_name}: batched rates of eq (8), batch {batch}: {batched:6.2f} µs per evaluation, "
        f"bare map {bare:5.2f} µs: rates ratio {batched / bare:5.1f} (issue 11 asks <= 10)"
    )


def _attitudes(problem, count: int) -> np.ndarray:
    from ffsr_pin.model import attitude as att
    from ffsr_pin.model.so3 import so3_grid

    if problem.robot.planar:
        return np.array([att.planar_quaternion(t) for t in np.linspace(0.0, 2 * np.pi, count, endpoint=False)])
    return so3_grid(4096)[np.random.default_rng(0).choice(4096, count, replace=False)]


def naive_peer(problem, quaternion: np.ndarray, seeds: int = 16) -> bool:
    """A naive research script for one attitude: multi-start fsolve IK (every solution, then the branch), one
    solve_ivp to the margin."""
    from scipy.integrate import solve_ivp
    from scipy.optimize import fsolve

    from ffsr_pin.model import attitude as att
    from ffsr_pin.model.momentum import singularity_measure

    robot, mm, path = problem.robot, problem.follower.mm, problem.path
    model, data, fid = robot.model, robot.model.createData(), robot.ee_frame_id
    d, n = robot.task_dimension, robot.dof
    mass = robot.total_mass

    def ee(qa):
        q = robot.pinocchio_configuration(qa, np.array([0.0, 0.0, 0.0, 1.0]))
        pin.forwardKinematics(model, data, q)
        pin.updateFramePlacements(model, data)
        return data.oMf[fid].translation - pin.centerOfMass(model, data, q)

    R0 = att.rotation_matrix(quaternion)
    target = R0.T @ np.r_[path.start, ee(np.zeros(n))[2:3]] if d == 2 else R0.T @ path.start
    rng = np.random.default_rng(1)
    solutions = []
    for seed in rng.uniform(-np.pi, np.pi, (seeds, n)):
        sol, info, ok, _ = fsolve(
            lambda qa: (ee(qa) - target)[:n] if n <= d else np.r_[(ee(qa) - target)[:d], np.zeros(n - d)],
            seed,
            full_output=True,
        )
        sol = np.mod(sol + np.pi, 2 * np.pi) - np.pi
        if (
            ok == 1
            and np.linalg.norm(ee(sol)[:d] - target[:d]) < 1e-8
            and not any(np.allclose(sol, s, atol=1e-6) for s in solutions)
        ):
            solutions.append(sol)
    matching = [s for s in solutions if all(c.holds(s) for c in problem.branch)]
    if len(matching) != 1:
        return False
    start = matching[0]
    rows = slice(2, 3) if d == 2 else slice(0, 3)
    vrows = slice(0, 2) if d == 2 else slice(0, 3)
    velocity = np.r_[path.end - path.start, np.zeros(3 - d)]

    def rhs(_s, y):
        qa, quat = y[:n], y[n:] / np.linalg.norm(y[n:])
        q = robot.pinocchio_configuration(qa, np.array([0.0, 0.0, 0.0, 1.0]))
        Ag = pin.computeCentroidalMap(model, data, q)
        J = pin.computeFrameJacobian(model, data, q, fid, pin.LOCAL_WORLD_ALIGNED)[:3]
        Jrel = J[:, 3:] - J[:, :3] @ Ag[:3, 3:] / mass
        D, Dq = Ag[3:, 3:6][rows, rows], Ag[3:, 6:][rows]
        J11, J12 = Jrel[vrows, :3][:, rows], Jrel[vrows, 3:]
        S = J12 - J11 @ np.linalg.solve(D, Dq)
        qdot = np.linalg.solve(S, (att.rotation_matrix(quat).T @ velocity)[vrows])
        omega = np.zeros(3)
        omega[rows] = -np.linalg.solve(D, Dq @ qdot)
        return np.r_[qdot, att.quaternion_rate(quat, omega)]

    sign = np.sign(singularity_measure(mm, problem.follower.measure_name, start))

    def margin(_s, y):
        return sign * singularity_measure(mm, problem.follower.measure_name, y[:n]) - abs(problem.follower.margin)

    margin.terminal = True
    sol = solve_ivp(rhs, (0.0, 1.0), np.r_[start, quaternion], method="RK45", rtol=1e-7, atol=1e-9, events=margin)
    return sol.status == 0


def pinocchio_floor(problem, quats: np.ndarray, timer=time.perf_counter, compiled: bool = False) -> tuple[float, float]:
    """(passes, seconds) per attitude of the engine's Pinocchio loop alone (its per-configuration calls, no
    numpy): the passes counted during one classification of ``quats``, each timed on 256 configurations
    (``timer``: the wall clock, or ``time.process_time`` for CPU seconds). The floor is the issue's: Pinocchio's
    three calls per configuration from Python, timed bare (:func:`ffsr_pin.model.pinocchio_pass.python_loop`);
    ``compiled``: the engine's own pass instead, which is the compiled loop where the extension is built."""
    from ffsr_pin.analysis.classify import classify_chunk
    from ffsr_pin.follow.engine.rates import BatchModel
    from ffsr_pin.model.pinocchio_pass import python_loop

    rows = {True: 0, False: 0}
    original = BatchModel._pinocchio_pass

    def counting(self, Q, *, positions):
        rows[positions] += Q.shape[0]
        return original(self, Q, positions=positions)

    BatchModel._pinocchio_pass = counting
    try:
        classify_chunk(problem, quats)
    finally:
        BatchModel._pinocchio_pass = original
    bm = BatchModel(problem.follower.mm)
    Q = np.random.default_rng(0).uniform(-np.pi, np.pi, (256, bm.dof))
    configurations = np.empty((Q.shape[0], bm._q.size))
    configurations[:] = bm._q
    configurations[:, 7:] = Q
    if compiled:  # the engine's own pass (the compiled loop where it is built)
        run = lambda p: bm._pinocchio_pass(Q, positions=p)  # noqa: E731
    else:  # the floor: Pinocchio's calls from Python, timed bare (the Python loop)
        run = lambda p: python_loop(bm.model, bm.data, bm.frame_id, configurations, p)  # noqa: E731
    per_row = {p: best_of(lambda: run(p), 3, timer=timer) / 256 for p in rows}  # µs
    return sum(rows.values()) / len(quats), sum(rows[p] * per_row[p] for p in rows) * 1e-6 / len(quats)


ENGINE_ROUNDS = 3
"""Classifications of the same chunk timed per engine figure, the fastest kept: on a shared machine one run is at
the mercy of the load, and the Pinocchio floor it is compared with is a best of rounds too."""


def engine_ratios(config_name: str, count: int, naive_count: int, per_sample_count: int) -> None:
    """Per attitude on one core: the batched engine (``count`` attitudes in one chunk, as a scan hands a worker
    :data:`~ffsr_pin.analysis.scan.CHUNK`), the per-sample follower (the first ``per_sample_count``) and the naive
    peer (the first ``naive_count``)."""
    from ffsr_pin.analysis.classify import classify, classify_chunk, scan_problem

    problem = scan_problem(load_config(ROOT / "configs" / config_name))
    quats = _attitudes(problem, count)
    classify_chunk(problem, quats[:4])  # build the engine once, outside the timing
    t_batched = cpu_batched = float("inf")
    for _ in range(ENGINE_ROUNDS):  # the best of a few, as the floor below is the best of its rounds
        started, cpu_started = time.perf_counter(), time.process_time()
        batched = classify_chunk(problem, quats)
        t_batched = min(t_batched, (time.perf_counter() - started) / count)
        cpu_batched = min(cpu_batched, (time.process_time() - cpu_started) / count)
    started = time.perf_counter()
    per_sample = [classify(problem, q) for q in quats[: max(naive_count, per_sample_count)]]
    t_per = (time.perf_counter() - started) / len(per_sample)
    started = time.perf_counter()
    naive = [naive_peer(problem, q) for q in quats[:naive_count]]
    t_naive = (time.perf_counter() - started) / naive_count
    naive_agree = sum(a == b.reached for a, b in zip(naive, batched))
    agree = sum(a.admissible == b.admissible for a, b in zip(batched, per_sample))
    print(
        f"  {config_name}: per attitude, batched engine {t_batched * 1e3:6.2f} ms ({count} in one scan chunk), "
        f"per-sample follower {t_per * 1e3:6.2f} ms ({len(per_sample)}), naive peer {t_naive * 1e3:6.1f} ms ({naive_count})"
    )
    print(
        f"  {config_name}: engine ratio per-sample/batched {t_per / t_batched:5.1f} (issue 11 asks >= 6); "
        f"naive ratio naive/batched {t_naive / t_batched:5.1f} (asks >= 30); classified alike: per-sample "
        f"{agree}/{len(per_sample)}, naive {naive_agree}/{naive_count}"
    )
    passes, floor = pinocchio_floor(problem, quats)
    print(
        f"  {config_name}: the engine's Pinocchio loop alone ({passes:.0f} passes per attitude): {floor * 1e3:5.2f} ms "
        f"per attitude, {floor / t_batched:.0%} of the engine; naive/that floor {t_naive / floor:5.1f}"
    )
    print(
        f"  {config_name}: per attitude per core, the engine {t_batched * 1e3:5.2f} ms against its Pinocchio passes "
        f"timed bare {floor * 1e3:5.2f} ms: {t_batched / floor:4.1f}x the floor (issue 30 asks <= 3)"
    )
    _, compiled_floor = pinocchio_floor(problem, quats, compiled=True)
    print(
        f"  {config_name}: the engine's own pass ({pass_path().describe()}): {compiled_floor * 1e3:5.2f} ms per "
        f"attitude, {compiled_floor / t_batched:.0%} of the engine"
    )
    _, cpu_floor = pinocchio_floor(problem, quats, timer=time.process_time)
    print(  # CPU seconds of this process: on a loaded machine the wall clock counts other processes' slices, which
        # a short bare loop slips between and a classification of seconds cannot
        f"  {config_name}: the same in CPU seconds of this process: the engine {cpu_batched * 1e3:5.2f} ms, its "
        f"passes {cpu_floor * 1e3:5.2f} ms: {cpu_batched / cpu_floor:4.1f}x"
    )


REAL_ARMS = ("ur5_spacecraft.yaml", "xarm7_spacecraft.yaml")
"""The 6–7-joint arms of issue 23, each against Example 2; the issue asks at most 3× (UR5) and 4× (xArm7)."""
REAL_ARM_LIMITS = {"ur5_spacecraft.yaml": 3.0, "xarm7_spacecraft.yaml": 4.0}


def classification_cost(config_name: str, count: int) -> tuple[float, float]:
    """(seconds, Pinocchio passes) per attitude of the batched classification (IK at A, follow, stop at the
    margin) of ``count`` attitudes in one chunk, on one core; the engine and any IK seed table are built first,
    outside the timing (once per problem, as in a scan's process)."""
    from ffsr_pin.analysis.classify import classify_chunk, scan_problem
    from ffsr_pin.follow.engine import engine_for

    problem = scan_problem(load_config(ROOT / "configs" / config_name))
    quats = _attitudes(problem, count)
    classify_chunk(problem, quats[:2])
    bm = engine_for(problem).bm
    bm.passes = 0
    started = time.perf_counter()
    classify_chunk(problem, quats)
    return (time.perf_counter() - started) / count, bm.passes / count


def real_arms(count: int) -> None:
    """Per attitude: each of ``REAL_ARMS`` against Example 2 in the same run, each classifying ``count`` attitudes
    (the engine's cost per attitude falls as its batch grows, so the batches are the same size), and the passes of
    each."""
    t_ref, passes_ref = classification_cost("example2.yaml", count)
    print(
        f"  {'example2.yaml':<24} {t_ref * 1e3:7.2f} ms per attitude ({count}), ratio   1.0, "
        f"{passes_ref:6.0f} Pinocchio passes per attitude (issue 23 asks <= 200)"
    )
    for name in REAL_ARMS:
        if not (ROOT / "configs" / name).exists():
            print(f"  {name:<24} skipped: configs/{name} is not in this tree")
            continue
        t, passes = classification_cost(name, count)
        print(
            f"  {name:<24} {t * 1e3:7.2f} ms per attitude ({count}), ratio {t / t_ref:5.1f} (issue 23 asks <= "
            f"{REAL_ARM_LIMITS[name]:.0f}), {passes:6.0f} Pinocchio passes per attitude"
        )


RAISED_MARGINS = {"ur5_spacecraft.yaml": 0.03, "xarm7_spacecraft.yaml": 0.02}
"""The singularity margins of issue 23's comparison: raised so that the margin, not the reach, decides."""
PLAIN = {"start": "first", "null_space": "none"}
"""Redundancy resolution off: the multi-start search's first solution and the minimum-norm rates."""


def admissible_fraction(config_name: str, count: int, redundancy: dict | None) -> float:
    """The admissible fraction of ``count`` SO(3) attitudes under the raised margin, with the configuration's
    redundancy resolution (``None``: its default) or the given ``redundancy:`` section."""
    import yaml

    from ffsr_pin.analysis.classify import classify_chunk, scan_problem
    from ffsr_pin.config import parse_config

    path = ROOT / "configs" / config_name
    raw = yaml.safe_load(path.read_text())
    raw["singularity"]["margin"] = RAISED_MARGINS[config_name]
    if redundancy is not None:
        raw["redundancy"] = redundancy
    problem = scan_problem(parse_config(raw, str(path), path.parent))
    samples = classify_chunk(problem, _attitudes(problem, count))
    return sum(s.admissible for s in samples) / count


def redundancy_fractions(count: int) -> None:
    """Issue 23: the default (max_measure + climb) admits more attitudes than start: first, null_space: none."""
    for name in REAL_ARMS:
        if not (ROOT / "configs" / name).exists():
            continue
        default, plain = admissible_fraction(name, count, None), admissible_fraction(name, count, PLAIN)
        print(
            f"  {name:<24} margin {RAISED_MARGINS[name]:g}, {count} attitudes: admissible {default:.4f} with the default "
            f"redundancy resolution, {plain:.4f} with start: first, null_space: none"
        )


def _timed(command: list[str], cwd: Path, env: dict | None = None) -> float:
    started = time.perf_counter()
    subprocess.run(command, cwd=cwd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)
    return time.perf_counter() - started


def end_to_end(baseline: str) -> None:
    """ffsr scan (4096, 2 cores) with and without the engine, and ffsr plan against the baseline tree."""
    python = sys.executable
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    scan = [
        python,
        "-m",
        "ffsr_pin",
        "scan",
        "configs/example2.yaml",
        "--samples",
        "4096",
        "--workers",
        "2",
        "--no-progress",
        "--json",
    ]
    t_engine = _timed(scan, ROOT, env)
    t_per = _timed(scan + ["--per-sample", "--no-robustness"], ROOT, env)
    t_engine_bare = _timed(scan + ["--no-robustness"], ROOT, env)
    print(
        f"  ffsr scan example2 --samples 4096 (2 cores): engine {t_engine:.1f} s with the robustness radius, "
        f"{t_engine_bare:.1f} s without; --per-sample {t_per:.1f} s: scan ratio {t_per / t_engine_bare:.1f} (asks >= 6, <= 10 s)"
    )
    plan_end_to_end(baseline)


PLAN_ROUNDS = 3
"""Rounds of the plan comparison, baseline and this tree alternated; the best time of each is kept (a shared
machine's load drifts, and one run of each is at its mercy)."""


def plan_end_to_end(baseline: str) -> None:
    """ffsr plan configs/example2.yaml in the baseline tree and in this one, alternated."""
    python = sys.executable
    with tempfile.TemporaryDirectory() as folder:
        archive = subprocess.run(["git", "archive", baseline], cwd=ROOT, check=True, capture_output=True).stdout
        subprocess.run(["tar", "-x", "-C", folder], input=archive, check=True)
        plan = [python, "-m", "ffsr_pin", "plan", "configs/example2.yaml", "--json"]
        t_old = t_new = float("inf")
        for _ in range(PLAN_ROUNDS):
            t_old = min(t_old, _timed(plan, Path(folder), {**os.environ, "PYTHONPATH": folder}))
            t_new = min(t_new, _timed(plan, ROOT, {**os.environ, "PYTHONPATH": str(ROOT)}))
    print(
        f"  ffsr plan example2 (best of {PLAN_ROUNDS}, alternated): baseline {baseline} {t_old:.2f} s, this tree "
        f"{t_new:.2f} s (with the robustness radius): plan ratio {t_old / t_new:.2f} (asks >= 3)"
    )


BASELINE = "1730bb7"
"""The last commit before the batched engine (issue 11)."""


def main() -> int:
    print("ffsr_pin benchmarks (ratios are to one bare computeCentroidalMap call in the same run)")
    quick = "--quick" in sys.argv
    core_ratios("example1.yaml", ["augmented", "generalized_jacobian"], 0.2 if quick else 1.0)
    core_ratios("example2.yaml", ["augmented", "generalized_jacobian", "in_plane"], 0.2 if quick else 1.0)
    print("\nbatched engine (issue 11)")
    batched_rates_ratio("example1.yaml")
    batched_rates_ratio("example2.yaml")
    from ffsr_pin.analysis.scan import CHUNK

    # the engine on one chunk of a scan (a continuous batch refilled as its samples finish), both modes
    engine_ratios("example1.yaml", CHUNK, 2 if quick else 16, 32 if quick else 64)
    engine_ratios("example2.yaml", CHUNK, 2 if quick else 16, 32 if quick else 64)
    print("\nreal arms (issue 23): per attitude on one core, as ratios to Example 2 in the same run")
    real_arms(64 if quick else 256)
    print("\nredundancy resolution (issue 23): the admissible fraction with and without it")
    redundancy_fractions(64 if quick else 512)
    if quick:
        return 0
    baseline = sys.argv[sys.argv.index("--baseline") + 1] if "--baseline" in sys.argv else BASELINE
    end_to_end(baseline)
    for script in ("bench_planar.py", "bench_spatial.py", "bench_dynamics.py"):
        path = ROOT / "scripts" / script
        if path.exists():
            print(f"\n== {script}")
            sys.stdout.flush()
            runpy.run_path(str(path), run_name="__main__")
    return 0


if __name__ == "__main__":
    sys.exit(main())
