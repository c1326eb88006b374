"""``ffsr report``: the self-contained page of a study, checked as a file and in headless Chromium with no network."""

from __future__ import annotations

import html
import json
import math
import re
import subprocess
import sys
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pytest
from cdp import CHROMIUM, Browser
from PIL import Image
from test_viz import _masks

from ffsr_pin.analysis.classify import ScanSample
from ffsr_pin.analysis.scan import ScanResult
from ffsr_pin.cli import main
from ffsr_pin.planners.base import Recommended
from ffsr_pin.report import Section, render_page
from ffsr_pin.report.page import table
from ffsr_pin.report.study import Start, _robustness_deg, scan_intervals, wilson_interval

ROOT = Path(__file__).resolve().parents[1]
CONFIGS = {"example1": ROOT / "configs" / "example1.yaml", "example2": ROOT / "configs" / "example2.yaml"}
SAMPLES = {"example1": 90, "example2": 64}  # small scans, for the tests' speed
FIGURES = ("figure-robot", "figure-verdict", "figure-measure", "figure-motion", "figure-torques")
MB = 1_000_000
needs_chromium = pytest.mark.skipif(CHROMIUM is None, reason="chromium is not installed (apt-get install -y chromium)")


def _cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "ffsr_pin", *args], capture_output=True, text=True, cwd=ROOT, timeout=600
    )


@pytest.fixture(scope="module")
def pages(tmp_path_factory) -> dict[str, Path]:
    folder = tmp_path_factory.mktemp("report")
    out = {}
    for name, config in CONFIGS.items():
        out[name] = folder / f"{name}.html"
        done = _cli("report", str(config), "--html", str(out[name]), "--samples", str(SAMPLES[name]), "--json")
        assert done.returncode == 0, done.stderr
        payload = json.loads(done.stdout)
        assert payload["html_bytes"] == out[name].stat().st_size
    return out


@pytest.fixture(scope="module")
def plans(plan_json) -> dict[str, dict]:
    return {name: plan_json(name) for name in CONFIGS}  # ffsr plan CONFIG --json, run once a session


class _Tables(HTMLParser):
    """Every ``<table id=...>`` of a page as rows of cell text; ``srcdoc`` attributes collected on the side."""

    def __init__(self) -> None:
        super().__init__()
        self.tables: dict[str, list[list[str]]] = {}
        self.srcdocs: list[str] = []
        self._table = self._row = self._cell = None

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if "srcdoc" in attrs:
            self.srcdocs.append(attrs["srcdoc"])
        if tag == "table" and "id" in attrs:
            self._table = self.tables.setdefault(attrs["id"], [])
        elif tag == "tr" and self._table is not None:
            self._row = []
        elif tag in ("td", "th") and self._row is not None:
            self._cell = []

    def handle_endtag(self, tag):
        if tag in ("td", "th") and self._cell is not None:
            self._row.append("".join(self._cell).strip())
            self._cell = None
        elif tag == "tr" and self._row is not None:
            self._table.append(self._row)
            self._row = None
        elif tag == "table":
            self._table = None

    def handle_data(self, data):
        if self._cell is not None:
            self._cell.append(data)


class _Ids(HTMLParser):
    """Every ``id`` attribute of a page (those inside an ``srcdoc`` are another document's, and not seen)."""

    def __init__(self) -> None:
        super().__init__()
        self.ids: list[str] = []

    def handle_starttag(self, tag, attrs):
        self.ids += [value for name, value in attrs if name == "id"]


def duplicate_ids(page: Path | str) -> list[str]:
    """The ids that more than one element of the page carries (an anchor ``#id`` reaches only the first)."""
    parser = _Ids()
    parser.feed(page.read_text(encoding="utf-8") if isinstance(page, Path) else page)
    return sorted({i for i in parser.ids if parser.ids.count(i) > 1})


def _parse(page: Path | str) -> _Tables:
    parser = _Tables()
    parser.feed(page.read_text(encoding="utf-8") if isinstance(page, Path) else page)
    return parser


