"""``ffsr campaign``: many scans on Dask (embedded LocalCluster or ``--scheduler``), results in SQLite."""

from __future__ import annotations

import argparse
import csv
import io
import json
import os
import shlex
import sqlite3
import sys
from pathlib import Path

from ffsr_pin.analysis.robustness import DIRECTIONS
from ffsr_pin.cli import add_json_flag, check_sample_memory, emit, output_file, refuse_unused, workers_type
from ffsr_pin.cli.output import destination, write_bytes
from ffsr_pin.errors import CampaignError, InputValueError

MAX_TASKS_WITHOUT_YES = 10**6

ADVICE = {
    "db_exists": "add --resume to finish it, or --force to start over",
    "db_other": "give another --db, or add --force to overwrite it",
    "db_invalid": "give another --db, or add --force to overwrite it",
    "db_changed": "run the stored campaign file, give another --db, or add --force to start over",
    "db_damaged": "or give another --db, or add --force to start over",
    "too_many_tasks": "or add --yes to run them all",
}
CASE_BYTES = 10_000
"""Memory of one case in the client [bytes] (measured on Example 2: 3 kB kept, 10 kB while it is built)."""


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("campaign")
    parser.add_argument("campaign", nargs="?", metavar="CAMPAIGN", help="campaign file (YAML)")
    parser.add_argument(
        "--db",
        type=output_file,
        metavar="FILE.sqlite",
        help="results database (default: CAMPAIGN's name with .sqlite, here)",
    )
    parser.add_argument(
        "--scheduler",
        metavar="tcp://HOST:PORT",
        help="an existing Dask scheduler (default: an embedded LocalCluster on 127.0.0.1)",
    )
    parser.add_argument(
        "--workers",
        type=workers_type,
        default=0,
        help="worker processes of the embedded cluster, at most the number of cores (default: one per core)",
    )
    parser.add_argument("--resume", action="store_true", help="run only the chunks missing from --db")
    parser.add_argument("--force", action="store_true", help="overwrite an existing --db, --csv, --plot or --html")
    parser.add_argument(
        "--yes", action="store_true", help=f"run a campaign of more than {MAX_TASKS_WITHOUT_YES:,} tasks"
    )
    parser.add_argument(
        "--no-robustness",
        action="store_true",
        help="skip the robustness radius of each case's best attitude (robustness_deg stays empty; a "
        "later --resume without this flag computes the missing ones)",
    )
    parser.add_argument("--report", metavar="DB", help="print the table of an existing database (no run)")
    parser.add_argument("--csv", type=output_file, metavar="FILE.csv", help="write the table per case as CSV")
    parser.add_argument(
        "--plot", type=output_file, metavar="FILE.png", help="admissible fraction against each swept axis"
    )
    parser.add_argument(
        "--html",
        type=output_file,
        metavar="FILE.html",
        help="one self-contained page: the cases, the figure, the best case, the campaign file",
    )
    parser.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    add_json_flag(parser)
    parser.set_defaults(func=run_campaign_command)


OUTPUTS = (("csv", (".csv",)), ("plot", (".png",)), ("html", (".html", ".htm")))
"""The output flags and their file suffixes (a name without one gets the first)."""


def _check_outputs(args: argparse.Namespace) -> None:
    """Each output's file name, checked before the run (and again when it is written, cli/output.py)."""
    for name, suffixes in OUTPUTS:
        setattr(args, name, destination(getattr(args, name), suffixes, f"--{name}", args.force))


def _with_advice(error: CampaignError) -> CampaignError:
    advice = ADVICE.get(error.reason)
    if not advice:
        return error
    return CampaignError(f"{error}{',' if advice.startswith('or ') else ';'} {advice}", error.reason)


def _path(text: str | None) -> Path | None:
    """A file name from the command line (any bytes, as the shell gave them)."""
    return None if text is None else Path(os.fsdecode(text))


def _size_check(args: argparse.Namespace):
    """Refuse a campaign too large to start (cases, tasks, a case's attitudes) before any case is built."""

    def check(size) -> None:
        from ffsr_pin.cli.scan import SCAN_BYTES_PER_SAMPLE

        if size.tasks > MAX_TASKS_WITHOUT_YES and not args.yes:
            raise _with_advice(
                CampaignError(
                    f"{args.campaign}: {size.tasks:,} tasks ({size.cases:,} cases in chunks of {size.chunk}) is over "
                    f"{MAX_TASKS_WITHOUT_YES:,}; raise chunk: in the file",
                    "too_many_tasks",
                )
            )
        check_sample_memory(size.samples, SCAN_BYTES_PER_SAMPLE, f"{args.campaign}: samples")
        check_sample_memory(size.cases, CASE_BYTES, f"{args.campaign}: the number of cases,")

    return check


