"""A capture campaign (issue 29, item 6): a ``target`` axis over spin rates, each case one capture window on Dask.

The window is tiny (4 capture times × 4 attitudes), so that the whole campaign runs in seconds. Each case's stored
verdict, best T, min |measure| and contact impulse must be those of ``ffsr capture --json`` on the configuration
with that target, computed here independently of the campaign (another process, no Dask).
"""

from __future__ import annotations

import contextlib
import copy
import csv
import io
import json
import sqlite3

import pytest
import yaml
from capture_cases import PLANAR, write
from test_campaign import error_of, ffsr, ffsr_in_process, write_campaign

ATTITUDES = 4
SPINS = {"slow": [0.0, 0.0, 1.0], "fast": [0.0, 0.0, 6.0]}
"""The target's body rates [deg/s] of the two cases (planar: about z only)."""


def _campaign(folder, axes=None, name: str = "spins.yaml", **more):
    config = write(folder, PLANAR, capture__window=[5.0, 8.0], capture__samples=4)
    data = {"configuration": config.name, "samples": ATTITUDES}
    data["axes"] = axes or {"target": [{"name": k, "angular_velocity_deg_s": v} for k, v in SPINS.items()]}
    data.update(more)
    path = folder / name
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def _capture_json(folder, spin) -> dict:
    """``ffsr capture --json`` of the base configuration with the target spinning at ``spin`` [deg/s]."""
    from ffsr_pin.cli import main

    data = copy.deepcopy(PLANAR)
    data["target"]["angular_velocity_deg_s"] = spin
    config = write(folder, data, name=f"spin_{spin[2]:g}.yaml", capture__window=[5.0, 8.0], capture__samples=4)
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert main(["capture", str(config), "--attitudes", str(ATTITUDES), "--no-progress", "--json"]) == 0
    return json.loads(out.getvalue())


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    """(folder, database, the run's JSON, ``ffsr capture --json`` per case name)."""
    folder = tmp_path_factory.mktemp("capture_campaign")
    campaign = _campaign(folder)
    db = folder / "spins.sqlite"
    flags = ["--db", db, "--workers", 1, "--json", "--no-progress", "--csv", folder / "spins.csv"]
    payload = json.loads(ffsr(campaign, *flags, "--html", folder / "spins.html").stdout)
    expected = {name: _capture_json(folder, spin) for name, spin in SPINS.items()}
    return folder, db, payload, expected


def test_each_case_stores_the_capture_of_its_target(run):
    _, db, payload, expected = run
    assert payload["run"]["chunks"] == payload["run"]["computed"] == len(SPINS)  # one task per case
    assert payload["axes"] == ["target"]
    with sqlite3.connect(db) as connection:
        rows = connection.execute(
            "SELECT c.name, p.admissible, p.capture_time, p.min_abs_measure, p.impulse, p.theta0_deg, p.payload, "
            "m.samples, m.admissible, m.admissible_fraction FROM captures p JOIN cases c ON c.id = p.case_id "
            "JOIN summary m ON m.case_id = p.case_id ORDER BY c.id"
        ).fetchall()
        assert connection.execute("SELECT COUNT(*) FROM samples").fetchone()[0] == 0  # no scan was run
    assert [r[0] for r in rows] == [f"target={name}" for name in SPINS]
    for name, admissible, T, measure, impulse, theta0, stored, count, good, fraction in rows:
        capture = expected[name.removeprefix("target=")]
        assert bool(admissible) == (capture["capture_time"] is not None and capture["approach"]["admissible"])
        assert T == capture["capture_time"]
        assert measure == pytest.approx(capture["approach"]["min_abs_measure"], rel=1e-9)
        assert json.loads(impulse) == pytest.approx(capture["contact"]["impulse"], rel=1e-9, abs=1e-12)
        assert theta0 == pytest.approx(capture["attitude"]["theta0_deg"] % 360.0, abs=1e-9)
        assert json.loads(stored)["window"] == capture["window"]
        assert count == len(capture["window"]) and good == sum(r["admissible"] for r in capture["window"])
        assert fraction == pytest.approx(capture["window_admissible_fraction"])
    # the two spins are different targets: different captures
    assert rows[0][4] != rows[1][4]


def test_the_summary_csv_and_page_say_the_capture(run):
    folder, _, payload, expected = run
    for case in payload["cases"]:
        capture = expected[case["name"].removeprefix("target=")]
        assert case["finished"] and case["chunks_done"] == case["chunks"] == 1
        assert case["capture"]["capture_time"] == capture["capture_time"]
        assert case["capture"]["impulse"] == pytest.approx(capture["contact"]["impulse"], rel=1e-9, abs=1e-12)
        assert case["robustness_deg"] is None and case["robustness_note"] == "a capture case has none"
    with (folder / "spins.csv").open() as stream:
        table = list(csv.DictReader(stream))
    assert [r["name"] for r in table] == [c["name"] for c in payload["cases"]]
    for row, case in zip(table, payload["cases"]):
        assert float(row["capture_time"]) == case["capture"]["capture_time"]
        assert json.loads(row["impulse"]) == pytest.approx(case["capture"]["impulse"], rel=1e-12)
    page = (folder / "spins.html").read_text()
    assert "contact impulse (N s, N m s)" in page and "best T [s]" in page
    for case in payload["cases"]:
        assert f"{case['capture']['capture_time']:.3f}" in page
    shown = ffsr_in_process("--report", run[1]).stdout  # the table again, from the database
    assert "capture" in shown and "|impulse|" in shown and "target=slow" in shown and "target=fast" in shown


