"""The workflow world seen the way a per-skill expert sees its own env.

The scripted experts (:mod:`roboassist_vla.data.experts`) are written against the fixed-base skill
envs (:class:`~roboassist_vla.envs.tasks.GraspEnv`, ``PlaceEnv``, ``HandoverEnv``): they read the
target's class (``target`` / ``held``), the arms their action drives (``layout``), the model and
data (IK, privileged object poses in the robot frame), the surgeon's handover zone and the place
target area. :class:`ExpertView` exposes exactly these from a running
:class:`~roboassist_vla.envs.workflow.WorkflowEnv`, so an unchanged expert drives the arm of the
robot standing at a table station in the deployment world. The robot frame is read from ``data``
each step, so a walking base that sways on the spot is followed; the expert's action is in the
per-skill layout (:mod:`roboassist_vla.envs.layout`), which :meth:`ExpertView.full_action` widens
to the workflow env's layout (the other arm held, base velocity zero).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from roboassist_vla.control.hand_control import N_HAND_ACTUATORS, HandController
from roboassist_vla.envs.layout import ActionLayout, ArmSelection
from roboassist_vla.envs.workflow import WorkflowEnv
from roboassist_vla.safety.clearance import OrientedBox
from roboassist_vla.sim.scene.objects import object_class


@dataclass(frozen=True)
class HeldState:
    """What a release expert asks of the start: ``kind`` ``"grasp"`` (a closed grasp holds it) and
    ``hand_fractions``, the hand's 6 closure fractions it is held with (``None``: the class's
    primary grasp style's closed hand, as in the per-skill envs)."""

    kind: str = "grasp"
    hand_fractions: tuple[float, ...] | None = None


class ExpertView:
    """One skill invocation's view of ``env`` for an expert on object class ``obj``.

    Args:
        env: the workflow env (its ``layout`` must drive both arms: ``arms="both"``).
        obj: the object class the skill is about.
        target_area: where a place puts the object (world frame); ``None`` for other skills.
    """

    def __init__(self, env: WorkflowEnv, obj: str, target_area: OrientedBox | None = None) -> None:
        if env.layout.arms != "both":
            raise ValueError(f"env.arms={env.layout.arms!r}: the deployment env drives both arms")
        self.env = env
        self.target = self.held = obj
        self.two_hand = object_class(obj, "skill.object").hands == 2
        arms: ArmSelection = "both" if self.two_hand else "right"
        self.layout = ActionLayout(arms)
        self.arms = arms
        self.held_start = HeldState()
        self._area = target_area
        # Where this view's action (and state) entries sit in the env's, by name.
        self._action_index = env.layout.action_index(self.layout.motor_names())
        self._state_index = env.layout.state_index(self.layout.state_names())

    # What the experts read, passed through from the env.
    @property
    def model(self):
        return self.env.model

    @property
    def data(self):
        return self.env.data

    @property
    def scene(self):
        return self.env.scene

    @property
    def control_dt(self) -> float:
        return self.env.control_dt

    @property
    def zone(self):
        return self.env.zone

    @property
    def surgeon(self):
        return self.env.surgeon

    @property
    def sample(self):
        return self.env.sample

    def object_ids(self, name: str) -> tuple[int, np.ndarray]:
        return self.env.object_ids(name)

    def hand_geoms(self, side: str | None = None) -> np.ndarray:
        return self.env.hand_geoms(side or self.layout.primary_side)

    def target_area(self) -> OrientedBox:
        if self._area is None:
            raise ValueError(f"no target area: the {self.target} skill is not a place")
        return self._area

    # ------------------------------------------------------------------------------ actions
    def full_action(self, action: np.ndarray, hold: np.ndarray) -> np.ndarray:
        """The workflow env's action for an expert ``action`` (this view's layout): the other arm and
        hand keep ``hold`` (a full action, whose base velocity part is ignored), base velocity zero."""
        out = np.array(hold, dtype=np.float64, copy=True)
        out[self._action_index] = np.asarray(action, dtype=np.float64).reshape(-1)
        out[-3:] = 0.0
        return out

    def hold_hand(self, hold: np.ndarray) -> None:
        """The object is held by the primary hand's targets in ``hold`` (a full action): a release
        expert keeps that hand shape until it opens (the deployment's grasp skill may have used the
        class's alternate style, e.g. the instrument's lateral pinch; the primary style's closed
        hand then flung the instrument out at the handover's first steps)."""
        if self.two_hand:
            return
        action = np.asarray(hold, dtype=np.float64)[self._action_index]
        hands = HandController(self.env.model, self.env.scene.robot)
        fractions = hands.fractions_of(self.layout.primary_side, action[-N_HAND_ACTUATORS:])
        self.held_start = HeldState(hand_fractions=tuple(float(f) for f in fractions))

    def observation(self, obs: dict[str, Any]) -> dict[str, Any]:
        """The env's observation in this view's layout (``agent_pos``: its sides' joints; images as is)."""
        state = np.asarray(obs["agent_pos"])
        return {**obs, "agent_pos": state[self._state_index]}
