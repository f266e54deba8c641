"""The two-hand place expert for a two-hand class in :class:`~roboassist_vla.envs.tasks.PlaceEnv`
(``ObjectClass.hands == 2``: carried in both hands from the start,
:mod:`roboassist_vla.envs.two_hand_start`), and :func:`place_expert`, the place expert per class.

The machinery of :class:`~roboassist_vla.data.experts.bimanual_grasp.BimanualGraspExpert` (one
Cartesian controller moving both palms, seeded timing), run backwards from its ``hold``:

1. ``lower``: both palms straight down (at the grasp's lift speed) until the object's underside is a
   few mm (seeded, :data:`DROP`) above the handover table's top; the hands keep the start's closed grasp
   (commanded from the start's joint targets: the squeeze/press lives in the arms' tracking error).
2. ``release``: the fingers open; the box's palms go down, out from under its handles
   (``below + press``); the drape's palms move apart (``pregrasp``).
3. ``withdraw``: the box's palms slide out past its handles; the drape's palms a little further apart.
4. ``retract``: both palms up (:data:`RETRACT_UP`); then ``done``.

The object is carried over the target area's centre (the start's carry point), so the script only
lowers it. Lengths in metres, times in control steps, robot (pelvis) frame.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from roboassist_vla.control.robot_frame import in_robot_frame
from roboassist_vla.data.experts.arm_script import GraspTiming
from roboassist_vla.data.experts.base import ScriptedExpert
from roboassist_vla.data.experts.bimanual_grasp import BimanualGraspExpert
from roboassist_vla.data.experts.place import PlaceExpert
from roboassist_vla.envs.two_hand_start import TwoHandHeldStart
from roboassist_vla.grasping.bimanual_styles import BIMANUAL_STYLES, SIDES, handle_axis
from roboassist_vla.sim.scene.tables import HANDOVER_TABLE

if TYPE_CHECKING:
    from roboassist_vla.envs.tasks import PlaceEnv

# m (min, max, seeded) between the object's underside and the top where the palms let go: set down, as
# PlaceExpert's grasp DROP (both classes 50/50 in the target area, released, at rest, seeds 0-49).
DROP = (0.002, 0.006)
WITHDRAW_OUT = 0.02  # m beyond the pre-grasp distance the palms withdraw along the ends' axis
RETRACT_UP = 0.08  # m the palms rise at the end


class BimanualPlaceExpert(BimanualGraspExpert):
    """Scripted two-hand place of ``env.held`` in a :class:`PlaceEnv` whose action drives both arms.

    Args:
        env: the environment the expert drives (a two-hand start, ``env.two_hand``).
        timing: speeds and durations (:class:`GraspTiming`).
    """

    phases = ("lower", "release", "withdraw", "retract")

    def __init__(self, env: PlaceEnv, timing: GraspTiming | None = None) -> None:
        super().__init__(env, style=BIMANUAL_STYLES[env.held], timing=timing)  # type: ignore[arg-type]

    def _on_reset(self) -> None:
        super()._on_reset()
        self._closure = 1.0  # the start's closed grasp
        self._drop = float(self.rng.uniform(*DROP))
        self._started = False

    def act(self, obs: dict[str, Any], info: dict[str, Any]) -> np.ndarray:
        if not self._started:  # take over the start's joint targets (keeps the squeeze/press)
            start = self.env.held_start
            if not isinstance(start, TwoHandHeldStart):
                raise ValueError("env.held_start: a two-hand start (PlaceEnv of a two-hand class)")
            self._last_arm = np.array([start.arm_targets[j] for s in SIDES for j in self._arm_joints[s]])
            self._started = True
        if self.phase == "release":
            self._closure = max(0.0, 1.0 - (self.steps_in_phase + 1) / self._close_steps)
        return super().act(obs, info)

    def _outward(self, info: dict[str, Any]) -> dict[str, np.ndarray]:
        """Side -> unit vector out along the object's ends' axis from its middle toward that palm."""
        toward_left, _ = handle_axis(in_robot_frame(self.env.data, info["object_poses"][self.env.held]))
        return {"left": toward_left, "right": -toward_left}

    def _lowering(self) -> float:
        """How far (m) the object's underside is above its release height over the table top."""
        m, d, env = self.env.model, self.env.data, self.env
        top = m.geom(env.scene.tables[HANDOVER_TABLE].top_geom).id
        body, _ = env.object_ids(env.held)
        rest = env.scene.objects[env.held].cls.rest_height
        top_z = float(d.geom_xpos[top][2] + m.geom_size[top][2])
        return float(d.xpos[body][2]) - rest - top_z - self._drop

    def _set_goal(self, info: dict[str, Any]) -> None:
        style, qpos = self.style, self._commanded_qpos()
        out = self._outward(info)
        handles = style.grip == "handles"
        self.arm.cfg.max_speed = (style.lift_speed if self.phase == "lower" else self.timing.speed) * (
            self._speed_scale
        )
        for side in SIDES:
            if self.phase == "lower":
                shift = np.array([0.0, 0.0, -self._lowering()])
            elif self.phase == "release":
                shift = (
                    np.array([0.0, 0.0, -(style.below + style.press)])
                    if handles
                    else out[side] * style.pregrasp
                )
            elif self.phase == "withdraw":
                shift = out[side] * ((style.pregrasp if handles else 0.0) + WITHDRAW_OUT)
            else:
                shift = np.array([0.0, 0.0, RETRACT_UP])
            self.arm.move_by(qpos, side, shift)  # type: ignore[arg-type]
        self._goal_set = True

    def _maybe_advance(self) -> None:
        if self.phase == "done":
            return
        if self.phase == "release" and self.steps_in_phase < self._close_steps:
            self._palm_error()  # keeps the stillness count current
            return
        super()._maybe_advance()


def place_expert(env: PlaceEnv) -> ScriptedExpert:
    """The scripted place expert for ``env.held``, bound to ``env``: :class:`BimanualPlaceExpert` for a
    two-hand class, :class:`PlaceExpert` otherwise."""
    return BimanualPlaceExpert(env) if env.two_hand else PlaceExpert(env)
