"""Intervals of initial base angles θ0 [deg] at A, as the planar planners report them.

An interval is ``[from, to]`` in degrees in [0, 360), running counter-clockwise from ``from`` to ``to``; one with
from > to wraps through 0°, and ``[0, 360]`` is every θ0. The planners find the *edges* where the class of θ0
(admissible or not) changes, classify one θ0 between each pair of neighbouring edges, and merge the result here;
the band under pointing limits (:mod:`ffsr_pin.planners.pointing`) is the intersection of such sets.
"""

from __future__ import annotations


def same_angle(a: float, b: float, tol: float = 1e-6) -> bool:
    """Whether two angles [deg] are one, modulo 360°, within ``tol`` [deg]."""
    return abs((a - b + 180.0) % 360.0 - 180.0) < tol


def merge_intervals(edges: list[float], classes: list[bool]) -> tuple[list[list[float]], list[list[float]]]:
    """Intervals [edges[i], edges[i+1]] (cyclic) of class classes[i], merged where neighbours agree."""
    if len(edges) <= 1 or len(set(classes)) == 1:
        whole = [[0.0, 360.0]]
        return ([], whole) if classes[0] else (whole, [])
    n = len(edges)
    first = next(i for i in range(n) if classes[i] != classes[i - 1])  # an interval that starts a run
    inadmissible, admissible = [], []
    i = first
    while True:
        j = i
        while classes[(j + 1) % n] == classes[i] and (j + 1) % n != first:
            j = (j + 1) % n
        interval = [round(edges[i], 9), round(edges[(j + 1) % n], 9)]
        (admissible if classes[i] else inadmissible).append(interval)
        i = (j + 1) % n
        if i == first:
            break
    return inadmissible, admissible


def _segments(intervals: list[list[float]]) -> list[tuple[float, float]]:
    """[from, to] counter-clockwise intervals [deg] as non-wrapping segments of [0, 360]."""
    out = []
    for a, b in intervals:
        if [a, b] == [0.0, 360.0]:
            out.append((0.0, 360.0))
        elif a <= b:
            out.append((a, b))
        else:
            out += [(a, 360.0), (0.0, b)]
    return out


def _intervals(segments: list[tuple[float, float]]) -> list[list[float]]:
    """Non-wrapping segments back to counter-clockwise intervals, joined through 0° where they meet there."""
    segments = sorted((a, b) for a, b in segments if b - a > 1e-12)
    merged: list[list[float]] = []
    for a, b in segments:
        if merged and a <= merged[-1][1] + 1e-12:
            merged[-1][1] = max(merged[-1][1], b)
        else:
            merged.append([a, b])
    if merged == [[0.0, 360.0]]:
        return merged
    if len(merged) > 1 and merged[0][0] == 0.0 and merged[-1][1] == 360.0:
        first = merged.pop(0)
        merged[-1][1] = first[1]
    return [[round(a, 9), round(b % 360.0 if b != 360.0 or a != 0.0 else b, 9)] for a, b in merged]


def intersect(a: list[list[float]], b: list[list[float]]) -> list[list[float]]:
    """θ0 in both sets of counter-clockwise intervals [deg] (``[0, 360]``: every θ0)."""
    out = []
    for a0, a1 in _segments(a):
        for b0, b1 in _segments(b):
            lo, hi = max(a0, b0), min(a1, b1)
            if hi > lo:
                out.append((lo, hi))
    return _intervals(out)


def complement(a: list[list[float]]) -> list[list[float]]:
    """θ0 not in the set of counter-clockwise intervals [deg]."""
    segments = sorted(_segments(a))
    out, start = [], 0.0
    for lo, hi in segments:
        if lo > start:
            out.append((start, lo))
        start = max(start, hi)
    if start < 360.0:
        out.append((start, 360.0))
    return _intervals(out)


def union(a: list[list[float]]) -> list[list[float]]:
    """The same set of counter-clockwise intervals [deg], with the intervals that overlap or meet joined."""
    return _intervals(_segments(a))
