"""The ``captures`` table of a campaign database: one row per case of a capture campaign (a ``target`` axis).

Each row is what ``ffsr capture`` says of the case's window (issue 29): the verdict (a capture time whose approach
is admissible and whose braking keeps the torque limit), the best capture time T [s] and its initial attitude
([e1, e2, e3, n], and θ0 [deg] if planar), min |measure| along its approach, the contact impulse (JSON, with the
names of its rows) and its norm, the braking's duration [s], the stack's rotation |I_locked⁻¹ h| [deg/s], the
reason when there is no capture, and the command's whole JSON (``payload``).

The case's ``summary`` row counts capture times: ``samples`` the window's, ``admissible`` those at which some
attitude's approach is admissible, their fraction, min |measure| of the best approach; no best attitude index (the
attitude is here) and no robustness radius. A database made before this table existed has no capture case; reading
it finds none (:func:`captured`, :func:`capture_rows` return nothing).
"""

from __future__ import annotations

import json
import math
import sqlite3

import numpy as np

CAPTURE_SCHEMA = """
CREATE TABLE captures (
    case_id INTEGER PRIMARY KEY REFERENCES cases(id), admissible INTEGER NOT NULL, capture_time REAL,
    e1 REAL, e2 REAL, e3 REAL, n REAL, theta0_deg REAL, min_abs_measure REAL, impulse TEXT, impulse_rows TEXT,
    impulse_norm REAL, braking_duration REAL, stack_rate_deg_s REAL, reason TEXT, payload TEXT NOT NULL
);
"""
CAPTURE_COLUMNS = (
    "admissible",
    "capture_time",
    "theta0_deg",
    "min_abs_measure",
    "impulse",
    "impulse_rows",
    "impulse_norm",
    "braking_duration",
    "stack_rate_deg_s",
    "reason",
)
"""What a summary says of a capture case (``CaseSummary.capture``), as the table names it."""


def _has_table(db: sqlite3.Connection) -> bool:
    query = "SELECT COUNT(*) FROM sqlite_master WHERE type='table' AND name='captures'"
    return bool(db.execute(query).fetchone()[0])


def captured(db: sqlite3.Connection) -> set[int]:
    """The capture cases whose window is in."""
    if not _has_table(db):
        return set()
    return {int(case) for (case,) in db.execute("SELECT case_id FROM captures")}


def _attitude(attitude: dict | None) -> tuple[list, float | None]:
    """([e1, e2, e3, n], θ0 [deg] in [0, 360) or None) of the JSON's ``attitude``."""
    if not attitude:
        return [None] * 4, None
    if "quaternion" in attitude:
        return [float(x) for x in attitude["quaternion"]], None
    from ffsr_pin.model import attitude as att

    theta0 = float(attitude["theta0_deg"]) % 360.0
    return [float(x) for x in att.planar_quaternion(np.radians(theta0))], theta0


def _norm(values) -> float | None:
    return None if values is None else float(np.linalg.norm(values))


def verdict(payload: dict) -> bool:
    """A capture: some capture time works, its approach is admissible and its braking keeps the torque limit."""
    after = payload.get("after") or {}
    return (
        payload["capture_time"] is not None
        and bool(payload["approach"]["admissible"])
        and bool(after.get("within_torque_limit", True))
    )


def add_capture(db: sqlite3.Connection, case, payload: dict) -> None:
    """Insert a capture case's row and its summary (inside the caller's transaction); ``payload``: its JSON."""
    window, contact, after = payload["window"], payload.get("contact") or {}, payload.get("after") or {}
    admissible = verdict(payload)
    quaternion, theta0 = _attitude(payload["attitude"])
    measure = payload["approach"]["min_abs_measure"] if payload["capture_time"] is not None else None
    measure = float(measure) if measure is not None and math.isfinite(measure) else None
    impulse = contact.get("impulse")
    reason = None if admissible else (payload["approach"].get("stop_reason") or after.get("reason") or "no capture")
    row = (
        case.index,
        int(admissible),
        payload["capture_time"],
        *quaternion,
        theta0,
        measure,
        None if impulse is None else json.dumps(impulse),
        None if impulse is None else json.dumps(contact.get("rows")),
        _norm(impulse),
        after.get("braking_duration"),
        _norm(after.get("stack_angular_velocity_deg_s")),
        reason,
        json.dumps(payload, default=float),
    )
    count = sum(bool(r["admissible"]) for r in window)
    db.execute(f"INSERT INTO captures VALUES ({', '.join('?' * len(row))})", row)
    db.execute(
        "INSERT OR REPLACE INTO summary VALUES (?, ?, ?, ?, NULL, ?, NULL)",
        (case.index, len(window), count, count / len(window) if window else 0.0, measure),
    )
    db.execute("UPDATE cases SET status = 'done' WHERE id = ?", (case.index,))


def capture_rows(db: sqlite3.Connection) -> dict[int, dict]:
    """Each stored capture case's columns (:data:`CAPTURE_COLUMNS`, and its attitude as ``quaternion``)."""
    if not _has_table(db):
        return {}
    out = {}
    columns = ", ".join(CAPTURE_COLUMNS)
    for case_id, e1, e2, e3, n, *values in db.execute(f"SELECT case_id, e1, e2, e3, n, {columns} FROM captures"):
        row = dict(zip(CAPTURE_COLUMNS, values))
        row["admissible"] = bool(row["admissible"])
        for key in ("impulse", "impulse_rows"):
            row[key] = None if row[key] is None else json.loads(row[key])
        row["quaternion"] = None if e1 is None else [e1, e2, e3, n]
        out[int(case_id)] = row
    return out


def capture_payloads(db: sqlite3.Connection) -> dict[int, dict]:
    """``ffsr capture``'s JSON of each stored capture case."""
    if not _has_table(db):
        return {}
    return {int(c): json.loads(p) for c, p in db.execute("SELECT case_id, payload FROM captures")}