def run_campaign_command(args: argparse.Namespace) -> int:
    _check_outputs(args)
    if args.report is not None:
        db = args.report
    else:
        db = (
            args.db
            if args.db is not None or args.campaign is None
            else Path(os.fsdecode(args.campaign)).stem + ".sqlite"
        )
    try:
        return _run(args)
    except sqlite3.Error as error:  # the database itself failed: damaged, full disk, file-size limit, ...
        from ffsr_pin.campaign.db_file import database_error

        failure = database_error(error, db or "the database")
        if isinstance(failure, CampaignError) and args.report is None:
            failure = _with_advice(failure)
        raise failure from None


def _run(args: argparse.Namespace) -> int:
    from ffsr_pin.campaign.cases import shown
    from ffsr_pin.campaign.db_file import check_db_name
    from ffsr_pin.campaign.store import Store

    if args.report is not None:
        if args.campaign is not None:
            raise InputValueError("--report reads a database; give either CAMPAIGN or --report DB, not both")
        refuse_unused(
            args,
            {
                "--db": args.db is not None,
                "--scheduler": args.scheduler is not None,
                "--workers": args.workers != 0,
                "--resume": args.resume,
                "--yes": args.yes,
                "--no-robustness": args.no_robustness,
            },
            "with --report (it prints the stored table and runs nothing)",
        )
        store = Store.open_for_report(_path(args.report))
        try:
            return _finish(args, store, None)
        finally:
            store.close()
    if args.campaign is None:
        raise InputValueError("give a campaign file (CAMPAIGN), or --report DB to print an existing database")
    if args.scheduler and args.workers:
        raise InputValueError("--workers sizes the embedded cluster; with --scheduler the cluster's workers are used")
    if args.resume and args.force:
        raise InputValueError("--resume continues a database and --force starts it over: give one of them")
    campaign_path = _path(args.campaign)
    args.campaign = shown(campaign_path)
    try:
        db = check_db_name(args.db if args.db is not None else campaign_path.stem + ".sqlite")
    except CampaignError as error:
        raise CampaignError(f"--db: {error}", error.reason) from None
    if not args.scheduler:
        from ffsr_pin.campaign.forkserver import start_worker_forkserver

        start_worker_forkserver()  # its imports overlap the client's, just below

    from ffsr_pin.campaign.cases import load_campaign
    from ffsr_pin.campaign.executor import dask_client, run_campaign

    campaign = load_campaign(campaign_path, check=_size_check(args))
    try:
        store = Store.open_for_run(db, campaign, resume=args.resume, force=args.force)
    except CampaignError as error:
        raise _with_advice(error) from None
    try:  # a run that ends before its first chunk leaves the files as they were (see campaign/store.py)
        with dask_client(args.scheduler, args.workers) as client:
            stats = run_campaign(
                campaign, store, client, progress=not args.no_progress, robustness=not args.no_robustness
            )
        store.publish()
        return _finish(args, store, stats)
    finally:
        store.close()


def _best(s) -> str:
    if s.best_theta0_deg is not None:
        return f"θ0 = {s.best_theta0_deg:.2f}°"
    if s.best_quaternion is not None:
        return "[" + ", ".join(f"{x:.4f}" for x in s.best_quaternion) + "]"
    if s.admissible_fraction is None:
        return f"unfinished: {s.chunks_done}/{s.chunks} chunks"
    return "none admissible"


def _number(value, digits: int) -> str:
    return "—" if value is None else f"{value:.{digits}f}"


def _table(payload: dict) -> str:
    lines = [f"campaign {payload['campaign']} -> {payload['db']}"]
    run = payload.get("run")
    if run:
        lines.append(
            f"chunks {run['chunks']}: {run['already_done']} already done, {run['computed']} computed on {run['workers']} worker{'s' if run['workers'] != 1 else ''}; "
            f"{run['radii']} robustness radii computed"
        )
    width = max([len(c["name"]) for c in payload["cases"]] + [4])
    if any("capture" in c for c in payload["cases"]):
        return "\n".join(lines + _capture_lines(payload["cases"], width) + _html_line(payload))
    lines.append(
        f"{'case':<{width}}  {'samples':>7}  {'admissible':>10}  {'min |measure|':>13}  {'robust [deg]':>12}  best attitude"
    )
    for c in payload["cases"]:
        samples = f"{c['samples_done']}/{c['samples']}" if c["samples_done"] != c["samples"] else str(c["samples"])
        lines.append(
            f"{c['name']:<{width}}  {samples:>7}  {_number(c['admissible_fraction'], 3):>10}  "
            f"{_number(c['best_min_abs_measure'], 4):>13}  {_number(c['robustness_deg'], 2):>12}  {c['best']}"
        )
    lines.append("(best attitude: the admissible one of largest min |measure|; [e1, e2, e3, n] or θ0)")
    lines.append(
        f"(robust: the robustness radius δ of the best attitude, over {DIRECTIONS} directions per shell on SO(3), "
        "±θ0 if planar)"
    )
    notes = {}
    for c in payload["cases"]:
        if c["robustness_note"] is not None:
            notes.setdefault(c["robustness_note"], []).append(c["name"])
    for note, names in notes.items():
        advice = "; --resume without --no-robustness computes them" if note == "not computed" else ""
        more = f" and {len(names) - 3} more" if len(names) > 3 else ""
        lines.append(f"(robust —: {note}: " + "; ".join(names[:3]) + f"{more}{advice})")
    return "\n".join(lines + _html_line(payload))


