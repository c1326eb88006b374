"""A griffe extension for the API reference: the docstrings' reStructuredText roles as Markdown code.

The package's docstrings cross-reference with Sphinx roles (``:class:`~ffsr_pin.paths.Path```, ``:func:`f```),
which Markdown would print as they stand. Each becomes inline code with the name a reader would see in Sphinx
(``~`` keeps the last component), and an RST literal-block marker ``::`` at the end of a line becomes ``:`` (the
indented block after it is already a Markdown code block).
"""

from __future__ import annotations

import re
from typing import Any

import griffe

_ROLE = re.compile(r":(?:py:)?[a-z]+:`(?P<body>[^`]+)`")


def _shown(match: re.Match[str]) -> str:
    body = match.group("body")
    labelled = re.fullmatch(r"(?P<label>.+?)\s*<(?P<target>[^>]+)>", body)
    if labelled:
        return f"`{labelled.group('label')}`"
    if body.startswith("~"):
        return f"`{body[1:].rsplit('.', 1)[-1]}`"
    return f"`{body}`"


def markdown(text: str) -> str:
    """The docstring ``text`` with its RST roles and literal-block markers in Markdown."""
    text = _ROLE.sub(_shown, text)
    return re.sub(r"(?<=\S)::$", ":", text, flags=re.MULTILINE)


class RstRoles(griffe.Extension):
    """Rewrite every object's docstring once the tree is loaded."""

    def on_object(self, *, obj: griffe.Object, **kwargs: Any) -> None:
        if obj.docstring is not None:
            obj.docstring.value = markdown(obj.docstring.value)