def _section(page: Path, key: str) -> str:
    match = re.search(rf'<section id="{key}">(.*?)</section>', page.read_text(encoding="utf-8"), re.S)
    assert match, f"no section {key}"
    return match.group(1)


# -- the file -----------------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", CONFIGS)
def test_page_is_one_small_self_contained_file(pages, name):
    page = pages[name]
    text = page.read_text(encoding="utf-8")
    assert page.stat().st_size < 5 * MB
    documents = [text] + [html.unescape(doc) for doc in _parse(page).srcdocs]
    assert len(documents) == 2  # the page and its meshcat animation
    for document in documents:
        assert re.search(r"<script[^>]+src=", document) is None
        assert re.search(r"<link[^>]+href=", document) is None
        assert re.search(r"url\(\s*['\"]?(?:https?:)?//", document) is None
        assert re.search(r"(?:src|href)\s*=\s*[\"'](?:https?:)?//", document) is None
    assert "MeshCat.Viewer" in documents[1]
    sections = re.findall(r'<section id="([a-z]+)">', text)
    assert sections == ["robot", "verdict", "recommended", "measure", "motion", "torques", "animation", "provenance"]
    for key in FIGURES:
        assert re.search(rf'<figure id="{key}" class="plot"><img alt="[^"]*" src="data:image/png;base64,', text)
    assert CONFIGS[name].read_text(encoding="utf-8") in html.unescape(_section(page, "provenance"))  # verbatim


@pytest.mark.parametrize("name", CONFIGS)
def test_every_id_of_the_page_is_unique(pages, name):
    """The table of contents links to each section by its id: a figure with a section's id would take the link."""
    assert duplicate_ids(pages[name]) == []
    assert duplicate_ids('<section id="a"><figure id="a"></figure></section>') == ["a"]  # the check can fail


@pytest.mark.parametrize("name", CONFIGS)
def test_tables_have_units_and_the_versions(pages, name):
    tables = _parse(pages[name]).tables
    units = re.compile(r"\[[^\]]+\]")
    for key, rows in tables.items():
        header = rows[0]
        if header == ["quantity", "value"]:
            for quantity, _value in rows[1:]:
                assert units.search(quantity) or quantity in {
                    "robot source",
                    "system",
                    "end-effector frame",
                    "path type",
                    "singularity measure",
                    "chosen as",
                    "verdict",
                }, (key, quantity)
        elif key not in ("versions",):
            numeric = [
                i for i, cell in enumerate(rows[1][1:], start=1) if re.fullmatch(r"-?\d+(\.\d+)?(e[-+]\d+)?", cell)
            ]
            for i in numeric:
                assert units.search(header[i]), (key, header[i])
    versions = dict(tables["versions"][1:])
    assert set(versions) >= {"ffsr_pin", "pin", "numpy", "scipy", "meshcat"}
    assert all(re.match(r"\d+\.\d+", v) for v in versions.values())


def test_planar_verdict_holds_the_numbers_of_ffsr_plan(pages, plans):
    plan, tables = plans["example1"], _parse(_section(pages["example1"], "verdict")).tables
    for key, intervals in (
        ("admissible-intervals", plan["admissible_deg"]),
        ("inadmissible-intervals", plan["inadmissible_deg"]),
    ):
        assert [row[:2] for row in tables[key][1:]] == [[f"{a:.2f}", f"{b:.2f}"] for a, b in intervals]
    assert tables["tangent-configurations"][1:] == [[f"{x:.4f}" for x in row] for row in plan["tangent_configurations"]]
    verdict = html.unescape(re.sub(r"<[^>]+>", " ", _section(pages["example1"], "verdict")))
    for a, b in plan["admissible_deg"]:
        assert f"{a:.2f}" in verdict and f"{b:.2f}" in verdict
    # The recommended start lies inside an admissible interval of the plan.
    recommended = dict(_parse(_section(pages["example1"], "recommended")).tables["recommended-table"][1:])
    theta0 = float(recommended["initial base angle θ0 [deg]"])
    assert any((theta0 - a) % 360.0 <= (b - a) % 360.0 for a, b in plan["admissible_deg"])
    assert recommended["verdict"] == "admissible"


