"""What a command prints on stdout: one JSON object with ``--json``, else its readable table."""

from __future__ import annotations

import argparse
import json
import math
from collections.abc import Callable
from typing import Any

from ffsr_pin.quoting import printable_strings


def jsonable(value: Any) -> Any:
    """``value`` with numpy's arrays and scalars as lists and numbers, and a non-finite number as null."""
    import numpy as np

    if isinstance(value, dict):
        return {k: jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return jsonable(value.tolist())
    if isinstance(value, (np.floating, float)):
        value = float(value)
        return value if math.isfinite(value) else None
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.bool_):
        return bool(value)
    return value


def emit(args: argparse.Namespace, payload: dict, table: Callable[[dict], str]) -> int:
    """Print ``payload`` as JSON with --json, else as the readable ``table``; not after a stop signal whose
    exception a library swallowed (:func:`~ffsr_pin.processes.raise_if_interrupted`)."""
    from ffsr_pin.processes import raise_if_interrupted

    raise_if_interrupted()
    if getattr(args, "json", False):
        print(json.dumps(jsonable(payload), indent=2))
    else:
        print(table(printable_strings(payload)))  # a name's NUL, ESC, newline or bidi override as its escape
    return 0
