"""Dynamics of the free-floating system along a planned motion: joint torques (paper eq 3) and their replay.

- :mod:`.state`: the sampled free-floating state (``Trajectory``), the gravity-free model, the base motion that
  momentum conservation and the path fix, and the constrained accelerations;
- :mod:`.trajectory`: eqs (8)–(9) integrated in time under the path's time law, on a time grid;
- :mod:`.inverse`: eq (3) by RNEA and by its reduced form H q̈ + c_h, and the momentum checks;
- :mod:`.forward`: the forward-dynamics (``pin.aba``) replay under the interpolated torques;
- :mod:`.torques`: ``ffsr torques``: the path followed, its torques, the checks and the replay together.
"""

import importlib
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # the names as mypy and the API reference read them
    from ffsr_pin.dynamics.forward import REPLAY_EVALUATIONS, ReplayResult, path_distance, replay
    from ffsr_pin.dynamics.inverse import inverse_dynamics, momentum_checks, reduced_dynamics, reduced_torques
    from ffsr_pin.dynamics.state import (
        DEFAULT_SAMPLES,
        TIME_INTEGRATION,
        Trajectory,
        body_momentum_sums,
        constrained_acceleration,
        ee_position,
        space_model,
    )
    from ffsr_pin.dynamics.torques import TorqueResult, check_no_singularity, joint_torques, write_trajectory_csv
    from ffsr_pin.dynamics.trajectory import plan_trajectory, rate_derivative, rates_in_time, time_span, time_span_times

_EXPORTS = {
    **dict.fromkeys(["REPLAY_EVALUATIONS", "ReplayResult", "path_distance", "replay"], "forward"),
    **dict.fromkeys(["inverse_dynamics", "momentum_checks", "reduced_dynamics", "reduced_torques"], "inverse"),
    **dict.fromkeys(
        [
            "DEFAULT_SAMPLES",
            "TIME_INTEGRATION",
            "Trajectory",
            "body_momentum_sums",
            "constrained_acceleration",
            "ee_position",
            "space_model",
        ],
        "state",
    ),
    **dict.fromkeys(["TorqueResult", "check_no_singularity", "joint_torques", "write_trajectory_csv"], "torques"),
    **dict.fromkeys(
        ["plan_trajectory", "rate_derivative", "rates_in_time", "time_span", "time_span_times"], "trajectory"
    ),
}
"""Each name of the package and the module that defines it, imported on first use (PEP 562): a manoeuvre that
needs the sampled state and RNEA does not load the replay's scipy.interpolate or the torques' command."""


def __getattr__(name: str):
    if name in _EXPORTS:
        return getattr(importlib.import_module(f"ffsr_pin.dynamics.{_EXPORTS[name]}"), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted({*globals(), *_EXPORTS})


__all__ = [
    "DEFAULT_SAMPLES",
    "REPLAY_EVALUATIONS",
    "TIME_INTEGRATION",
    "ReplayResult",
    "TorqueResult",
    "Trajectory",
    "body_momentum_sums",
    "check_no_singularity",
    "constrained_acceleration",
    "ee_position",
    "inverse_dynamics",
    "joint_torques",
    "momentum_checks",
    "path_distance",
    "plan_trajectory",
    "rate_derivative",
    "rates_in_time",
    "reduced_dynamics",
    "reduced_torques",
    "replay",
    "space_model",
    "time_span",
    "time_span_times",
    "write_trajectory_csv",
]