def test_spatial_verdict_holds_the_numbers_of_ffsr_plan(pages, plans):
    plan, tables = plans["example2"], _parse(_section(pages["example2"], "verdict")).tables
    rows = tables["tangent-solutions"][1:]
    solutions = plan["solutions"]
    assert len(rows) == len(solutions) > 0
    for row, solution in zip(rows, solutions):
        assert row[:3] == [f"{x:.4f}" for x in solution["tangent_q"]]
        assert row[4:8] == [f"{x:.4f}" for x in solution["initial_quaternion"]]
        assert row[9] == ("admissible" if solution["admissible"] else "inadmissible")
        assert row[10] == f"{solution['min_abs_measure']:.4f}"
    recommended = dict(_parse(_section(pages["example2"], "recommended")).tables["recommended-table"][1:])
    expected = plan["recommended"]
    assert (
        recommended["initial attitude [e1, e2, e3, n] [-]"]
        == "[" + ", ".join(f"{x:.4f}" for x in expected["initial_quaternion"]) + "]"
    )
    robustness = [v for k, v in recommended.items() if k.startswith("robustness_deg")][0]
    assert robustness == ("—" if expected.get("robustness_deg") is None else f"{expected['robustness_deg']:.3f}")
    # The admissible fraction and its Wilson interval, from the page's own counts.
    fraction = dict(tables["scan-fraction"][1:])
    n, k = int(fraction["sampled initial attitudes [-]"]), int(fraction["admissible samples [-]"])
    assert n == SAMPLES["example2"]
    low, high = (float(x) for x in fraction["95% Wilson interval [-]"].split(" … "))
    assert low <= k / n <= high
    assert (low, high) == pytest.approx(wilson_interval(k, n), abs=1e-4)


def test_wilson_interval_matches_its_closed_form():
    z = 1.959963984540054  # the 97.5 % quantile of the normal distribution
    for k, n in ((50, 64), (0, 20), (20, 20), (3, 1000)):
        p = k / n
        centre = (p + z * z / (2 * n)) / (1 + z * z / n)
        half = z / (1 + z * z / n) * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
        assert wilson_interval(k, n) == pytest.approx((max(0.0, centre - half), min(1.0, centre + half)), abs=1e-12)


def test_robustness_is_shown_only_for_the_recommended_start():
    start = Start("x", np.array([0.0, 0.0, 0.2588190451, 0.9659258263]), None, 10.0, planar=True)  # θ0 = 30°
    planned = Recommended(start.quaternion, None, None, 4.5, "the plan's", 30.0)
    assert _robustness_deg(start, planned, {}) == 4.5
    assert _robustness_deg(start, None, {}) is None
    assert _robustness_deg(start, None, {"robustness_deg": 3.0, "robustness_centre": {"theta0_deg": 30.0}}) == 3.0
    assert (
        _robustness_deg(
            start,
            None,
            {"robustness_deg": 3.0, "robustness_centre": {"quaternion": [0, 0, -0.2588190451, -0.9659258263]}},
        )
        == 3.0
    )
    assert (
        _robustness_deg(start, None, {"robustness_deg": 3.0, "robustness_centre": {"theta0_deg": 31.0}}) is None
    )  # another start


def test_scan_intervals_put_edges_half_way_between_samples():
    def scan(admissible_at):
        samples = [
            ScanSample(np.zeros(4), admissible_at(t), True, 1.0, 1.0, "reached", None, float(t))
            for t in range(0, 360, 10)
        ]
        return ScanResult(samples=samples[7:] + samples[:7], measure="augmented", margin=5.0)  # any order

    assert scan_intervals(scan(lambda t: 100 <= t <= 200)) == ([[95.0, 205.0]], [[205.0, 95.0]])
    assert scan_intervals(scan(lambda t: t >= 300 or t <= 20)) == ([[295.0, 25.0]], [[25.0, 295.0]])  # wraps through 0°
    assert scan_intervals(scan(lambda t: t not in (50, 60))) == ([[65.0, 45.0]], [[45.0, 65.0]])
    assert scan_intervals(scan(lambda t: True)) == ([[0.0, 360.0]], [])
    assert scan_intervals(scan(lambda t: False)) == ([], [[0.0, 360.0]])


