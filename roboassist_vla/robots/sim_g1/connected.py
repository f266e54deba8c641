"""The simulated G1 robots connected in this process, by id.

Stock ``lerobot-record`` stores the teleoperator's action (after an identity processor) under the
robot's ``action_features``; it never records what ``send_action`` returns. For a dataset of joint
targets from an end-effector device, the teleoperator must therefore emit joint targets, which needs
the robot's kinematics and measured state. A simulated robot lives in the same process as the
teleoperator, so it registers itself here at ``connect`` and the end-effector teleoperators look it
up (``--teleop.robot_id``) to run the robot's own IK processor.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from roboassist_vla.robots.exceptions import RobotConfigError

if TYPE_CHECKING:
    from roboassist_vla.robots.sim_g1.sim_g1 import SimG1

_CONNECTED: list[SimG1] = []


def register(robot: SimG1) -> None:
    if robot not in _CONNECTED:
        _CONNECTED.append(robot)


def unregister(robot: SimG1) -> None:
    if robot in _CONNECTED:
        _CONNECTED.remove(robot)


def connected_robot(robot_id: str | None = None) -> SimG1:
    """The connected robot whose ``id`` is ``robot_id``; with None, the only connected robot.

    Raises:
        RobotConfigError: not exactly one robot matches.
    """
    matches = [r for r in _CONNECTED if robot_id is None or r.id == robot_id]
    if len(matches) != 1:
        ids = [r.id for r in _CONNECTED]
        raise RobotConfigError("teleop.robot_id", robot_id, f"the id of one connected sim robot {ids}")
    return matches[0]
