"""The robot of a configuration whose ``base:`` and ``arm:`` sections mount an arm on a spacecraft base.

:mod:`ffsr_pin.model.mount` composes the arm and the base from their specifications; these builders take the whole
:class:`~ffsr_pin.config.Config` and hand it its sections, its folder and its name for messages.
"""

from __future__ import annotations

from ffsr_pin.config import Config
from ffsr_pin.errors import ConfigError
from ffsr_pin.model.mount import ArmSpec, BaseSpec, compose_urdf, mounted_robot
from ffsr_pin.model.robot import FreeFloatingRobot


def mount_sections(config: Config) -> tuple[BaseSpec, ArmSpec]:
    """The ``base:`` and ``arm:`` sections, as :func:`ffsr_pin.config.robot.parse_mount` validated them."""
    if config.base is None or config.arm is None:
        raise ConfigError(f"{config.source}: an arm mounted on a base needs both base: and arm: sections")
    return config.base, config.arm


def composed_text(config: Config) -> tuple[str, list[str]]:
    """The composed URDF text of a configuration with ``base:`` and ``arm:``, and the package folders of its meshes."""
    base, arm = mount_sections(config)
    text, package_dirs, _ = compose_urdf(base, arm, config.folder, config.source)
    return text, package_dirs


def robot_from_config(config: Config, load_visuals: bool = False) -> FreeFloatingRobot:
    """The free-floating robot of a configuration with ``base:`` and ``arm:`` sections."""
    base, arm = mount_sections(config)
    return mounted_robot(base, arm, config.folder, config.source, config.robot.planar, load_visuals)
