"""LeRobot config of the simulated G1: ``--robot.type=roboassist_sim_g1``."""

from __future__ import annotations

from dataclasses import dataclass

from lerobot.robots.config import RobotConfig

from roboassist_vla.control.hand_control import PRESETS
from roboassist_vla.envs.base import CAMERA_KEYS
from roboassist_vla.envs.layout import ActionLayout
from roboassist_vla.envs.registration import TASKS, task_arms
from roboassist_vla.robots.exceptions import RobotConfigError

ROBOT_TYPE = "roboassist_sim_g1"
WORKFLOW_BASES = ("kinematic", "walking")


@RobotConfig.register_subclass(ROBOT_TYPE)
@dataclass
class SimG1Config(RobotConfig):
    """One of our MuJoCo tasks (:mod:`roboassist_vla.envs.tasks`) as a LeRobot robot.

    Attributes:
        task: a task of :data:`roboassist_vla.envs.registration.TASKS` (``grasp_<class>``, ``place``,
            ``handover``, ``workflow``; only ``workflow`` has a moving base).
        seed: the scene's seed, applied at ``connect`` (same seed: same scene).
        camera_names: comma-separated camera keys (``global``, ``head``, ``wrist``, ...); empty for a
            state-only robot (no rendering). Not ``cameras``: LeRobot's RobotConfig reads that name
            as a dict of camera configs.
        width, height: camera resolution, pixels.
        arms: ``right``, ``left`` or ``both`` (the joints of the action and the state); unset: the
            task's own (both for ``grasp_aluminum_box``).
        fps: simulation control rate, Hz: one ``send_action`` advances the physics by ``1 / fps`` s.
        max_linear_speed, max_angular_speed: end-effector commands are clipped to these, m/s and rad/s.
        max_lead: the palm goal may run at most this far ahead of the measured palm, m (a blocked
            hand does not wind up a goal deep inside the table).
        hand_preset: the shape ``hand.closure = 1`` closes to (``power_grasp`` or ``pinch``).
        workflow_base: the ``workflow`` task's base: ``kinematic`` (the pelvis follows the base
            velocity command exactly: fast, for data collection) or ``walking`` (the RL locomotion
            policy balances and walks the free-floating G1).
        viewer: open MuJoCo's passive viewer at ``connect`` (needs a display; ignored headless).
    """

    task: str = "grasp_bottle"
    seed: int = 0
    camera_names: str = "global,head,wrist"
    width: int = 96
    height: int = 96
    arms: str | None = None
    fps: int = 30
    max_linear_speed: float = 0.3
    max_angular_speed: float = 1.5
    max_lead: float = 0.05
    hand_preset: str = "power_grasp"
    workflow_base: str = "kinematic"
    viewer: bool = False

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.task not in TASKS:
            raise RobotConfigError("robot.task", self.task, f"one of {list(TASKS)}")
        for cam in self.camera_keys:
            if cam not in CAMERA_KEYS:
                raise RobotConfigError("robot.camera_names", cam, f"one of {list(CAMERA_KEYS)}")
        if self.arms is None:
            self.arms = task_arms(self.task)
        if self.arms not in ("right", "left", "both"):
            raise RobotConfigError("robot.arms", self.arms, "'right', 'left' or 'both'")
        for name in ("width", "height"):
            if not 1 <= getattr(self, name) <= 4096:
                raise RobotConfigError(f"robot.{name}", getattr(self, name), "pixels in [1, 4096]")
        if not 1 <= self.fps <= 500:
            raise RobotConfigError("robot.fps", self.fps, "a control rate in [1, 500] Hz")
        for name in ("max_linear_speed", "max_angular_speed", "max_lead"):
            if not getattr(self, name) > 0.0:
                raise RobotConfigError(f"robot.{name}", getattr(self, name), "> 0")
        if self.hand_preset not in PRESETS or self.hand_preset == "open":
            raise RobotConfigError("robot.hand_preset", self.hand_preset, "'power_grasp' or 'pinch'")
        if self.workflow_base not in WORKFLOW_BASES:
            bases = list(WORKFLOW_BASES)
            raise RobotConfigError("robot.workflow_base", self.workflow_base, f"one of {bases}")

    @property
    def camera_keys(self) -> tuple[str, ...]:
        return tuple(c.strip() for c in self.camera_names.split(",") if c.strip())

    @property
    def layout(self) -> ActionLayout:
        """The action/state layout of this task (the workflow adds the base command and pose)."""
        return ActionLayout(self.arms, base=self.task == "workflow")  # type: ignore[arg-type]