def test_a_path_other_than_a_line_has_a_report(tmp_path):
    page = tmp_path / "polyline.html"
    assert (
        main(["report", str(ROOT / "configs" / "example1_polyline.yaml"), "--html", str(page), "--samples", "36"]) == 0
    )
    verdict = _section(page, "verdict")
    assert "edge finder" in html.unescape(verdict)  # section IV needs a line; ffsr plan's edge finder does not
    tables = _parse(verdict).tables
    assert "tangent-configurations" not in tables
    rows = tables["admissible-intervals"][1:] + tables["inadmissible-intervals"][1:]
    assert rows and sum(float(width) for _a, _b, width in rows) == pytest.approx(360.0, abs=0.02)


def test_a_page_without_the_animation_has_no_meshcat_scene(tmp_path, pages):
    """--no-animation: every section but the 3-D one, no srcdoc page, and far fewer bytes."""
    page = tmp_path / "still.html"
    assert (
        main(
            [
                "report",
                str(CONFIGS["example1"]),
                "--html",
                str(page),
                "--samples",
                str(SAMPLES["example1"]),
                "--no-animation",
            ]
        )
        == 0
    )
    text = page.read_text()
    assert '<section id="animation">' not in text and _parse(text).srcdocs == []
    full = pages["example1"]
    assert '<section id="animation">' in full.read_text() and page.stat().st_size < 0.7 * full.stat().st_size
    for key in ("robot", "verdict", "torques", "provenance"):
        assert f'<section id="{key}">' in text


def test_a_page_is_a_list_of_sections():
    """A campaign's page is built the same way: a title and sections of tables and figures."""
    page = render_page(
        "campaign",
        [
            Section(
                "cases",
                "Cases",
                table(("margin S0 [-]", "admissible fraction [-]"), [["5", "0.47"], ["10", "0.40"]], key="cases"),
            )
        ],
    )
    assert '<section id="cases"><h2>1. Cases</h2>' in page and '<a href="#cases">Cases</a>' in page
    assert _parse(page).tables["cases"] == [["margin S0 [-]", "admissible fraction [-]"], ["5", "0.47"], ["10", "0.40"]]


# -- in the browser -----------------------------------------------------------------------------------------

ANIMATION_RECT = """(() => { const f = document.querySelector('#animation iframe'); f.scrollIntoView();
  const r = f.getBoundingClientRect(); return {x: r.x + scrollX, y: r.y + scrollY, width: r.width, height: r.height}; })()"""
FIGURES_LOADED = """[...document.querySelectorAll('figure.plot img')].map(i => [i.closest('figure').id, i.complete && i.naturalWidth > 100])"""
ANIMATOR = "document.querySelector('#animation iframe').contentWindow.viewer.animator"
PLAYBACK = f"(() => {{ const a = {ANIMATOR}; return {{playing: a.playing, duration: a.duration, actions: a.actions.length}}; }})()"


def _show_instant(browser: Browser, fraction: float) -> None:
    """Stop meshcat's player at ``fraction`` of its animation and wait until two frames have been drawn."""
    browser.evaluate(
        f"""(() => {{ const a = {ANIMATOR}; a.pause(); a.seek({fraction} * a.duration);
        const w = document.querySelector('#animation iframe').contentWindow;
        return new Promise(done => w.requestAnimationFrame(() => w.requestAnimationFrame(() => done(true)))); }})()"""
    )