def _html_line(payload: dict) -> list[str]:
    if payload.get("html"):
        return [f"page {payload['html']} ({payload['html_bytes'] / 1e6:.2f} MB, self-contained)"]
    return []


def _capture_lines(cases: list[dict], width: int) -> list[str]:
    """The table of a capture campaign: per case its window's verdict, best T, min |measure| and contact impulse."""
    lines = [
        f"{'case':<{width}}  {'attitudes':>9}  {'capture':>7}  {'T [s]':>8}  {'min |measure|':>13}  "
        f"{'|impulse|':>9}  {'admissible T':>12}  best attitude"
    ]
    for c in cases:
        capture = c.get("capture") or {}
        verdict = "—" if not capture else ("yes" if capture["admissible"] else "NO")
        lines.append(
            f"{c['name']:<{width}}  {c['samples']:>9}  {verdict:>7}  {_number(capture.get('capture_time'), 3):>8}  "
            f"{_number(capture.get('min_abs_measure'), 4):>13}  {_number(capture.get('impulse_norm'), 4):>9}  "
            f"{_number(c['admissible_fraction'], 3):>12}  {c['best'] if capture else 'not run yet'}"
            + (f"  ({capture['reason']})" if capture and capture.get("reason") else "")
        )
    lines.append(
        "(capture: some capture time's approach is admissible; T the best by capture.objective, min |measure| along "
        "its approach; |impulse| the norm of the contact impulse [N s, N m s]; admissible T: the window's fraction)"
    )
    return lines


def _finish(args: argparse.Namespace, store, stats) -> int:
    from ffsr_pin.campaign.cases import shown

    summaries = store.summaries()
    axes = store.axes()
    (source,) = store.db.execute("SELECT file FROM campaign").fetchone()
    cases = []
    for s in summaries:
        row = s.to_json()
        row["best"] = _best(s)
        cases.append(row)
    payload = {"campaign": source, "db": shown(store.path), "axes": axes, "cases": cases}
    if stats is not None:
        payload["run"] = {
            "chunks": stats.chunks,
            "already_done": stats.already_done,
            "computed": stats.computed,
            "workers": stats.workers,
            "radii": stats.radii,
        }
    if args.csv is not None:
        write_bytes(args.csv, _csv_text(summaries, axes).encode(), args.force, "--csv")
    if args.plot is not None:
        from ffsr_pin.plots.campaign import admissible_by_axis_figure

        buffer = io.BytesIO()
        admissible_by_axis_figure(summaries, axes).savefig(buffer, format="png", dpi=120)
        write_bytes(args.plot, buffer.getvalue(), args.force, "--plot")
    if args.html is not None:
        from ffsr_pin.report.campaign import campaign_html

        command = (
            "ffsr " + " ".join(shlex.quote(shown(a)) for a in sys.argv[1:])
            if sys.argv[1:2] == ["campaign"]
            else f"ffsr campaign --report {shlex.quote(shown(store.path))}"
        )
        payload["html"] = str(args.html)
        payload["html_bytes"] = write_bytes(
            args.html, campaign_html(store, command).encode("utf-8"), args.force, "--html"
        )
    return emit(args, payload, _table)


CAPTURE_CSV = ("capture_admissible", "capture_time", "capture_min_abs_measure", "impulse", "impulse_norm")
"""The columns a capture campaign's CSV adds (its window's outcome per case)."""


def _csv_text(summaries, axes: list[str]) -> str:
    out = io.StringIO()
    writer = csv.writer(out)
    captures = any(s.capture is not None for s in summaries)
    writer.writerow(
        [
            "case",
            "name",
            *axes,
            "samples",
            "samples_done",
            "admissible_fraction",
            "best_e1",
            "best_e2",
            "best_e3",
            "best_n",
            "best_theta0_deg",
            "best_min_abs_measure",
            "robustness_deg",
            *(CAPTURE_CSV if captures else ()),
        ]
    )
    for s in summaries:
        values = [
            json.dumps(s.values.get(a)) if isinstance(s.values.get(a), (dict, list)) else s.values.get(a) for a in axes
        ]
        quaternion = s.best_quaternion or [None] * 4
        writer.writerow(
            [
                s.case_id,
                s.name,
                *values,
                s.samples,
                s.done,
                s.admissible_fraction,
                *quaternion,
                s.best_theta0_deg,
                s.best_min_abs_measure,
                s.robustness_deg,
                *(_capture_cells(s.capture) if captures else []),
            ]
        )
    return out.getvalue()


def _capture_cells(capture: dict | None) -> list:
    """A capture case's columns of the CSV (empty for a case not run yet)."""
    if not capture:
        return [None] * 5
    impulse = None if capture["impulse"] is None else json.dumps(capture["impulse"])
    return [
        capture["admissible"],
        capture["capture_time"],
        capture["min_abs_measure"],
        impulse,
        capture["impulse_norm"],
    ]
