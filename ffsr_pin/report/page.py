"""One self-contained HTML page made of sections: the template, its CSS (screen and print), and the blocks.

A page is a title and a list of :class:`Section`; each section's body is HTML built from the blocks below:
:func:`table` (a real ``<table>``, units in the header, so it pastes into a spreadsheet), :func:`figure`
(a matplotlib Figure embedded as base64 PNG), :func:`embedded_page` (another self-contained HTML page, such as
meshcat's animation, in an ``<iframe srcdoc>``), :func:`preformatted` and :func:`paragraph`.
Nothing is loaded from elsewhere: no script, style sheet, font or image comes from a file or the network.

A study's report (``sections.study_sections``) and a campaign's page are both ``render_page(title, sections)``::

    cases = table(("case", "margin S0 [-]", "admissible fraction [-]"), rows, key="cases")
    html = render_page("campaign", [Section("cases", "Cases", cases),
                                    Section("fraction", "Admissible fraction", figure(fig, "against S0", "figure-fraction"))])
"""

from __future__ import annotations

import base64
import html
import io
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

from ffsr_pin.plots import ADMISSIBLE_COLOR, INADMISSIBLE_COLOR
from ffsr_pin.quoting import without_surrogates

MISSING = "—"
"""What a cell shows for a value the computation did not give."""
FIGURE_DPI = 100


@dataclass
class Section:
    """A numbered part of the page: ``key`` (its HTML id), ``title`` and ``body`` (HTML)."""

    key: str
    title: str
    body: str


def escape(text: object) -> str:
    """``text`` for the page: HTML-escaped, and a file name that is not UTF-8 (``bad\\xff.yaml``) as such."""
    return html.escape(without_surrogates(str(text)), quote=True)


def number(value: object, digits: int = 4) -> str:
    """A number with ``digits`` decimals; None or NaN as :data:`MISSING`; bools and text as they are."""
    if value is None:
        return MISSING
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, (int,)) and not isinstance(value, bool):
        return str(value)
    try:
        value = float(value)
    except (TypeError, ValueError):
        return str(value)
    if value != value:
        return MISSING
    return f"{value:.{digits}f}"


def verdict_class(admissible: bool | None) -> str:
    return "" if admissible is None else ("admissible" if admissible else "inadmissible")


def badge(admissible: bool, yes: str = "admissible", no: str = "inadmissible") -> str:
    """A word in the admissible or the inadmissible colour."""
    return f'<span class="badge {verdict_class(admissible)}">{escape(yes if admissible else no)}</span>'


def table(
    headers: Sequence[str],
    rows: Iterable[Sequence[object]],
    caption: str | None = None,
    row_classes: Sequence[str] | None = None,
    key: str | None = None,
) -> str:
    """A ``<table>``: ``headers`` carry the units (``"mass [kg]"``); cells are text (already formatted) or HTML
    given as ``("html", markup)``."""
    rows = list(rows)
    classes = list(row_classes) if row_classes is not None else [""] * len(rows)
    head = "".join(f'<th scope="col">{escape(h)}</th>' for h in headers)
    body = []
    for row, cls in zip(rows, classes):
        cells = "".join(
            f"<td>{cell[1] if isinstance(cell, tuple) and cell[0] == 'html' else escape(cell)}</td>" for cell in row
        )
        body.append(f'<tr class="{cls}">{cells}</tr>' if cls else f"<tr>{cells}</tr>")
    ident = f' id="{escape(key)}"' if key else ""
    title = (
        f'<p class="table-title">{escape(caption)}</p>' if caption else ""
    )  # outside the table: it copies as data only
    return f"{title}<table{ident}><thead><tr>{head}</tr></thead><tbody>{''.join(body)}</tbody></table>"


def key_values(rows: Iterable[tuple[str, object]], caption: str | None = None, key: str | None = None) -> str:
    """A two-column table of (quantity [unit], value)."""
    return table(("quantity", "value"), rows, caption=caption, key=key)


def figure_png(figure, dpi: int = FIGURE_DPI) -> bytes:
    """PNG bytes of a matplotlib Figure (closed afterwards if it belongs to pyplot)."""
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=dpi)
    try:
        import matplotlib.pyplot as plt

        plt.close(figure)
    except Exception:  # an Agg Figure that pyplot does not manage
        pass
    return buffer.getvalue()


def figure(fig, caption: str, key: str, alt: str | None = None) -> str:
    """A ``<figure>`` with the PNG embedded as a data URL and its caption."""
    data = base64.b64encode(figure_png(fig)).decode("ascii")
    return (
        f'<figure id="{escape(key)}" class="plot"><img alt="{escape(alt or caption)}" src="data:image/png;base64,{data}">'
        f"<figcaption>{escape(caption)}</figcaption></figure>"
    )


