"""The operator's commands (issue 30) timed side by side: today's tree against a baseline tree, as ratios.

    python scripts/bench_operator.py [--quick] [--rounds N] [--baseline REV] [--only NAME ...] [--this REV]

Each command of the issue's table runs as a whole ``ffsr`` process (``python -m ffsr_pin``, from the tree's own
root, with ``PYTHONPATH`` set to that tree, so that each tree imports its own package: checked before anything is
timed), the baseline and this tree alternated, ``--rounds`` times each (default 3). A ratio is the median of the
pairwise ratios this tree / baseline, so a drift of the machine's speed between pairs cancels; the seconds are
medians too. Machines are shared and noisy: quote ratios, not seconds, and read a wide spread as noise.

The baseline (default ``d23d84e``, the tree the issue measured) is extracted once with ``git archive`` into the
system's temporary folder; ``--this REV`` times a commit the same way instead of this working tree (so that the
working tree can change while a long run goes on). Both trees run with this interpreter (the same venv). Each
tree's bytecode is compiled once before anything is timed (``compileall``, as ``pip install`` does for an installed
package), so both start as an operator's install does: before, the extracted baseline recompiled every module at
every run while the working tree read its ``__pycache__``. The engine's Pinocchio pass of each tree (the compiled
loop where the tree has it built, else the Python loop) is printed beside it; an extracted ``--this`` tree has no
built extension.

Economy: for each reorientation, the joint travel Σⱼ ∫|q̇ⱼ| dt and the torque integral Σⱼ ∫τⱼ² dt of both trees,
from their ``--csv`` columns (trapezoids over ``time_s``), as a ratio; and the ``effort`` of the JSON where a tree
reports one. ``--quick`` times ``info`` and ``plan`` on Example 1 only (a smoke run).
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

from trees import baseline_tree  # this folder's module (a script's folder is on sys.path)

ROOT = Path(__file__).resolve().parents[1]
BASELINE = "d23d84e"
EX2_START = ["0.2", "0.5", "0.3", "-0.7874"]


@dataclass(frozen=True)
class Timed:
    name: str
    args: tuple[str, ...]
    goal: float
    """the issue's goal: this tree's time at most this fraction of the baseline's"""
    csv: bool = False
    """a reorientation: write --csv, for the economy figures"""


COMMANDS = [
    Timed("info ex1", ("info", "configs/example1.yaml"), 0.45),
    Timed("plan ex1", ("plan", "configs/example1.yaml"), 0.35),
    Timed("plan ex2", ("plan", "configs/example2.yaml"), 0.5),
    Timed("reorient ex1", ("reorient", "configs/example1.yaml", "--from-theta0", "150", "--no-progress"), 0.3, True),
    Timed(
        "reorient ex2", ("reorient", "configs/example2.yaml", "--from-quat", *EX2_START, "--no-progress"), 0.35, True
    ),
    Timed(
        "reorient ur5",
        ("reorient", "configs/ur5_spacecraft_pointing.yaml", "--to-quat", "0", "0", "0", "1", "--no-progress"),
        0.35,
        True,
    ),
    Timed("search ex1", ("search", "configs/example1.yaml", "--theta0", "150", "--no-progress"), 0.4),
    Timed("search ex2", ("search", "configs/example2.yaml", "--quat", *EX2_START, "--no-progress"), 0.25),
    Timed("scan ex2 4096", ("scan", "configs/example2.yaml", "--samples", "4096", "--no-progress"), 0.5),
]
QUICK = ("info ex1", "plan ex1")


def environment(tree: Path) -> dict[str, str]:
    return {**os.environ, "PYTHONPATH": str(tree), "PYTHONDONTWRITEBYTECODE": "1"}


def check_imports(tree: Path) -> None:
    """Refuse to time a tree whose ``ffsr_pin`` would come from elsewhere (the venv's editable install)."""
    where = subprocess.run(
        [sys.executable, "-c", "import ffsr_pin; print(ffsr_pin.__file__)"],
        cwd=tree,
        env=environment(tree),
        check=True,
        capture_output=True,
        text=True,
    ).stdout.strip()
    if not Path(where).resolve().is_relative_to(tree.resolve()):
        raise SystemExit(f"bench_operator: ffsr_pin for {tree} imports from {where}; cannot compare")
    subprocess.run([sys.executable, "-m", "compileall", "-q", str(tree / "ffsr_pin")], check=True, capture_output=True)
    engine = subprocess.run(
        [sys.executable, "-c", ENGINE_PASS], cwd=tree, env=environment(tree), capture_output=True, text=True
    ).stdout.strip()
    print(f"  {tree}: ffsr_pin from {where}, bytecode compiled; engine pass: {engine or 'the Python loop'}")


ENGINE_PASS = """
try:
    from ffsr_pin.model.pinocchio_pass import pass_path
except ImportError:
    pass
else:
    print(pass_path().describe())
"""


def cpu_of_children() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def run(tree: Path, command: Timed, output: Path) -> tuple[float, float, dict | None]:
    """One run of ``command`` in ``tree``: wall seconds, CPU seconds (its processes together), and its JSON."""
    args = [*command.args, "--json"]
    if command.csv:
        args += ["--csv", str(output), "--force"]
    started, cpu = time.perf_counter(), cpu_of_children()
    process = subprocess.run(
        [sys.executable, "-m", "ffsr_pin", *args], cwd=tree, env=environment(tree), capture_output=True, text=True
    )
    seconds, cpu = time.perf_counter() - started, cpu_of_children() - cpu
    if process.returncode != 0:
        print(f"    {tree.name}: ffsr {' '.join(args)} failed ({process.returncode}): {process.stderr.strip()[-300:]}")
        return seconds, cpu, None
    try:
        return seconds, cpu, json.loads(process.stdout)
    except json.JSONDecodeError:
        return seconds, cpu, None


