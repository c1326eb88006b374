"""``redundancy:``: how a redundant arm (more joints than task rows, dof > m) uses its self-motion.

    redundancy:
      start: max_measure        # max_measure | nearest | first: the start posture on the self-motion manifold at A
      null_space: climb         # climb | none: the null-space term of the rates along the path
      gain: 0.5                 # β [-]: the null-space joint rate is at most β times the task's (climb only)

- ``start``:
  - ``max_measure`` (default): one damped least-squares solve of p(q) = R0ᵀ r_E from the reference posture
    (``initial.q``, else a fixed one), then a climb of the singularity measure along the self-motion manifold
    (:mod:`ffsr_pin.follow.ik.redundant`);
  - ``nearest``: the solution nearest ``initial.q`` [rad] (the damped least-squares solve from it, no climb);
  - ``first``: the multi-start search of every other arm (Halton seeds), its first solution (or the one nearest
    ``initial.q``): the toolkit's behaviour before this section existed.
- ``null_space``:
  - ``climb`` (default): q̇ = S⁺ṙ + (I − S⁺S)·k∇w, the gradient projection of Nakamura as Nenchev, Umetani &
    Yoshida use it against dynamic singularities (reference [4]); ``gain`` bounds it (see
    :mod:`ffsr_pin.follow.nullspace`);
  - ``none``: the minimum-norm rates S⁺ṙ.

A square arm (dof = m: the paper's robots, a 6-joint arm on a 6-D task) has no self-motion: its start is chosen by
``initial.branch`` and its null space is empty, so the section changes nothing for it (its keys are still checked).
"""

from __future__ import annotations

from dataclasses import dataclass

from ffsr_pin.config.values import require_number, section
from ffsr_pin.errors import ConfigError
from ffsr_pin.quoting import quoted

KNOWN = {"start", "null_space", "gain"}
STARTS = ("max_measure", "nearest", "first")
NULL_SPACES = ("climb", "none")
MAX_GAIN = 10.0
"""Largest β: a null-space rate ten times the task's would dominate the motion it is meant to steer."""


@dataclass(frozen=True)
class RedundancyConfig:
    start: str = "max_measure"
    null_space: str = "climb"
    gain: float = 0.5
    """β [-]: |q̇_N| < β |S⁺ṙ| (the null-space joint rate against the task's minimum-norm joint rate)."""


def _choice(value, key: str, choices: tuple[str, ...], source: str) -> str:
    if not isinstance(value, str) or value not in choices:
        raise ConfigError(f"{source}: redundancy.{key} {quoted(value)} is unknown; choose one of {', '.join(choices)}")
    return value


def parse_redundancy(data: dict, source: str) -> RedundancyConfig:
    """The optional ``redundancy:`` section (defaults: ``max_measure``, ``climb``, β = 0.5)."""
    raw = section(data, "redundancy", source, KNOWN, required=False)
    defaults = RedundancyConfig()
    start = _choice(raw.get("start", defaults.start), "start", STARTS, source)
    null_space = _choice(raw.get("null_space", defaults.null_space), "null_space", NULL_SPACES, source)
    gain = require_number(raw.get("gain", defaults.gain), f"{source}: redundancy.gain", MAX_GAIN)
    if gain <= 0.0:
        raise ConfigError(
            f"{source}: redundancy.gain must be > 0 (a ratio of joint rates), got {gain:g}; use null_space: none for no climb"
        )
    if null_space == "none" and "gain" in raw:  # β weighs the climb; without one it would be silently unused
        raise ConfigError(f"{source}: redundancy.gain is not used with null_space: none; remove it, or use climb")
    if start == "nearest" and (data.get("initial") or {}).get("q") is None:
        raise ConfigError(
            f"{source}: redundancy.start nearest needs initial.q, the posture to start near [rad]; give it, or use max_measure"
        )
    return RedundancyConfig(start=start, null_space=null_space, gain=gain)