def embedded_page(page_html: str, title: str, key: str, height_px: int = 520, print_note: str = "") -> str:
    """Another self-contained page in an ``<iframe srcdoc>`` (same origin, offline); on paper, a note instead."""
    note = f'<p class="print-only">{escape(print_note)}</p>' if print_note else ""
    return (
        f'<figure id="{escape(key)}" class="embedded"><iframe title="{escape(title)}" srcdoc="{escape(page_html)}" '
        f'style="height:{height_px}px" loading="eager"></iframe><figcaption>{escape(title)}</figcaption>{note}</figure>'
    )


def preformatted(text: str, key: str | None = None) -> str:
    ident = f' id="{escape(key)}"' if key else ""
    return f"<pre{ident}>{escape(text)}</pre>"


def paragraph(text: str, html_ok: bool = False) -> str:
    return f"<p>{text if html_ok else escape(text)}</p>"


CSS = """
* { box-sizing: border-box; }
body { font: 15px/1.45 system-ui, -apple-system, "Segoe UI", Roboto, "DejaVu Sans", sans-serif; color: %(ink)s;
       max-width: 1100px; margin: 0 auto; padding: 1.2em 1.6em 3em; background: #fff; }
header h1 { font-size: 1.6em; margin: 0 0 .2em; }
header p { margin: .1em 0; color: #555; }
nav ol { columns: 2; margin: .6em 0 0; padding-left: 1.4em; }
section { border-top: 1px solid %(rule)s; margin-top: 1.6em; padding-top: .4em; }
h2 { font-size: 1.25em; margin: .4em 0 .5em; }
table { border-collapse: collapse; margin: .6em 0 1em; font-variant-numeric: tabular-nums; }
p.table-title { font-weight: 600; margin: 1em 0 .2em; }
th, td { border: 1px solid %(rule)s; padding: .25em .6em; text-align: left; vertical-align: top; }
th { background: #f2f2f4; font-weight: 600; }
tr.admissible td:first-child { border-left: 5px solid %(admissible)s; }
tr.inadmissible td:first-child { border-left: 5px solid %(inadmissible)s; }
tr.best td { background: #e3f3ec; font-weight: 600; }
.badge { font-weight: 700; padding: 0 .35em; border-radius: 3px; color: #fff; }
.badge.admissible { background: %(admissible)s; }
.badge.inadmissible { background: %(inadmissible)s; }
figure { margin: .8em 0 1.2em; }
figure.plot img { max-width: 100%%; height: auto; display: block; }
figcaption { font-size: .9em; color: #444; margin-top: .3em; }
figure.embedded iframe { width: 100%%; border: 1px solid %(rule)s; display: block; background: #fff; }
pre { background: #f6f6f8; border: 1px solid %(rule)s; padding: .7em; overflow-x: auto; font-size: .85em; white-space: pre-wrap; }
.verdict { font-size: 1.1em; }
.print-only { display: none; }
@media print {
  @page { size: A4; margin: 14mm; }
  body { max-width: none; padding: 0; font-size: 10.5pt; }
  nav { display: none; }
  section { break-inside: auto; border-top: 0.5pt solid #999; }
  h2 { break-after: avoid; }
  figure, table, pre { break-inside: avoid; }
  p.table-title { break-after: avoid; }
  figure.embedded iframe { display: none; }
  .print-only { display: block; font-style: italic; }
  .badge, th, tr td:first-child { -webkit-print-color-adjust: exact; print-color-adjust: exact; }
  a { color: inherit; text-decoration: none; }
}
""" % {
    "admissible": ADMISSIBLE_COLOR,
    "inadmissible": INADMISSIBLE_COLOR,
    "ink": "#1d1d1f",
    "rule": "#c8c8cc",
}


def render_page(title: str, sections: Sequence[Section], subtitle: Sequence[str] = ()) -> str:
    """The whole page: header, table of contents, the numbered sections; one string of HTML."""
    toc = "".join(f'<li><a href="#{escape(s.key)}">{escape(s.title)}</a></li>' for s in sections)
    body = "".join(
        f'<section id="{escape(s.key)}"><h2>{k}. {escape(s.title)}</h2>{s.body}</section>'
        for k, s in enumerate(sections, start=1)
    )
    lines = "".join(f"<p>{escape(line)}</p>" for line in subtitle)
    return (
        '<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
        '<meta name="viewport" content="width=device-width, initial-scale=1">'
        "<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; img-src data: blob:; style-src 'unsafe-inline'; "
        "script-src 'unsafe-inline' 'unsafe-eval' blob:; worker-src blob:; connect-src data: blob:; frame-src 'self' about: data: blob:; child-src 'self' about: blob:\">"
        f"<title>{escape(title)}</title><style>{CSS}</style></head><body>"
        f"<header><h1>{escape(title)}</h1>{lines}<nav><ol>{toc}</ol></nav></header>{body}</body></html>\n"
    )