def economy(path: Path) -> dict[str, float] | None:
    """Σⱼ ∫|q̇ⱼ| dt [rad] and Σⱼ ∫τⱼ² dt [N² m² s] from a reorientation's --csv (trapezoids over time_s)."""
    if not path.exists():
        return None
    with path.open() as file:
        rows = list(csv.DictReader(file))
    if len(rows) < 2:
        return None
    time_s = [float(r["time_s"]) for r in rows]
    rates = [k for k in rows[0] if k.startswith("qdot") and k.endswith("_rad_s")]
    torques = [k for k in rows[0] if k.startswith("tau") and k.endswith("_Nm")]

    def integral(values: list[float]) -> float:
        return sum(0.5 * (values[i] + values[i + 1]) * (time_s[i + 1] - time_s[i]) for i in range(len(values) - 1))

    return {
        "joint_travel_rad": sum(integral([abs(float(r[k])) for r in rows]) for k in rates),
        "torque_squared_integral": sum(integral([float(r[k]) ** 2 for r in rows]) for k in torques),
    }


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help=f"only {', '.join(QUICK)}")
    parser.add_argument("--rounds", type=int, default=3, help="runs of each command in each tree (default 3)")
    parser.add_argument("--baseline", default=BASELINE, help=f"the tree to compare with (default {BASELINE})")
    parser.add_argument("--this", metavar="REV", help="time this commit instead of the working tree")
    parser.add_argument("--only", nargs="+", metavar="NAME", help="only these commands (e.g. 'plan ex1')")
    options = parser.parse_args()
    selected = [c for c in COMMANDS if (not options.quick or c.name in QUICK)]
    if options.only:
        selected = [c for c in selected if c.name in options.only or c.name.split()[0] in options.only]
    base = baseline_tree(options.baseline)
    this = ROOT if options.this is None else baseline_tree(options.this)
    print(f"baseline {options.baseline} against {this}, {options.rounds} rounds alternated, {sys.executable}")
    check_imports(base)
    check_imports(this)
    rows, economies = [], []
    with tempfile.TemporaryDirectory() as scratch:
        for command in selected:
            outputs = {
                tree: Path(scratch) / f"{tree.name}_{command.name.replace(' ', '_')}.csv" for tree in (base, this)
            }
            times: dict[Path, list[float]] = {base: [], this: []}
            cpus: dict[Path, list[float]] = {base: [], this: []}
            payloads: dict[Path, dict | None] = {}
            for _ in range(options.rounds):
                for tree in (base, this):
                    seconds, cpu, payloads[tree] = run(tree, command, outputs[tree])
                    times[tree].append(seconds)
                    cpus[tree].append(cpu)
            ratio = statistics.median(new / old for old, new in zip(times[base], times[this]))
            spread = (min(times[this]) / max(times[base]), max(times[this]) / min(times[base]))
            cpu_ratio = statistics.median(new / old for old, new in zip(cpus[base], cpus[this]))
            rows.append(
                (command, statistics.median(times[base]), statistics.median(times[this]), ratio, spread, cpu_ratio)
            )
            print(
                f"  {command.name:<14} baseline {rows[-1][1]:6.2f} s  this tree {rows[-1][2]:6.2f} s  "
                f"ratio {ratio:5.2f} (goal ≤ {command.goal:.2f}: {'met' if ratio <= command.goal else 'NOT met'})"
            )
            if command.csv:
                effort = {tree: (payloads.get(tree) or {}).get("effort") for tree in (base, this)}
                economies.append((command, economy(outputs[base]), economy(outputs[this]), effort[this]))
    print(
        "\nratio = median over the rounds of (this tree / baseline), whole processes, wall clock; range: the fastest"
        " and slowest run of this tree over the slowest and fastest of the baseline; cpu: the same ratio of the CPU"
        " seconds of all their processes (work done, not waited for: parallel work shows in the wall ratio only)"
    )
    print(f"{'command':<15}{'baseline s':>11}{'this s':>9}{'ratio':>8}{'range':>12}{'cpu':>7}{'goal':>7}  verdict")
    for command, old, new, ratio, (low, high), cpu_ratio in rows:
        verdict = "met" if ratio <= command.goal else "NOT met"
        print(
            f"{command.name:<15}{old:11.2f}{new:9.2f}{ratio:8.2f}{f'{low:.2f}-{high:.2f}':>12}{cpu_ratio:7.2f}"
            f"{command.goal:7.2f}  {verdict}"
        )
    if economies:
        print("\neconomy (from the --csv columns; effort: the JSON's, this tree)")
        for command, old, new, effort in economies:
            for key in ("joint_travel_rad", "torque_squared_integral"):
                if old is None or new is None:
                    print(f"  {command.name:<14} {key}: no --csv from {'baseline' if old is None else 'this tree'}")
                    continue
                print(
                    f"  {command.name:<14} {key:<24} baseline {old[key]:12.4g}  this tree {new[key]:12.4g}  "
                    f"ratio {new[key] / old[key] if old[key] else float('nan'):.2f}"
                )
            if effort:
                print(f"  {command.name:<14} effort (JSON): {json.dumps(effort)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
