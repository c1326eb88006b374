"""User values echoed in messages, cut short.

An error message names the bad value so that the user can find it, but a value can be huge: a YAML alias
expanded a billion times, a 10-MB string, a 5000-digit number. :func:`quoted` builds a bounded ``repr`` that
never walks more than a few elements of a container (``reprlib``) and cuts the text to about
:data:`LIMIT` characters, saying how long the whole was.
"""

from __future__ import annotations

import reprlib

LIMIT = 100
"""Characters of a value shown in a message."""

_REPR = reprlib.Repr()
_REPR.maxlevel, _REPR.maxlist, _REPR.maxtuple, _REPR.maxdict, _REPR.maxset = 3, 6, 6, 6, 6
_REPR.maxstring, _REPR.maxother, _REPR.maxlong = LIMIT, LIMIT, LIMIT


def quoted(value: object, limit: int = LIMIT) -> str:
    """``repr(value)`` of at most about ``limit`` characters (strings are quoted, containers elided)."""
    if isinstance(value, int) and not isinstance(value, bool) and abs(value) > 10**30:
        return f"an integer of about {int(abs(value).bit_length() * 0.30103) + 1} digits"
    text = _REPR.repr(value)
    return shortened(text, limit)


def shortened(text: str, limit: int = LIMIT) -> str:
    """``text`` cut to about ``limit`` characters, with the full length noted."""
    if len(text) <= limit:
        return text
    return f"{text[: limit - 3]}... ({len(text)} characters)"
