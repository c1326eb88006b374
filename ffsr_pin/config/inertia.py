"""A body's rotational inertia about its CM, as a configuration gives it (a spacecraft base, a capture target).

Three forms are read: [ixx, iyy, izz] (principal axes along the body frame), [ixx, ixy, ixz, iyy, iyz, izz] (the
URDF's six entries), or a 3×3 symmetric matrix [kg m²]. A matrix that is not symmetric or not positive definite is
refused. One whose principal moments break the triangle inequality (I₁ + I₂ ≥ I₃ holds for every rigid body) warns
and is used as given, as a URDF's inertia does (:mod:`ffsr_pin.model.urdf_check`): the paper's own Table II has one.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ffsr_pin.config.values import vector
from ffsr_pin.errors import ConfigError
from ffsr_pin.model.urdf_check import warn_if_no_rigid_body
from ffsr_pin.quoting import quoted

FORMS = "[ixx, iyy, izz], [ixx, ixy, ixz, iyy, iyz, izz] or a 3×3 matrix [kg m²]"


def inertia_matrix(value: Any, where: str) -> np.ndarray:
    """The symmetric positive-definite 3×3 inertia [kg m²] that ``value`` (one of :data:`FORMS`) gives."""
    if isinstance(value, (list, tuple)) and len(value) == 3 and all(isinstance(row, (list, tuple)) for row in value):
        matrix = np.array([vector(row, f"{where}[{i}]", (3,)) for i, row in enumerate(value)])
        if not np.allclose(matrix, matrix.T, rtol=0.0, atol=1e-12 * max(1.0, np.abs(matrix).max())):
            raise ConfigError(f"{where} {matrix.tolist()} is not symmetric; give ixx ixy ixz iyy iyz izz")
    elif isinstance(value, (list, tuple)) and len(value) in (3, 6):
        entries = vector(value, where, (3, 6))
        if len(entries) == 3:
            matrix = np.diag(entries)
        else:
            ixx, ixy, ixz, iyy, iyz, izz = entries
            matrix = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    else:
        raise ConfigError(f"{where} must be {FORMS}, got {quoted(value)}")
    moments = np.linalg.eigvalsh(matrix)
    if moments.min() <= 0.0:
        raise ConfigError(
            f"{where} is not positive definite (principal moments {np.round(moments, 6).tolist()} kg m²); "
            "every principal moment of a rigid body is positive: check the signs of the entries"
        )
    warn_if_no_rigid_body(where, moments, 1e-9 * moments[2], stacklevel=3)
    return matrix
