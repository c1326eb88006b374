"""The checks every section uses: sane ranges, numbers, vectors, integers and sections of known keys.

Each error names the file and the key (``source: section.key``) and says what would be accepted.
"""

from __future__ import annotations

import math
import numbers
from typing import Any

from ffsr_pin.errors import ConfigError
from ffsr_pin.quoting import quoted, shortened

# Sane ranges: a value outside is a typo or garbage, and would overflow the quintic law or the integrator.
MAX_MAGNITUDE = 1e12
"""Largest |value| of any number in a configuration."""
MAX_COORDINATE = 1e3
"""Largest |coordinate| of a path point [m]."""
DURATION_RANGE = (1e-3, 1e9)
"""Shortest and longest path duration [s]."""
MAX_MOMENTUM = 1e9
"""Largest |h_CM| component [N m s]."""
MAX_ANGLE = 1e3
"""Largest |angle| of a roll-pitch-yaw or a joint angle [rad]."""


def require_number(value: Any, where: str, magnitude: float = MAX_MAGNITUDE, unit: str = "") -> float:
    """A finite number (not a bool) of at most ``magnitude`` in size, or a ConfigError naming ``where``.

    YAML 1.1 (PyYAML) reads ``1e-3`` or ``1.0e3`` (an exponent without a sign) as a string; such strings are
    accepted as the numbers they spell.
    """
    # echoed as written, not as parsed (1e400: inf): a string, or a YAML float that kept its text
    typed = shortened(value) if isinstance(value, str) else getattr(value, "written", None)
    if isinstance(value, str):
        try:
            value = float(value)
        except ValueError:
            raise ConfigError(f"{where} must be a number, got {quoted(value)}") from None
    if not is_real(value):
        raise ConfigError(f"{where} must be a number, got {quoted(value)}")
    if isinstance(value, numbers.Integral) and abs(int(value)) > magnitude:
        raise ConfigError(f"{where} is {quoted(int(value))}; it must lie within ±{magnitude:g}{unit}")
    value = float(value)
    if not math.isfinite(value):
        raise ConfigError(f"{where} is {typed or value}; it must be a finite number")
    if abs(value) > magnitude:
        raise ConfigError(f"{where} is {typed or format(value, 'g')}; it must lie within ±{magnitude:g}{unit}")
    return value


def is_real(value: Any) -> bool:
    """A real number (Python's or numpy's: ``np.int64(90)``, ``np.float32(0.5)``), not a bool (``np.bool_`` is no
    ``numbers.Real``)."""
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def vector(
    value: Any, where: str, sizes: tuple[int, ...], magnitude: float = MAX_MAGNITUDE, unit: str = ""
) -> list[float]:
    if not isinstance(value, (list, tuple)):
        raise ConfigError(f"{where} must be a list of {' or '.join(map(str, sizes))} numbers, got {quoted(value)}")
    if len(value) not in sizes:
        raise ConfigError(f"{where} must have {' or '.join(map(str, sizes))} entries, got {len(value)}")
    return [require_number(v, f"{where}[{i}]", magnitude, unit) for i, v in enumerate(value)]


def section(data: dict, key: str, source: str, known: set[str], required: bool = True) -> dict:
    """The mapping ``data[key]`` ({} when absent and not ``required``); a ConfigError on any key not in ``known``."""
    value = data.get(key)
    if value is None:
        if required:
            raise ConfigError(f"{source}: missing section '{key}:'")
        return {}
    if not isinstance(value, dict):
        raise ConfigError(f"{source}: '{key}' must be a mapping of keys, got {quoted(value)}")
    check_keys(value, known, source, key)
    return value


def check_keys(mapping: dict, known: set[str], where: str, key: str | None = None) -> None:
    """A ConfigError naming the first key of ``mapping`` (sorted as text) that is not in ``known``, and the known keys;
    ``where`` is the file (or the entry) and ``key`` the section's dotted name, if any (``base.mount``)."""
    unknown = sorted(set(mapping) - known, key=str)
    if not unknown:
        return
    name, keys = shortened(str(unknown[0])), ", ".join(sorted(known))
    if key is None:
        raise ConfigError(f"{where}: unknown key {name}; known keys: {keys}")
    raise ConfigError(f"{where}: unknown key {key}.{name}; known keys of '{key}': {keys}")


def positive_int(section: dict, key: str, default: int, where: str, minimum: int = 1) -> int:
    value = section.get(key, default)
    if not (is_real(value) and isinstance(value, numbers.Integral)) or value < minimum:
        kind = "a positive integer" if minimum == 1 else f"an integer ≥ {minimum}"
        raise ConfigError(f"{where} must be {kind}, got {quoted(value)}")
    return int(value)
