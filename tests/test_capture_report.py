"""The capture section of ``ffsr report`` (issue 29, item 6): the page's tables against ``ffsr capture --json``.

The page is parsed as tests/test_report.py parses it (no browser): the window's table, the best (T, attitude), the
contact and the after-grasp numbers must be those of an independent ``ffsr capture`` run of the same configuration and
attitudes, the window's figure must be there, and the capture's meshcat page unless ``--no-animation``.
"""

from __future__ import annotations

import contextlib
import html
import io
import json
import re

import pytest
from capture_cases import PLANAR, write
from test_report import _parse, _section, duplicate_ids

from ffsr_pin.cli import main

ATTITUDES = 4
WINDOW = {"capture__window": [5.0, 8.0], "capture__samples": 4}
"""Four capture times × four attitudes: a window that runs in a second or two."""


def _run(capsys, *argv) -> tuple[int, str, str]:
    status = main([str(a) for a in argv])
    captured = capsys.readouterr()
    return status, captured.out, captured.err


def _vector(cell: str) -> list[float]:
    return [float(x) for x in cell.strip("[]").split(",")]


def _json(*argv) -> dict:
    """The JSON of ``ffsr ARGV`` run in this process (a module fixture has no capsys)."""
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        status = main([str(a) for a in argv])
    assert status == 0
    return json.loads(out.getvalue())


@pytest.fixture(scope="module")
def capture_page(tmp_path_factory):
    """(configuration, page, report JSON, ``ffsr capture --json`` of the same configuration and attitudes)."""
    folder = tmp_path_factory.mktemp("capture_report")
    config = write(folder, PLANAR, **WINDOW)
    page = folder / "report.html"
    report = _json("report", config, "--html", page, "--samples", "16", "--attitudes", ATTITUDES, "--json")
    capture = _json("capture", config, "--attitudes", ATTITUDES, "--no-progress", "--json")
    return config, page, report, capture


def test_the_capture_is_a_section_before_the_animation(capture_page):
    _, page, report, capture = capture_page
    text = page.read_text(encoding="utf-8")
    sections = re.findall(r'<section id="([a-z]+)">', text)
    assert sections == [
        "robot",
        "verdict",
        "recommended",
        "measure",
        "motion",
        "torques",
        "capture",
        "animation",
        "provenance",
    ]
    assert report["capture"]["capture_time"] == capture["capture_time"] is not None
    assert report["capture"]["impulse"] == pytest.approx(capture["contact"]["impulse"], rel=1e-9, abs=1e-12)
    assert "capture" in report["steps_seconds"]


def test_every_id_of_a_page_with_a_capture_is_unique(capture_page):
    assert duplicate_ids(capture_page[1]) == []


def test_the_window_table_is_the_window_of_ffsr_capture(capture_page):
    _, page, _, capture = capture_page
    rows = _parse(page).tables["capture-window"]
    assert rows[0][:4] == ["T [s]", "admissible", "min |measure| [scale of S0]", "base rate [deg/s]"]
    window = capture["window"]
    assert len(rows) - 1 == len(window) == WINDOW["capture__samples"]
    for row, expected in zip(rows[1:], window):
        assert float(row[0]) == pytest.approx(expected["T"], abs=5e-4)
        assert row[1] == ("admissible" if expected["admissible"] else "inadmissible")
        if expected["min_abs_measure"] is not None:
            assert float(row[2]) == pytest.approx(expected["min_abs_measure"], abs=5e-5)
            assert float(row[3]) == pytest.approx(expected["base_rate"], abs=5e-4)
        assert int(row[4]) == expected["admissible_attitudes"]
        assert row[5].endswith("(chosen)") == (expected["T"] == capture["capture_time"])
    body = _section(page, "capture")
    chosen = re.findall(r'<tr class="([^"]*)">', body.split('id="capture-window"')[1].split("</table>")[0])
    assert chosen.count("admissible best") == 1  # the chosen T is shaded


