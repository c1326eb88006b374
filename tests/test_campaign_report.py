"""``ffsr campaign --report DB --html F.html``: the campaign's page, checked as a file and in headless Chromium
with no network, against ``--report DB --json`` of the same database.

The database is one small campaign run once: Example 2, 2 margins × 32 attitudes, one worker.
"""

from __future__ import annotations

import html
import json
import re
import sqlite3
from html.parser import HTMLParser
from pathlib import Path

import pytest
import yaml
from cdp import CHROMIUM, Browser
from PIL import Image
from test_campaign import EXAMPLE2, error_of, ffsr

needs_chromium = pytest.mark.skipif(CHROMIUM is None, reason="chromium is not installed (apt-get install -y chromium)")


@pytest.fixture(scope="module")
def run(tmp_path_factory) -> dict:
    folder = tmp_path_factory.mktemp("campaign-report")
    campaign = folder / "tiny.yaml"
    campaign.write_text(
        yaml.safe_dump(
            {"configuration": str(EXAMPLE2), "samples": 32, "chunk": 32, "axes": {"singularity.margin": [-5.0, -10.0]}},
            sort_keys=False,
        )
    )
    db = folder / "tiny.sqlite"
    ffsr(campaign, "--db", db, "--workers", 1, "--no-progress")
    page = folder / "tiny.html"
    payload = json.loads(ffsr("--report", db, "--html", page, "--json").stdout)
    assert payload["html"] == str(page) and payload["html_bytes"] == page.stat().st_size
    return {"folder": folder, "campaign": campaign, "db": db, "page": page, "payload": payload}


class _Tables(HTMLParser):
    """The page's tables by id: rows of cell texts, with each row's class."""

    def __init__(self) -> None:
        super().__init__()
        self.tables: dict[str, list[tuple[str, list[str]]]] = {}
        self._table = self._row = self._cell = None

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if tag == "table":
            self._table = self.tables.setdefault(attrs.get("id", ""), [])
        elif tag == "tr" and self._table is not None:
            self._row = (attrs.get("class") or "", [])
            self._table.append(self._row)
        elif tag in ("td", "th") and self._row is not None:
            self._cell = []

    def handle_data(self, data):
        if self._cell is not None:
            self._cell.append(data)

    def handle_endtag(self, tag):
        if tag in ("td", "th") and self._cell is not None:
            self._row[1].append("".join(self._cell).strip())
            self._cell = None
        elif tag == "table":
            self._table = self._row = None


def _tables(page: Path) -> dict:
    parser = _Tables()
    parser.feed(page.read_text(encoding="utf-8"))
    return parser.tables


def test_page_is_self_contained_and_holds_the_campaign(run):
    text = run["page"].read_text(encoding="utf-8")
    assert re.search(r"(?:src|href)\s*=\s*[\"'](?:https?:)?//", text) is None
    assert re.search(r"url\(\s*['\"]?(?:https?:)?//", text) is None
    assert re.search(r"<(?:script|link)\b", text) is None
    assert "http://" not in text and "https://" not in text
    assert re.findall(r'<section id="([a-z]+)">', text) == ["cases", "fraction", "provenance"]
    assert re.search(r'<figure id="figure-fraction" class="plot"><img alt="[^"]*" src="data:image/png;base64,', text)
    assert run["campaign"].read_text(encoding="utf-8") in html.unescape(text)  # the campaign file, verbatim
    with sqlite3.connect(run["db"]) as connection:
        (version,) = connection.execute("SELECT version FROM campaign").fetchone()
    assert _tables(run["page"])["versions"][1:] == [("", ["ffsr_pin", version])]


def test_every_case_row_has_the_fraction_of_the_json_report(run):
    cases = run["payload"]["cases"]
    assert len(cases) == 2 and all(c["samples_done"] == 32 for c in cases)
    header, *rows = _tables(run["page"])["cases-table"]
    column = header[1].index("admissible fraction [-]")
    assert [r[1][0].removesuffix("best case").strip() for r in rows] == [c["name"] for c in cases]
    for (_, cells), case in zip(rows, cases):
        assert float(cells[column]) == pytest.approx(case["admissible_fraction"], abs=5e-5)  # printed with 4 decimals
        assert float(cells[header[1].index("min |measure| of the best attitude [-]")]) == pytest.approx(
            case["best_min_abs_measure"], abs=5e-5
        )
    # The best case is the one of largest admissible fraction (the smaller margin |S0| here), and only it is marked.
    best = max(range(len(cases)), key=lambda k: cases[k]["admissible_fraction"])
    assert [("best" in cls.split(), "best case" in cells[0]) for cls, cells in rows] == [
        (k == best, k == best) for k in range(len(cases))
    ]
    assert cases[best]["name"] in re.search(
        r'<p class="verdict">([^<]*)</p>', run["page"].read_text(encoding="utf-8")
    ).group(1)


@needs_chromium
@pytest.mark.xdist_group("chromium")  # one Chromium at a time (see the README's test command)
def test_page_in_a_browser_offline(run):
    with Browser(width=1200, height=900) as browser:
        browser.open(run["page"].as_uri(), budget_ms=1000)
        browser.fit_to_content()
        browser.advance(100)
        assert browser.console_errors() == []
        assert browser.external_requests() == []
        assert browser.evaluate(
            "(() => { const i = document.querySelector('#figure-fraction img'); return i.complete && i.naturalWidth > 100; })()"
        )
        assert browser.evaluate("document.querySelectorAll('#cases-table tbody tr').length") == 2
        shot = browser.screenshot(run["folder"] / "page.png")
    assert Image.open(shot).size[1] > 900  # the whole page


def test_an_existing_page_needs_force(run):
    page = run["folder"] / "again.html"
    page.write_text("keep me")
    message = error_of("--report", run["db"], "--html", page)
    assert "--html" in message and "--force" in message
    assert page.read_text() == "keep me"
    ffsr("--report", run["db"], "--html", page, "--force")
    text = page.read_text(encoding="utf-8")
    assert text.startswith("<!DOCTYPE html>") and 'id="cases-table"' in text
    assert not [p for p in run["folder"].iterdir() if p.name.endswith(".tmp")]  # no temporary file left behind


def test_bad_databases_are_one_line_errors(run, tmp_path):
    assert "campaign database not found" in error_of(
        "--report", tmp_path / "none.sqlite", "--html", tmp_path / "r.html"
    )
    junk = tmp_path / "junk.sqlite"
    junk.write_text("not a database")
    assert "is not a campaign database" in error_of("--report", junk, "--html", tmp_path / "r.html")
    assert "ending in .html" in error_of("--report", run["db"], "--html", tmp_path / "r.txt")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["junk.sqlite"]