@needs_chromium
@pytest.mark.xdist_group("chromium")  # one Chromium at a time (see the README's test command)
@pytest.mark.parametrize("name", CONFIGS)
def test_page_in_a_browser_offline(pages, name, tmp_path):
    # The page loads and its animation starts on virtual time; the two instants looked at are then set on meshcat's
    # own player, not played through: 8 s of software-rendered WebGL frames, with the clock stopped for each
    # screenshot, once left Chromium silent for over 360 s on CI's loaded cores
    with Browser(width=1200, height=900, timeout_s=180.0) as browser:
        browser.open(pages[name].as_uri(), budget_ms=1500)
        browser.advance(100)
        assert browser.console_errors() == []
        assert browser.external_requests() == []
        assert dict(browser.evaluate(FIGURES_LOADED)) == {key: True for key in FIGURES}
        assert browser.evaluate("!!document.querySelector('#animation iframe').contentDocument.querySelector('canvas')")
        playback = browser.evaluate(PLAYBACK)
        assert playback["playing"] and playback["actions"] > 0  # it plays on its own, as the page opens
        assert playback["duration"] == pytest.approx(6.0, rel=0.05)  # the longest run in the 6 s of playback
        browser.run_freely()
        clip = browser.evaluate(ANIMATION_RECT)
        _show_instant(browser, 0.0)
        early = np.asarray(Image.open(browser.screenshot(tmp_path / "early.png", clip)).convert("RGB")).astype(int)
        _show_instant(browser, 1.0)
        late = np.asarray(Image.open(browser.screenshot(tmp_path / "late.png", clip)).convert("RGB")).astype(int)
        assert browser.console_errors() == []
        assert browser.external_requests() == []
    for image in (early, late):
        assert len(np.unique(image.reshape(-1, 3), axis=0)) > 500  # the WebGL scene is drawn
        assert _masks(image)["base"].sum() > 500  # with the robot's base
    changed = np.abs(early - late).sum(axis=-1) > 40
    assert changed.mean() > 0.005  # the animation moves the scene
    assert (_masks(early)["base"] ^ _masks(late)["base"]).sum() > 200  # ... and it is the robot that moved


# -- writing the file ---------------------------------------------------------------------------------------


def test_an_existing_page_needs_force(tmp_path, capsys):
    page = tmp_path / "r1.html"
    page.write_text("keep me")
    assert main(["report", str(CONFIGS["example1"]), "--html", str(page), "--samples", "8"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("ffsr: error: ") and "--force" in err and err.count("\n") == 1
    assert page.read_text() == "keep me"
    assert main(["report", str(CONFIGS["example1"]), "--html", str(page), "--samples", "8", "--force"]) == 0
    assert page.read_text(encoding="utf-8").startswith("<!DOCTYPE html>")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r1.html"]  # no temporary file left behind


def test_a_page_that_appears_during_the_run_is_not_overwritten(tmp_path, monkeypatch, capsys):
    """The existence check happens again when the file is written (cli/output.py), not only before the run."""
    import ffsr_pin.report as report

    page = tmp_path / "r1.html"
    original = report.run_study

    def run_then_someone_writes(*args, **kwargs):
        study = original(*args, **kwargs)
        page.write_text("arrived meanwhile")
        return study

    monkeypatch.setattr(report, "run_study", run_then_someone_writes)
    assert main(["report", str(CONFIGS["example1"]), "--html", str(page), "--samples", "8"]) == 2
    assert "--force" in capsys.readouterr().err
    assert page.read_text() == "arrived meanwhile"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r1.html"]


@pytest.mark.parametrize(
    "args, message",
    [
        (["--html", "{tmp}/r.txt"], "ending in .html"),
        (["--html", "{tmp}/no/such/folder/r.html"], "does not exist"),
        (["--html", "{tmp}/r.html", "--samples", "0"], "must be a positive integer"),
    ],
)
def test_bad_input_is_one_line(tmp_path, args, message):
    args = [a.replace("{tmp}", str(tmp_path)) for a in args]
    done = _cli("report", str(CONFIGS["example1"]), *args)
    assert done.returncode == 2
    assert done.stderr.startswith("ffsr: error: ") and message in done.stderr and done.stderr.count("\n") == 1
    assert list(tmp_path.iterdir()) == []
