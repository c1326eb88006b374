"""Progress bars on stderr that cost nothing when switched off.

A ``tqdm`` bar starts its monitor thread (``tqdm.monitor_interval``) even when created with ``disable=True``, and
that thread never exits. A process with a second thread cannot fork safely, so
:class:`~ffsr_pin.processes.CallBeside` then runs its call in this process instead of beside it: a scan with its
bar switched off (the edge finder's, inside ``plan``) made the plan's two halves run one after the other.
:func:`progress_bar` therefore builds a real bar only when it is shown, and otherwise :class:`NoBar`, which
starts nothing, and a shown bar has no monitor thread either (``monitor_interval = 0``: the toolkit's bars are
updated often enough that nothing needs catching up), so a search with its bar shown still forks.
"""

from __future__ import annotations

import sys


class NoBar:
    """The switched-off bar: the calls and attributes of a ``tqdm`` bar the toolkit uses, doing nothing."""

    total: int | None = None
    n: int = 0

    def refresh(self) -> None:
        return None

    def update(self, n: int = 1) -> None:
        return None

    def set_postfix_str(self, text: str = "", refresh: bool = True) -> None:
        return None

    def close(self) -> None:
        return None

    def __enter__(self) -> NoBar:
        return self

    def __exit__(self, *exc) -> None:
        return None


def progress_bar(enabled: bool, **options):
    """A ``tqdm`` bar on stderr, transient (``leave=False``), with ``options`` (``total``, ``desc``, ``unit``...)
    when ``enabled``; otherwise a :class:`NoBar` (no thread, no import of tqdm)."""
    if not enabled:
        return NoBar()
    from tqdm import tqdm

    class Bar(tqdm):
        monitor_interval = 0  # no monitor thread (see the module doc)

    return Bar(file=sys.stderr, leave=False, **options)
