"""The whole-workflow environment: the deployment world.

The whole operating room with the surgeon running a procedure of ``procedures.yaml`` (the same file
the planner reads); the robot starts at the sterile table and must walk between the tables.

Base, two modes (``base``):

- ``"walking"`` (default; deployment and evaluation): a free-floating G1 balanced and walked by the
  RL locomotion policy through the :class:`~roboassist_vla.control.WholeBodyController`; the
  action's base velocity is the controller's nominal command and passes its ``regulate`` hook
  (where L1's α(d) plugs in). Physics at 2 ms; the 50 Hz policy ticks run inside each control
  period (1 or 2 ticks per 30 fps step, ``time`` is the simulation's clock). A fall ends the episode
  (``terminated``, ``info["fell"]``).
- ``"kinematic"``: the pelvis is a mocap body moved along the commanded velocity each control step,
  legs held: no balance, no policy, walks through tables. For fast tests and data collection only.

Action: the per-skill layout (arm joint targets, hand servo targets; :mod:`roboassist_vla.envs.layout`)
followed by the base velocity (vx, vy m/s in the base frame, wz rad/s). ``observation.state`` ends
with the base pose (x, y m, yaw rad).

Success (:func:`~roboassist_vla.envs.predicates.workflow_check`): every assistance need of the
procedure delivered in its mode (handover: in the surgeon's hand inside the handover zone and
released; place: at rest on the handover table and released) in the required order, with no
unplanned delivery. ``info["deliveries"]`` lists them as they happen.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import replace
from pathlib import Path
from typing import Any, Literal, get_args

import mujoco
import numpy as np
import yaml

from roboassist_vla.control import (
    FixedBaseController,
    RobotFell,
    VelocityCommand,
    VelocityRegulator,
    WholeBodyCommand,
    WholeBodyConfig,
    WholeBodyController,
)
from roboassist_vla.control.joint_pd import PDGains
from roboassist_vla.control.whole_body_controller import pass_through
from roboassist_vla.envs.base import RoboAssistEnv
from roboassist_vla.envs.predicates import (
    Delivery,
    PlaceCheck,
    WorkflowCheck,
    handover_check,
    omega_violation,
    place_check,
    workflow_check,
)
from roboassist_vla.sim.exceptions import ConfigError
from roboassist_vla.sim.scene.operating_room import OperatingRoomConfig, Station, set_base_pose, table_station
from roboassist_vla.sim.scene.randomization import EpisodeSample, SpawnRegion
from roboassist_vla.sim.scene.regions import OrientedBox
from roboassist_vla.sim.scene.surgeon import SurgeonScript, workflow_script, working_script
from roboassist_vla.sim.scene.tables import HANDOVER_TABLE, STERILE_TABLE

PROCEDURES_YAML = Path(__file__).resolve().parents[1] / "planner" / "workflows" / "procedures.yaml"
WorkflowBase = Literal["walking", "kinematic"]
WALKING_TIMESTEP = 0.002  # s: the locomotion policy's 20 ms tick is 10 physics steps
WALKING_STATION_GAP_M = 0.35  # pelvis to table edge of the walking robot's stations


def load_procedures(path: Path = PROCEDURES_YAML) -> dict[str, dict]:
    """Procedures of the workflow YAML by id; empty when the file is absent."""
    if not path.exists():
        return {}
    with path.open() as f:
        doc = yaml.safe_load(f)
    return {p["id"]: p for p in doc.get("procedures", [])}


def procedure_needs(procedure: dict) -> tuple[tuple[str, str], ...]:
    """(object, mode) of every assistance need of ``procedure``, in the required delivery order."""
    return tuple(
        (n["object"], n.get("mode", "handover")) for s in procedure["stages"] for n in s.get("needs", [])
    )


class WorkflowEnv(RoboAssistEnv):
    """The deployment world: whole scene, surgeon running ``procedure``, walking (or kinematic) base.

    Args:
        procedure: a procedure id of ``procedures.yaml`` (default: the first).
        base: ``"walking"`` or ``"kinematic"`` (see the module docstring).
        regulate: the walking controller's ``v_cmd = regulate(v_nom, state)`` hook (L1).
        on_table: the object classes spawned (default: all; the rest stay parked).
        spawn: spawn regions of chosen classes (e.g. the deployment's instrument row along the sterile
            table's near edge); the others are placed at random on the sterile table.
        **kwargs: :class:`~roboassist_vla.envs.base.RoboAssistEnv`'s arguments.
    """

    task = "workflow"
    base_command = True

    def __init__(
        self,
        procedure: str | None = None,
        base: WorkflowBase = "walking",
        regulate: VelocityRegulator = pass_through,
        on_table: tuple[str, ...] | None = None,
        spawn: Mapping[str, SpawnRegion] | None = None,
        **kwargs: Any,
    ) -> None:
        self.procedures = load_procedures()
        if procedure is not None and procedure not in self.procedures:
            raise ConfigError("env.procedure", procedure, f"one of {list(self.procedures)}")
        if base not in get_args(WorkflowBase):
            raise ConfigError("env.base", base, f"one of {list(get_args(WorkflowBase))}")
        self.procedure = procedure or next(iter(self.procedures), None)
        self.base = base
        self._regulate = regulate
        self.on_table = on_table
        self.spawn = dict(spawn or {})
        given = kwargs.pop("scene", None)
        walking = base == "walking"
        scene = given or OperatingRoomConfig()
        scene = replace(scene, robot=replace(scene.robot, floating_base=walking))
        if walking and given is None:
            scene = replace(scene, timestep=WALKING_TIMESTEP)
        super().__init__(scene=scene, **kwargs)
        self.task_description = f"Assist the surgeon through the {self.procedure or 'procedure'}."
        self.needs = procedure_needs(self.procedures[self.procedure]) if self.procedure else ()
        self.deliveries: list[Delivery] = []
        self.fell = False
        self._pending_steps = 0
        self._violated = False
        self._staged_at_start: set[str] = set()
        self._held_steps: dict[str, int] = {}  # per object: steps in the surgeon's hand so far
        self._both_hands = np.concatenate([self.hand_geoms("left"), self.hand_geoms("right")])
        self._base_velocity = (0.0, 0.0, 0.0)  # the kinematic base's commanded (vx, vy, wz)
        # Walking base: what runs each 50 Hz tick (default: the controller itself; a runtime puts its
        # safety supervision here, which then calls the controller).
        self.body_step: Callable[[mujoco.MjData, WholeBodyCommand], object] | None = None

    # --------------------------------------------------------------------------- robot and base
    def _make_controller(self) -> FixedBaseController | WholeBodyController:
        if self.base == "kinematic":
            return super()._make_controller()
        # The arms track with the per-skill tasks' gains, on which the experts were made.
        cfg = WholeBodyConfig(upper_body_gains=PDGains())
        return WholeBodyController(self.model, self.scene.robot, cfg, regulate=self._regulate)

    def _place_robot(self, station: Station) -> None:
        if not isinstance(self.controller, WholeBodyController):
            super()._place_robot(station)
            return
        m, d = self.model, self.data
        self.controller.reset(d)  # standing on the floor at rest (resets ``data``)
        adr = m.jnt_qposadr[m.body("pelvis").jntadr[0]]
        d.qpos[adr : adr + 2] = (station.x, station.y)
        d.qpos[adr + 3 : adr + 7] = (math.cos(station.yaw / 2), 0.0, 0.0, math.sin(station.yaw / 2))
        mujoco.mj_forward(m, d)
        self._pending_steps = 0
        self.fell = False

    def base_pose(self) -> np.ndarray:
        """(x m, y m, yaw rad) of the pelvis."""
        if isinstance(self.controller, WholeBodyController):
            state = self.controller.base_state(self.data)
            return np.array([state.x, state.y, state.yaw])
        return super().base_pose()

    def _station(self, sample: EpisodeSample) -> Station:
        gap = self.scene.config.station_distance
        if self.base == "walking":
            # Standing with its arms down, the G1's fingertips reach over a table edge closer than
            # this and hit the top (measured at 0.2 m: pushed 0.9 m back within 1 s).
            gap = max(gap, WALKING_STATION_GAP_M)
        return table_station(self.scene.tables[STERILE_TABLE].config, gap)

    def _spawn_regions(self) -> dict[str, SpawnRegion]:
        return self.spawn

    def _sample(self, rng: np.random.Generator) -> EpisodeSample:
        return self.scene.sample(rng, on_table=self.on_table, regions=self.spawn or None)

    def set_surgeon_script(self, script: SurgeonScript) -> None:
        """Replace the surgeon's animation from now on (times on the env clock): a runtime whose
        simulated surgeon reacts to the robot (turns to receive when it arrives) drives it here."""
        self._script = script

    def _surgeon_script(self, sample: EpisodeSample, rng: np.random.Generator) -> SurgeonScript:
        if self.procedure is None:
            return working_script(base=sample.surgeon_working)
        return workflow_script(
            self.procedures[self.procedure], rng, self.scene.config.surgeon.handover_turn,
            base=sample.surgeon_working,
        )  # fmt: skip

    # ------------------------------------------------------------------------------------ step
    def _apply_action(self, action: np.ndarray) -> None:
        vx, vy, wz = (float(v) for v in action[-3:])
        command = self.command(action[:-3])
        if isinstance(self.controller, WholeBodyController):
            self._command = replace(command, base_velocity=VelocityCommand(vx, vy, wz))
            return
        self._command = command
        self._base_velocity = (vx, vy, wz)

    def _simulate(self, n_steps: int) -> None:
        if not isinstance(self.controller, WholeBodyController):
            self._simulate_kinematic(n_steps)
            return
        # Whole 50 Hz policy ticks only; the remainder carries over to the next control period.
        decimation = self.controller.policy.decimation
        self._pending_steps += n_steps
        while self._pending_steps >= decimation and not self.fell:
            try:
                if self.body_step is None:
                    self.controller.step(self.data, self._command)
                else:
                    self.body_step(self.data, self._command)
            except RobotFell:
                self.fell = True
            self._pending_steps -= decimation
        self.time = float(self.data.time)

    def _simulate_kinematic(self, n_steps: int) -> None:
        """Move the mocap pelvis along the commanded velocity a physics step at a time: moved once per
        control period, a held object is jolted by the hand's 1-2 cm jump and drops."""
        vx, vy, wz = self._base_velocity
        dt = self.model.opt.timestep
        for _ in range(n_steps):
            if vx or vy or wz:
                x, y, yaw = self.base_pose()
                c, s = math.cos(yaw), math.sin(yaw)
                self.station = Station(x + dt * (c * vx - s * vy), y + dt * (s * vx + c * vy), yaw + dt * wz)
                set_base_pose(self.model, self.data, self.station)
            self.controller.step(self.data, self._command, 1)
        self.time += n_steps * dt

    def step(self, action: np.ndarray):
        if self.fell:
            raise ConfigError(
                "env.step", "after a fall", "reset() first: the episode ended with the robot down"
            )
        obs, reward, terminated, truncated, info = super().step(action)
        info["fell"] = self.fell
        return obs, reward, terminated or self.fell, truncated, info

    def _state(self) -> np.ndarray:
        return np.concatenate([super()._state(), self.base_pose()]).astype(np.float32)

    # ---------------------------------------------------------------------------- success
    def _after_reset(self, sample: EpisodeSample) -> None:
        self._base_velocity = (0.0, 0.0, 0.0)
        self.deliveries = []
        self._violated = False
        self._held_steps = {}
        super()._after_reset(sample)
        # An object that starts staged on the handover table was not delivered there by the robot.
        self._staged_at_start = {n for n in self.scene.objects if self._delivered_mode(n) == "place"}

    def _after_step(self) -> None:
        self._violated |= omega_violation(self.omega, self.zone, self.data.xpos[self._robot_bodies])
        done = {d.object for d in self.deliveries} | self._staged_at_start
        for name in self.on_table or self.scene.objects:  # a parked object is never delivered
            if name in done:
                continue
            mode = self._delivered_mode(name)
            if mode is not None:
                self.deliveries.append(Delivery(name, mode, self.time))

    def _delivered_mode(self, name: str) -> str | None:
        body, geoms = self.object_ids(name)
        hands, surgeon_hand, surgeon = self._both_hands, self.surgeon_hand_geoms["right"], self.surgeon_geoms
        # Ω_op history does not decide a delivery here: the workflow reports it separately.
        held = self._held_steps.get(name, 0)
        check = handover_check(self.data, body, geoms, hands, surgeon_hand, surgeon, self.zone, False, held)
        self._held_steps[name] = check.held_steps
        if check.success:
            return "handover"
        assert self.sample is not None
        if self.place_check(name, HANDOVER_TABLE, self.sample.tables[HANDOVER_TABLE].footprint()).success:
            return "place"
        return None

    def place_check(self, name: str, table: str, area: OrientedBox) -> PlaceCheck:
        """The object of class ``name`` rests on ``table``'s top inside ``area`` (world frame), touched
        by neither robot hand (:func:`~roboassist_vla.envs.predicates.place_check`)."""
        body, geoms = self.object_ids(name)
        top = self.model.geom(self.scene.tables[table].top_geom).id
        return place_check(self.model, self.data, body, geoms, self._both_hands, top, area)

    def _check(self) -> WorkflowCheck | None:
        if not self.needs:
            return None
        return workflow_check(self.needs, self.deliveries)

    def _info(self) -> dict[str, Any]:
        info = super()._info()
        info["deliveries"] = [(d.object, d.mode, d.time) for d in self.deliveries]
        info["omega_violation"] = self._violated
        return info
