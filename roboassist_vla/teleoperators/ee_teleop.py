"""What the end-effector teleoperators share: their config fields and the ``output`` choice.

A device is read into an :class:`~.ee_command.EECommand` (:meth:`EETeleoperator.read_command`), or
with ``palms="two"`` into a :class:`~.bimanual_command.BimanualEECommand` for both palms
(:meth:`EETeleoperator.read_bimanual_command`; the palm mode and its key:
:mod:`~.bimanual_command`). With
``output="ee"`` the teleoperator's LeRobot action is that command; with ``output="joints"`` (the
default) it is the joint targets the connected simulated robot computes for it with its IK
(:meth:`roboassist_vla.robots.sim_g1.SimG1.joint_action`): stock ``lerobot-record`` stores the
teleoperator's action under the robot's ``action_features``, so only joint targets make a dataset
whose ``action`` matches our scripted ones (see :mod:`roboassist_vla.robots.sim_g1.connected`).
"""

from __future__ import annotations

import abc
from dataclasses import dataclass
from typing import Any

from lerobot.lerobot_types import RobotAction
from lerobot.teleoperators.config import TeleoperatorConfig
from lerobot.teleoperators.teleoperator import Teleoperator
from lerobot.utils.decorators import check_if_not_connected

from roboassist_vla.teleoperators.bimanual_command import (
    PALM_MODES,
    BimanualEECommand,
    bimanual_command_features,
    check_palm_mode,
)
from roboassist_vla.teleoperators.ee_command import EECommand, ee_command_features
from roboassist_vla.teleoperators.episode_control import EpisodeSignal
from roboassist_vla.teleoperators.exceptions import TeleopConfigError

OUTPUTS = ("joints", "ee")
PALMS = ("one", "two")


@dataclass
class EETeleopConfig(TeleoperatorConfig):
    """Fields of every end-effector teleoperator (not a ``--teleop.type`` itself).

    Attributes:
        output: ``joints`` (joint targets from the connected sim robot's IK; what lerobot-record
            needs) or ``ee`` (the raw end-effector command; the robot converts it in send_action).
        robot_id: the ``--robot.id`` of the sim robot to convert for (None: the only one connected).
        linear_speed: palm speed at full deflection, m/s.
        angular_speed: palm turn rate at full deflection, rad/s.
        base_speed: base speed at full deflection, m/s.
        base_turn_speed: base turn rate at full deflection, rad/s.
        palms: ``one`` (the robot's primary palm) or ``two`` (both palms: a two-hand class; the
            action is the two-palm command, or the joint targets of both arms).
        mode: with ``palms="two"``, the palm mode each episode starts in (``both``, ``left`` or
            ``right``; the mode key cycles them, :mod:`~.bimanual_command`).
    """

    output: str = "joints"
    robot_id: str | None = None
    linear_speed: float = 0.1
    angular_speed: float = 0.6
    base_speed: float = 0.3
    base_turn_speed: float = 0.5
    palms: str = "one"
    mode: str = PALM_MODES[0]

    def __post_init__(self) -> None:
        if self.output not in OUTPUTS:
            raise TeleopConfigError("teleop.output", self.output, f"one of {list(OUTPUTS)}")
        if self.palms not in PALMS:
            raise TeleopConfigError("teleop.palms", self.palms, f"one of {list(PALMS)}")
        check_palm_mode(self.mode, "teleop.mode")
        for name in ("linear_speed", "angular_speed", "base_speed", "base_turn_speed"):
            if not getattr(self, name) >= 0.0:
                raise TeleopConfigError(f"teleop.{name}", getattr(self, name), ">= 0")


class EETeleoperator(Teleoperator, abc.ABC):
    """Base of the end-effector teleoperators: subclasses read their device in :meth:`read_command`."""

    config: EETeleopConfig

    def __init__(self, config: EETeleopConfig) -> None:
        super().__init__(config)
        self.config = config
        self.mode = config.mode  # the palm mode of palms="two"

    @abc.abstractmethod
    def read_command(self) -> EECommand:
        """The device's current command (one palm)."""

    @abc.abstractmethod
    def read_bimanual_command(self) -> BimanualEECommand:
        """The device's current command for both palms in the current palm mode (:attr:`mode`, which
        a press of the mode key seen by this read switches first)."""

    @abc.abstractmethod
    def episode_signal(self) -> EpisodeSignal | None:
        """The operator's episode-control request seen by the last :meth:`read_command`, or None
        (see :mod:`~roboassist_vla.teleoperators.episode_control`)."""

    @property
    def is_live(self) -> bool:
        """Whether a person drives the device in real time (a recording loop then runs at the
        control rate); False for scripted or injected input, which runs as fast as the sim."""
        return True

    def start_episode(self, hand_closure: float = 0.0) -> None:
        """A new episode begins with the hands at ``hand_closure`` (0 open .. 1 closed; e.g. 1 when
        the task starts with an object in a closed grasp) and in the config's palm mode: devices that
        integrate the closure start from it."""
        self.mode = self.config.mode

    @property
    def action_features(self) -> dict[str, type]:
        """The command's keys (one- or two-palm), or with ``output="joints"`` the connected robot's
        joint keys (the command's keys while no robot is connected)."""
        if self.config.output == "joints":
            robot = self._robot(required=False)
            if robot is not None:
                return robot.action_features
        return bimanual_command_features() if self.config.palms == "two" else ee_command_features()

    @property
    def feedback_features(self) -> dict[str, type]:
        return {}

    @check_if_not_connected
    def get_action(self) -> RobotAction:
        command = self.read_bimanual_command() if self.config.palms == "two" else self.read_command()
        if self.config.output == "ee":
            return command.to_action()
        robot = self._robot(required=True)
        assert robot is not None
        return robot.joint_action(command)

    def send_feedback(self, feedback: dict[str, Any]) -> None:
        """No force feedback on these devices."""

    @property
    def is_calibrated(self) -> bool:
        return True

    def calibrate(self) -> None:
        """Nothing to calibrate."""

    def configure(self) -> None:
        """Nothing to configure."""

    def _robot(self, required: bool):
        # Imported here: the robot package imports this package's command module.
        from roboassist_vla.robots.exceptions import RobotConfigError
        from roboassist_vla.robots.sim_g1.connected import connected_robot

        try:
            return connected_robot(self.config.robot_id)
        except RobotConfigError:
            if required:
                raise
            return None