def test_a_finished_capture_case_is_a_done_task_for_resume(run):
    """--resume submits the tasks not in ``done_chunks``: a capture case is done once its row is in."""
    from ffsr_pin.campaign.store import Store

    store = Store.open_for_report(run[1])
    try:
        assert store.done_chunks(256) == {(0, 0), (1, 0)}
    finally:
        store.close()


def test_target_entries_replace_keys_of_the_target(tmp_path):
    from ffsr_pin.campaign import load_campaign

    campaign = load_campaign(_campaign(tmp_path))
    assert [c.capture for c in campaign.cases] == [True, True] and campaign.tasks == 2
    for case, spin in zip(campaign.cases, SPINS.values()):
        target = case.config_data["target"]
        assert target["angular_velocity_deg_s"] == spin
        assert target["name"] == PLANAR["target"]["name"]  # an entry's name labels the case only
        assert target["mass"] == PLANAR["target"]["mass"] and case.samples == ATTITUDES
    mixed = load_campaign(
        _campaign(
            tmp_path,
            {"target": [{"angular_velocity_deg_s": [0, 0, 2]}], "momentum": [[0, 0, 0], [0, 0, 0.5]]},
            name="mixed.yaml",
        )
    )
    assert len(mixed.cases) == 2 and all(c.capture for c in mixed.cases)
    # a scan of the same configuration is another case (a database of one never resumes the other)
    same = load_campaign(_campaign(tmp_path, {"target": [{}], "momentum": [[0, 0, 0]]}, name="same.yaml")).cases[0]
    scan = load_campaign(_campaign(tmp_path, {"momentum": [[0, 0, 0]]}, name="scan.yaml")).cases[0]
    assert same.capture and not scan.capture and same.config_data == scan.config_data and same.key != scan.key


def test_bad_target_axes_are_one_line_errors(tmp_path):
    message = error_of(_campaign(tmp_path, {"target": [[0, 0, 1]]}))
    assert "a target entry is a mapping of target: keys" in message
    message = error_of(_campaign(tmp_path, {"target": [{"angular_velocity_deg_s": [1.0, 0, 1.0]}]}))
    assert "case 'target=#0'" in message  # a planar target spins about z only: the case is named
    plain = write(tmp_path, PLANAR, name="plain.yaml", target=None, capture=None)
    campaign = tmp_path / "plain_campaign.yaml"
    campaign.write_text(
        yaml.safe_dump({"configuration": plain.name, "axes": {"target": [{"angular_velocity_deg_s": [0, 0, 1]}]}})
    )
    message = error_of(campaign)
    assert "needs target: and capture: sections" in message


def test_a_capture_whose_planning_fails_is_the_case_s_reason(tmp_path, monkeypatch):
    """An error of the planning in a worker (one that ffsr capture would print) is stored as the case's reason."""
    import ffsr_pin.intercept.run
    from ffsr_pin.campaign import load_campaign
    from ffsr_pin.campaign.captures import add_capture, capture_rows
    from ffsr_pin.campaign.store import SCHEMA
    from ffsr_pin.campaign.tasks import capture_task
    from ffsr_pin.errors import FfsrError

    case = load_campaign(_campaign(tmp_path)).cases[0]

    def fails(*args, **kwargs):
        raise FfsrError("the approach's inverse kinematics found no branch")

    monkeypatch.setattr(ffsr_pin.intercept.run, "run_capture", fails)
    result = capture_task(case)
    db = sqlite3.connect(":memory:")
    db.executescript(SCHEMA)
    db.execute("INSERT INTO cases VALUES (0, 'c', 'k', '{}', 4, 1, 'pending')")

    add_capture(db, case, result.payload)
    row = capture_rows(db)[0]
    assert row["admissible"] is False and row["capture_time"] is None and row["impulse"] is None
    assert row["reason"] == "the approach's inverse kinematics found no branch"
    assert db.execute("SELECT samples, admissible, admissible_fraction FROM summary").fetchone() == (0, 0, 0.0)
    assert db.execute("SELECT status FROM cases").fetchone() == ("done",)


def test_a_scan_campaign_and_an_older_database_have_no_capture(tmp_path):
    """A campaign without a target axis is made of scans, its JSON has no capture key, and a database made before
    the captures table existed reads as before."""
    from ffsr_pin.campaign import Store, load_campaign

    campaign = load_campaign(write_campaign(tmp_path, samples=8, chunk=4, axes={"singularity.margin": [-5.0]}))
    assert [c.capture for c in campaign.cases] == [False] and campaign.tasks == 2
    db = tmp_path / "old.sqlite"
    store = Store.open_for_run(db, campaign)
    try:
        store.db.execute("DROP TABLE captures")  # as a database of the previous version
        store.committed = 1  # keep the file
    finally:
        store.close()
    store = Store.open_for_report(db)
    try:
        assert store.done_chunks(4) == set() and store.capture_payloads() == {}
        (summary,) = store.summaries()
        assert summary.capture is None and "capture" not in summary.to_json()
    finally:
        store.close()