def test_best_contact_and_after_are_those_of_ffsr_capture(capture_page):
    _, page, _, capture = capture_page
    tables = _parse(page).tables
    best = dict(tables["capture-best"][1:])
    assert float(best["capture time T [s]"]) == pytest.approx(capture["capture_time"], abs=5e-5)
    assert best["initial attitude"] == f"θ0 = {capture['attitude']['theta0_deg'] % 360.0:.2f}°"
    assert best["approach"] == "admissible"
    approach = capture["approach"]
    assert float(best["min |measure| along the approach [scale of S0]"]) == pytest.approx(
        approach["min_abs_measure"], abs=5e-5
    )
    assert float(best["peak base rate along the approach [deg/s]"]) == pytest.approx(
        approach["base_rate_deg_s"], abs=5e-5
    )
    contact = dict(tables["capture-contact"][1:])
    c = capture["contact"]
    assert _vector(contact["impulse (N s, N m s)"]) == pytest.approx(c["impulse"], rel=1e-3, abs=1e-12)
    relative = next(v for k, v in contact.items() if k.startswith("relative velocity removed"))
    assert _vector(relative) == pytest.approx(c["relative_velocity"], rel=1e-3, abs=1e-15)
    for when in ("before", "after"):
        for kind, unit in (("linear", "N s"), ("angular", "N m s")):
            cell = contact[f"{kind} momentum {when} [{unit}]"]
            assert _vector(cell) == pytest.approx(c[f"momentum_{when}"][kind], rel=1e-8, abs=1e-15)
    # the page shows momentum conserved by the impulse, as the JSON does
    assert _vector(contact["angular momentum before [N m s]"]) == pytest.approx(
        _vector(contact["angular momentum after [N m s]"]), rel=1e-8, abs=1e-12
    )
    after = dict(tables["capture-after"][1:])
    a = capture["after"]
    assert float(after["braking duration [s]"]) == pytest.approx(a["braking_duration"], abs=5e-5)
    assert _vector(after["max |τ| of the braking [N m]"]) == pytest.approx(a["max_abs_torque"], abs=5e-5)
    assert _vector(after["stack angular velocity I_locked⁻¹ h [deg/s]"]) == pytest.approx(
        a["stack_angular_velocity_deg_s"], abs=5e-6
    )
    replay = after["replay (ABA: approach, impulse, braking): end-effector off the plan, max [m]"]
    assert float(replay) < 1e-3


def test_the_section_has_the_window_figure_and_the_capture_animation(capture_page):
    _, page, _, _ = capture_page
    body = _section(page, "capture")
    assert re.search(r'<figure id="figure-capture" class="plot"><img alt="[^"]*" src="data:image/png;base64,', body)
    frame = re.search(r'<figure id="capture-animation" class="embedded"><iframe[^>]*srcdoc="([^"]*)"', body)
    assert frame, "no meshcat page in the capture section"
    scene = html.unescape(frame.group(1))
    assert "MeshCat.Viewer" in scene and re.search(r"<script[^>]+src=", scene) is None
    assert len(_parse(page).srcdocs) == 2  # the capture's page, and the motions' of the animation section


def test_no_animation_keeps_the_capture_tables_without_its_meshcat_page(capture_page):
    """Without the animation (``--no-animation``), the capture's section has its tables and figure but no meshcat page."""
    from ffsr_pin.config import load_config
    from ffsr_pin.problem import Problem
    from ffsr_pin.report.capture import capture_section, run_capture_study

    config, page = capture_page[:2]
    capture = run_capture_study(Problem.from_config(load_config(config)), ATTITUDES, animation=False)
    assert capture.animation_html is None and capture.run.timeline is not None
    body = capture_section(capture, config.name).body
    assert 'id="capture-animation"' not in body and 'id="figure-capture"' in body
    assert _parse(body).srcdocs == []
    assert _parse(body).tables["capture-window"] == _parse(page).tables["capture-window"]


def test_attitudes_without_a_capture_is_refused_in_one_line(capsys, tmp_path):
    config = write(tmp_path, PLANAR, target=None, capture=None)
    status, _, err = _run(capsys, "report", config, "--html", tmp_path / "r.html", "--attitudes", "4")
    assert status == 2 and err.count("\n") == 1 and "--attitudes" in err and "target:" in err
    assert not (tmp_path / "r.html").exists()
