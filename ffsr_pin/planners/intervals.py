"""Intervals of initial base angles θ0 [deg] at A, as the planar planners report them.

An interval is ``[from, to]`` in degrees in [0, 360), running counter-clockwise from ``from`` to ``to``; one with
from > to wraps through 0°, and ``[0, 360]`` is every θ0. The planners find the *edges* where the class of θ0
(admissible or not) changes, classify one θ0 between each pair of neighbouring edges, and merge the result here.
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
