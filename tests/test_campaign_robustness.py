"""ffsr campaign's robustness_deg: the radius of each case's best attitude, as ``ffsr scan`` computes it.

Example 2's robot, 64 attitudes, margins S0 = −5, −10 and −100 (none admissible at −100), chunks of 32: the
radius each case stores is the one an in-process scan of the same attitudes gives (``scan_attitudes(...,
robustness=True)``, i.e. ``best_robustness``), it is NULL with --no-robustness and for the case without an
admissible attitude, and a resumed run fills the radii a killed client left missing.
"""

from __future__ import annotations

import json
import shutil
import sqlite3
import time
from pathlib import Path

import pytest
import yaml
from test_campaign import (
    EXAMPLE2,
    done_chunks,
    error_of,
    ffsr,
    start_campaign,
    summary_rows,
    wait_for_workers,
    wait_gone,
)

MARGINS = [-5.0, -10.0, -100.0]
CHUNKS = 6  # 3 cases × 64 attitudes / 32 per chunk


def radii(db: Path) -> list[float | None]:
    return [row[-1] for row in summary_rows(db)]


def chunks_done(db: Path) -> int:
    return done_chunks(db, chunk=32)


@pytest.fixture(scope="module")
def folder(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("campaign-robustness")


@pytest.fixture(scope="module")
def campaign_file(folder) -> Path:
    path = folder / "margins.yaml"
    path.write_text(
        yaml.safe_dump(
            {"configuration": str(EXAMPLE2), "samples": 64, "chunk": 32, "axes": {"singularity.margin": MARGINS}},
            sort_keys=False,
        )
    )
    return path


@pytest.fixture(scope="module")
def reference(folder, campaign_file) -> dict:
    """One run with the radii (the default): its database, --json payload and printed table."""
    db = folder / "reference.sqlite"
    payload = json.loads(ffsr(campaign_file, "--db", db, "--workers", 2, "--json", "--no-progress").stdout)
    table = ffsr("--report", db).stdout
    return {"db": db, "payload": payload, "table": table}


def test_each_radius_is_the_one_of_a_scan_of_the_same_attitudes(reference, campaign_file) -> None:
    from ffsr_pin.analysis.scan import scan_attitudes
    from ffsr_pin.campaign import load_campaign

    payload = reference["payload"]
    assert payload["run"] == {"chunks": CHUNKS, "already_done": 0, "computed": CHUNKS, "workers": 2, "radii": 2}
    stored = radii(reference["db"])
    for case, row in zip(load_campaign(campaign_file).cases[:2], payload["cases"]):
        scan = scan_attitudes(case.config(), case.attitudes(), workers=1, progress=False, robustness=True)
        assert scan.robustness.directions == 32 and scan.robustness.degrees > 1.0
        # Same centre, same bracket, the same shells classified by the same engine: the same number.
        assert list(scan.robustness.centre.quaternion) == row["best_quaternion"]
        assert stored[case.index] == pytest.approx(scan.robustness.degrees, abs=1e-9)
        assert row["robustness_deg"] == stored[case.index] and row["robustness_note"] is None
    # A larger |S0| removes admissible attitudes around the same best one: the radius cannot grow.
    assert stored[1] <= stored[0]


def test_a_case_without_an_admissible_attitude_has_no_radius_and_says_why(reference) -> None:
    none = reference["payload"]["cases"][2]
    assert none["admissible_fraction"] == 0.0 and none["best_quaternion"] is None
    assert none["robustness_deg"] is None and none["robustness_note"] == "none admissible"
    assert radii(reference["db"])[2] is None
    line = next(line for line in reference["table"].splitlines() if line.startswith("singularity.margin=-100 "))
    assert line.split()[4:] == ["—", "none", "admissible"]
    assert "(robust —: none admissible: singularity.margin=-100)" in reference["table"]


def test_the_table_and_the_report_show_the_stored_radius(reference, folder) -> None:
    stored = radii(reference["db"])
    table = reference["table"]
    assert "32 directions per shell" in table
    for margin, degrees in zip(MARGINS[:2], stored):
        line = next(line for line in table.splitlines() if line.startswith(f"singularity.margin={margin:g} "))
        assert line.split()[4] == f"{degrees:.2f}"
    report = json.loads(ffsr("--report", reference["db"], "--json", "--csv", folder / "table.csv").stdout)
    assert [c["robustness_deg"] for c in report["cases"]] == stored
    csv_rows = (folder / "table.csv").read_text().splitlines()
    assert (
        csv_rows[0].endswith(",robustness_deg")
        and csv_rows[1].endswith(f",{stored[0]!r}")
        and csv_rows[3].endswith(",")
    )


def test_no_robustness_leaves_the_radii_empty_and_resume_fills_them(reference, folder, campaign_file) -> None:
    db = folder / "no_robustness.sqlite"
    payload = json.loads(
        ffsr(campaign_file, "--db", db, "--workers", 2, "--no-robustness", "--json", "--no-progress").stdout
    )
    assert payload["run"]["computed"] == CHUNKS and payload["run"]["radii"] == 0
    assert radii(db) == [None, None, None]
    assert [c["robustness_note"] for c in payload["cases"]] == ["not computed", "not computed", "none admissible"]
    table = ffsr("--report", db).stdout
    assert "(robust —: not computed: singularity.margin=-5; singularity.margin=-10;" in table
    again = json.loads(ffsr(campaign_file, "--db", db, "--resume", "--no-robustness", "--json", "--no-progress").stdout)
    assert again["run"]["radii"] == 0 and radii(db) == [None, None, None]
    filled = json.loads(ffsr(campaign_file, "--db", db, "--resume", "--workers", 2, "--json", "--no-progress").stdout)
    assert filled["run"]["computed"] == 0 and filled["run"]["radii"] == 2
    assert summary_rows(db) == summary_rows(reference["db"])


def test_a_client_killed_after_the_chunks_before_the_radii_then_resume(reference, folder, campaign_file) -> None:
    db = folder / "killed.sqlite"
    client = start_campaign(campaign_file, "--db", db, "--workers", 2)
    workers = wait_for_workers(client.pid, 2)
    deadline = time.monotonic() + 240
    while chunks_done(db) < CHUNKS:  # every chunk in; the last admissible case's radius takes seconds more
        assert client.poll() is None and time.monotonic() < deadline, client.communicate()[1]
        time.sleep(0.02)
    client.kill()
    client.wait(timeout=30)
    assert wait_gone(workers) == []
    missing = [i for i, degrees in enumerate(radii(db)[:2]) if degrees is None]
    assert missing, "the client finished the radii before it was killed"
    payload = json.loads(ffsr(campaign_file, "--db", db, "--resume", "--workers", 2, "--json", "--no-progress").stdout)
    assert payload["run"]["computed"] == 0 and payload["run"]["radii"] == len(missing)
    assert summary_rows(db) == summary_rows(reference["db"])


def test_a_stored_radius_is_not_computed_again(reference, folder, campaign_file) -> None:
    db = folder / "complete.sqlite"
    shutil.copy(reference["db"], db)
    with sqlite3.connect(db) as connection:
        connection.execute("UPDATE summary SET robustness_deg = NULL WHERE case_id = 1")
    payload = json.loads(ffsr(campaign_file, "--db", db, "--resume", "--workers", 1, "--json", "--no-progress").stdout)
    assert payload["run"]["computed"] == 0 and payload["run"]["radii"] == 1
    assert summary_rows(db) == summary_rows(reference["db"])


def test_report_refuses_the_flags_of_a_run(reference) -> None:
    message = error_of("--report", reference["db"], "--no-robustness")
    assert "--no-robustness is not used with --report" in message
    assert "--resume, --no-robustness are not used" in error_of(
        "--report", reference["db"], "--resume", "--no-robustness"
    )


def test_a_planar_case_has_the_radius_in_theta0_of_a_scan(tmp_path) -> None:
    """Example 1 (planar): the radius is ±δ in θ0 (two directions per shell), as `ffsr scan` gives it."""
    from ffsr_pin.analysis.scan import scan_attitudes
    from ffsr_pin.campaign import load_campaign

    campaign = tmp_path / "planar.yaml"
    campaign.write_text(
        yaml.safe_dump({"configuration": str(EXAMPLE2.with_name("example1.yaml")), "samples": 90, "chunk": 45})
    )
    payload = json.loads(
        ffsr(campaign, "--db", tmp_path / "planar.sqlite", "--workers", 1, "--json", "--no-progress").stdout
    )
    (case,) = load_campaign(campaign).cases
    scan = scan_attitudes(case.config(), case.attitudes(), workers=1, progress=False, robustness=True)
    assert (
        scan.robustness.directions == 2 and scan.robustness.centre.theta0_deg == payload["cases"][0]["best_theta0_deg"]
    )
    assert payload["cases"][0]["robustness_deg"] == pytest.approx(scan.robustness.degrees, abs=1e-9)
