"""A commit's files for the benchmarks that time another tree beside this one (``bench_operator.py``,
``bench_lockstep.py``): extracted once with ``git archive`` into the system's temporary folder."""

from __future__ import annotations

import shutil
import subprocess
import tarfile
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def baseline_tree(revision: str, with_compiled_pass: bool = False) -> Path:
    """The files of ``revision``, extracted once (``git archive``; reused while complete). ``with_compiled_pass``:
    this tree's built Pinocchio pass copied beside them (a separate folder), so that an engine comparison times the
    Python around the same compiled calls; without it the tree runs as its own install would without a compiler."""
    commit = subprocess.run(
        ["git", "rev-parse", "--verify", f"{revision}^{{commit}}"], cwd=ROOT, check=True, capture_output=True, text=True
    ).stdout.strip()
    tree = Path(tempfile.gettempdir()) / f"ffsr_bench_{commit[:12]}{'_compiled' if with_compiled_pass else ''}"
    if not (tree / ".complete").exists():
        tree.mkdir(exist_ok=True)
        archive = subprocess.run(["git", "archive", commit], cwd=ROOT, check=True, capture_output=True).stdout
        with tempfile.TemporaryFile() as file:
            file.write(archive)
            file.seek(0)
            with tarfile.open(fileobj=file) as tar:
                tar.extractall(tree, filter="data")
        if with_compiled_pass:
            for built in (ROOT / "ffsr_pin" / "model").glob("_pinocchio_pass*.so"):
                shutil.copy(built, tree / "ffsr_pin" / "model" / built.name)
        (tree / ".complete").write_text(commit + "\n")
    return tree
