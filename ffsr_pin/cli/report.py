"""``ffsr report``: one self-contained HTML page per study, for readers who will not run the CLI."""

from __future__ import annotations

import argparse
import os
import shlex
import sys
import tempfile
import time
from pathlib import Path

from . import add_json_flag, emit
from ..errors import InputValueError

SIZE_WARNING = 5_000_000
"""[bytes] A page above this is hard to send by e-mail; the CLI warns."""


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("report", help="one self-contained HTML page: robot, verdict, recommended start, motion, torques, animation")
    parser.add_argument("config", metavar="CONFIG")
    parser.add_argument("--html", required=True, metavar="FILE.html", help="the page to write")
    parser.add_argument("--samples", type=int, help="attitudes of the scan (default: scan.samples of the configuration)")
    parser.add_argument("--workers", type=int, help="processes of the scan (default: scan.workers, 0 = every core)")
    parser.add_argument("--force", action="store_true", help="overwrite an existing --html file")
    add_json_flag(parser)
    parser.set_defaults(func=run_report)


def _check_destination(path: Path, force: bool) -> None:
    if path.suffix.lower() not in (".html", ".htm"):
        raise InputValueError(f"--html {path}: give a file name ending in .html")
    if not path.parent.is_dir():
        raise InputValueError(f"--html {path}: folder {path.parent} does not exist")
    if path.is_dir():
        raise InputValueError(f"--html {path} is a folder; give a file name such as report.html")
    if path.exists() and not force:
        raise InputValueError(f"{path} exists; choose another file name or pass --force to overwrite it")


def write_atomically(path: Path, data: bytes, force: bool) -> None:
    """A temporary file in the same folder, fsync, then into place: ``os.replace`` with ``force``, else a hard
    link, which fails if the file appeared meanwhile (the existence check happens at the moment of writing)."""
    handle, temporary = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    umask = os.umask(0)
    os.umask(umask)
    os.fchmod(handle, 0o666 & ~umask)  # as an ordinary new file, not mkstemp's 0600
    try:
        with os.fdopen(handle, "wb") as out:
            out.write(data)
            out.flush()
            os.fsync(out.fileno())
        if force:
            os.replace(temporary, path)
        else:
            try:
                os.link(temporary, path)
            except FileExistsError:
                raise InputValueError(f"{path} exists; choose another file name or pass --force to overwrite it") from None
    finally:
        if os.path.exists(temporary):
            os.unlink(temporary)
    directory = os.open(path.parent, os.O_RDONLY)
    try:
        os.fsync(directory)
    finally:
        os.close(directory)


def _table(payload: dict) -> str:
    return (f"report      {payload['html']} ({payload['html_bytes'] / 1e6:.2f} MB, self-contained), "
            f"{payload['seconds']:.1f} s\nverdict     admissible fraction {payload['admissible_fraction']:.3f} "
            f"of {payload['samples']} samples; recommended min |measure| {payload['recommended_min_abs_measure']:.4g}")


def run_report(args: argparse.Namespace) -> int:
    from ..report import report_html, run_study

    started = time.perf_counter()
    destination = Path(args.html)
    _check_destination(destination, args.force)
    if args.samples is not None and args.samples < 1:
        raise InputValueError(f"--samples must be a positive integer, got {args.samples}")
    if args.workers is not None and args.workers < 0:
        raise InputValueError(f"--workers must be 0 (every core) or a positive integer, got {args.workers}")
    study = run_study(args.config, samples=args.samples, workers=args.workers)
    command = "ffsr " + " ".join(shlex.quote(a) for a in sys.argv[1:]) if sys.argv[1:2] == ["report"] else f"ffsr report {args.config} --html {args.html}"
    data = report_html(study, command).encode("utf-8")
    write_atomically(destination, data, args.force)
    if len(data) > SIZE_WARNING:
        print(f"ffsr: warning: {destination} is {len(data) / 1e6:.1f} MB, more than {SIZE_WARNING / 1e6:g} MB", file=sys.stderr)
    payload = {
        "html": str(destination),
        "html_bytes": len(data),
        "seconds": time.perf_counter() - started,
        "samples": len(study.scan.samples),
        "admissible_fraction": study.admissible_fraction,
        "admissible_fraction_interval": list(study.fraction_interval),
        "recommended_quaternion": study.recommended.quaternion,
        "recommended_min_abs_measure": study.recommended_run.min_abs_measure,
        "robustness_deg": study.recommended.robustness_deg,
        "steps_seconds": study.seconds,
    }
    return emit(args, payload, _table)
