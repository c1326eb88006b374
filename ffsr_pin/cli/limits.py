"""The actuator limits a motion was judged against, as one line of a command's table (``ffsr capture``,
``ffsr reorient``): each joint's rate and torque bound and where it came from (:mod:`ffsr_pin.model.actuators`)."""

from __future__ import annotations


def describe_limits(limits: dict) -> str:
    """One line for the table, from the JSON's ``limits``: what bounded the motion's rates and torques."""

    def part(values: list, source: str, symbol: str, unit: str, flag: str) -> str:
        if source == "none":
            return f"{symbol} not bounded (no URDF limit; give {flag})"
        shown = "[" + ", ".join("∞" if x is None else f"{x:.4g}" for x in values) + "]"
        return f"{symbol} ≤ {shown} {unit} ({flag if source == 'flag' else 'the URDF <limit>'})"

    return (
        f"{part(limits['max_joint_rate'], limits['rate_source'], '|q̇|', 'rad/s', '--max-rate')}, "
        f"{part(limits['max_joint_torque'], limits['torque_source'], '|τ|', 'N m', '--max-torque')}"
    )
