"""User values echoed in messages, cut short.

An error message names the bad value so that the user can find it, but a value can be huge: a YAML alias
expanded a billion times, a 10-MB string, a 5000-digit number. :func:`quoted` builds a bounded ``repr`` that
never walks more than a few elements of a container (``reprlib``) and cuts the text to about
:data:`LIMIT` characters, saying how long the whole was.
"""

from __future__ import annotations

import reprlib
import unicodedata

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


def printable(text: str) -> str:
    """``text`` with every character a terminal or a page would not show as itself written as its escape: control
    characters (NUL ``\\x00``, ESC ``\\x1b``, a newline ``\\n``), format characters (the bidi override ``\\u202e``,
    which reorders what follows it), line and paragraph separators, and the bytes of a file name that is not UTF-8
    (``bad\\xff.yaml``, which Python holds as a lone surrogate and no UTF-8 stream can write). Letters of any
    script, symbols and spaces stay as they are: a name in a table reads as its figure's label does."""
    if text.isprintable():
        return text
    return "".join(_escaped(ch) for ch in text)


def _escaped(ch: str) -> str:
    if ch.isprintable() or unicodedata.category(ch) == "Zs":
        return ch
    code = ord(ch)
    if 0xDC80 <= code <= 0xDCFF:  # a byte that was not UTF-8, as os.fsdecode keeps it (surrogateescape)
        return f"\\x{code - 0xDC00:02x}"
    return ch.encode("unicode_escape").decode("ascii")


def without_surrogates(text: str) -> str:
    """``text`` with the lone surrogates of a file name that is not UTF-8 written as ``\\xNN`` (and any other as its
    escape), so that it can be encoded as UTF-8; every other character as it is (newlines included)."""
    return "".join(_escaped(ch) if 0xD800 <= ord(ch) <= 0xDFFF else ch for ch in text)


def printable_strings(value: object) -> object:
    """``value`` with :func:`printable` applied to every string in it (dict keys and values, lists, tuples)."""
    if isinstance(value, str):
        return printable(value)
    if isinstance(value, dict):
        return {printable_strings(k): printable_strings(v) for k, v in value.items()}
    if isinstance(value, list):
        return [printable_strings(v) for v in value]
    if isinstance(value, tuple):  # a named tuple's fields stay as they are
        return tuple(printable_strings(v) for v in value) if type(value) is tuple else value
    return value
