"""What every skill of one deployment shares: the env, the skill source, the scene's work places."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from roboassist_vla.control import Pose2D
from roboassist_vla.envs.base import READY_POSE
from roboassist_vla.envs.workflow import WorkflowEnv
from roboassist_vla.planner.vocabulary import HANDOVER_SLOTS
from roboassist_vla.runtime.work_stations import return_area, slot_area
from roboassist_vla.safety.clearance import OrientedBox
from roboassist_vla.sim.exceptions import ConfigError
from roboassist_vla.sim.scene.tables import HANDOVER_TABLE, STERILE_TABLE, TableConfig


@dataclass
class SkillLimits:
    """Time limits of a skill, simulated seconds (``act_call_s``: wall seconds per policy call)."""

    navigate_s: float = 40.0
    carry_navigate_s: float = 70.0  # at the carrying speed limits
    station_s: float = 12.0
    # The step in from the staging pose, slowed by L1 near Ω_op: 8-13 s when it arrives; past the limit
    # the arm starts once the base is within the handover's accepted distance (manipulate.py).
    handover_station_s: float = 15.0
    settle_s: float = 0.5
    act_s: float = 20.0
    verify_s: float = 0.6
    stow_s: float = 4.0
    act_call_s: float = 1.0

    def __post_init__(self) -> None:
        for name, value in vars(self).items():
            if not value > 0.0:
                raise ConfigError(f"skills.limits.{name}", value, "> 0")


@dataclass
class SkillContext:
    """Shared by the skills of one run.

    Attributes:
        env: the workflow env (``arms="both"``).
        source: the manipulation skills' policy source (:mod:`roboassist_vla.runtime.skill_sources`).
        row: each object's nominal place along the sterile table's near edge (m from its middle).
        standby: the standby pose (``retreat``'s goal).
        seed: seeds each policy's episode draws (with a per-invocation counter).
        on_handover: called with the object class when a handover skill starts, as its base steps in
            toward the surgeon (the simulated surgeon turns and holds out a hand to receive it).
        carrying: the object a grasp skill left in the carry posture (navigation then walks with the
            carrying limits), until the next manipulation skill starts.
    """

    env: WorkflowEnv
    source: str
    row: dict[str, float]
    standby: Pose2D
    seed: int = 0
    limits: SkillLimits = field(default_factory=SkillLimits)
    on_handover: Callable[[str], None] | None = None
    invocations: int = 0
    carrying: str | None = None

    def tables(self) -> dict[str, TableConfig]:
        assert self.env.sample is not None, "reset the env first"
        return dict(self.env.sample.tables)

    def place_target(self, site: str, obj: str) -> tuple[str, OrientedBox]:
        """(table, target area) of a place of ``obj`` on ``site``: a handover-table slot
        (``handover_table/slot_k``), or the sterile table, where it goes back to its own spot in the
        instrument row (the planner's one-hand stow: a held object put back to free the hand)."""
        if site == STERILE_TABLE:
            return STERILE_TABLE, return_area(self.tables()[STERILE_TABLE], obj, self.row[obj])
        if site not in HANDOVER_SLOTS:
            sites = [*HANDOVER_SLOTS, STERILE_TABLE]
            raise ValueError(f"place on {site!r}: the place skill puts objects on {sites}")
        return HANDOVER_TABLE, slot_area(self.tables()[HANDOVER_TABLE], HANDOVER_SLOTS.index(site))

    def steps(self, seconds: float) -> int:
        return max(1, round(seconds / self.env.control_dt))

    def next_seed(self) -> int:
        self.invocations += 1
        return int(np.random.SeedSequence([self.seed, self.invocations]).generate_state(1)[0])


def ready_action(env: WorkflowEnv) -> np.ndarray:
    """Both arms in the ready pose, hands open, base still (the workflow env's layout)."""
    action = np.zeros(env.action_space.shape, dtype=np.float64)
    action[arm_action_index(env)] = [READY_POSE.get(joint, 0.0) for joint in env.layout.arm_joints()]
    return action


def arm_action_index(env: WorkflowEnv) -> np.ndarray:
    """Positions of the arm joint targets in the workflow env's action, in ``layout.arm_joints()``
    order (read from the layout's action names)."""
    return np.array(env.layout.action_index(env.layout.arm_joints()))
