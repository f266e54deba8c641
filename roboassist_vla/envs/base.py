"""The common gymnasium environment of the operating room; each task subclasses it.

One :class:`RoboAssistEnv` owns one compiled scene (built once, in the constructor), a MuJoCo
``MjData``, the body controller that turns commands into ``data.ctrl`` (the control layer's
:class:`~roboassist_vla.control.FixedBaseController` for these fixed-base scenes; the workflow env's
walking base uses the :class:`~roboassist_vla.control.WholeBodyController`), the surgeon and
(lazily) an offscreen renderer.
``reset(seed)`` re-randomizes the compiled model in place from the seed (no recompilation, see
:mod:`roboassist_vla.sim.scene.randomization`), so the same seed gives the same episode bit for bit.

Timing: one ``step`` is one control period of ``1 / fps`` s (30 fps by default, the paper's camera
rate), made of ``round(1 / (fps * timestep))`` physics steps. The surgeon's pose is updated once
per control period.

Action (units and order: :mod:`roboassist_vla.envs.layout`): arm joint position targets (rad),
tracked by a numpy PD on the stock torque motors (:mod:`roboassist_vla.control.joint_pd`), and hand
actuator position targets (rad) for the Inspire hands' own servos. Joints outside the action (legs,
waist, the other arm) hold the ready pose. An action of the wrong size or with a non-finite entry is
refused (``ConfigError``); out-of-range values are clipped to the action space.

Observation (LeRobot's gym convention, as in its MuJoCo benchmarks): ``{"pixels": {camera: uint8
(H, W, 3)}, "agent_pos": float32 (state_dim,)}``; lerobot's ``preprocess_observation`` turns them
into ``observation.images.<camera>`` and ``observation.state``. ``obs_type="state"`` drops the
images (no rendering). Camera keys: ``global`` (the ZED 2i), ``head`` and ``wrist`` (the primary
arm's wrist camera); ``left_wrist`` / ``right_wrist`` name a side explicitly.

``info`` carries privileged state for evaluation: ``is_success``, the task's check record,
``object_poses`` (class -> 7-vector), ``surgeon_contact_force`` (N), ``d_t`` (m, Ω_op clearance of
the robot's base) and ``d_min`` (m, of any robot body), ``surgeon_phase`` and ``time`` (s).
"""

from __future__ import annotations

import math
from dataclasses import asdict
from typing import Any, ClassVar

import gymnasium as gym
import mujoco
import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding

from roboassist_vla.control import FixedBaseController, JointPD, WholeBodyCommand, WholeBodyController
from roboassist_vla.envs.layout import (
    ActionLayout,
    ArmSelection,
    hand_actuator_names,
    hand_driven_joint_names,
)
from roboassist_vla.sim.cameras import GLOBAL_CAMERA, camera_for_key
from roboassist_vla.sim.exceptions import ConfigError
from roboassist_vla.sim.rendering import CameraRenderer, RenderConfig
from roboassist_vla.sim.robot import G1_BODY_JOINTS
from roboassist_vla.sim.scene.operating_room import (
    OperatingRoomConfig,
    Station,
    build_operating_room,
    set_base_pose,
)
from roboassist_vla.sim.scene.randomization import EpisodeSample, SpawnRegion
from roboassist_vla.sim.scene.regions import signed_distances
from roboassist_vla.sim.scene.scene_validity import SceneCheck
from roboassist_vla.sim.scene.surgeon import Surgeon, SurgeonScript, working_script
from roboassist_vla.sim.scene.tables import OPERATING_TABLE

OBS_TYPES = ("pixels_agent_pos", "state")
CAMERA_KEYS = ("global", "head", "wrist", "left_wrist", "right_wrist")
DEFAULT_CAMERAS = ("global", "head", "wrist")

# Arms raised and bent, hands open above table height and clear of any object on a table in front.
READY_POSE: dict[str, float] = {
    **{f"{s}_shoulder_pitch_joint": 0.3 for s in ("left", "right")},
    **{f"{s}_elbow_joint": -0.8 for s in ("left", "right")},
}


class RoboAssistEnv(gym.Env):
    """Base class; subclasses set :attr:`task`, choose the station, the surgeon's script, what is on
    the tables, and implement :meth:`_check` (the success predicate).

    Args:
        obs_type: ``"pixels_agent_pos"`` (images + state) or ``"state"``.
        cameras: camera keys for ``pixels`` (see the module docstring).
        observation_width, observation_height: training resolution, pixels.
        visualization_width, visualization_height: size of :meth:`render` (global camera), pixels.
        render_mode: only ``"rgb_array"``.
        arms: which arm(s) and hand(s) the action drives.
        fps: control rate, Hz.
        scene: the operating room's config (default: the paper's layout, randomized).
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["rgb_array"], "render_fps": 30}
    task: ClassVar[str] = "base"
    task_description: str = ""
    base_command: ClassVar[bool] = False

    def __init__(
        self,
        obs_type: str = "pixels_agent_pos",
        cameras: tuple[str, ...] | list[str] | str = DEFAULT_CAMERAS,
        observation_width: int = 96,
        observation_height: int = 96,
        visualization_width: int = 320,
        visualization_height: int = 240,
        render_mode: str | None = "rgb_array",
        arms: ArmSelection = "right",
        fps: int = 30,
        scene: OperatingRoomConfig | None = None,
    ) -> None:
        super().__init__()
        if obs_type not in OBS_TYPES:
            raise ConfigError("env.obs_type", obs_type, f"one of {list(OBS_TYPES)}")
        if render_mode not in (None, "rgb_array"):
            raise ConfigError("env.render_mode", render_mode, "'rgb_array' or None")
        if isinstance(cameras, str):
            cameras = tuple(c.strip() for c in cameras.split(",") if c.strip())
        for cam in cameras:
            if cam not in CAMERA_KEYS:
                raise ConfigError("env.cameras", cam, f"one of {list(CAMERA_KEYS)}")
        if not 1 <= fps <= 500:
            raise ConfigError("env.fps", fps, "a control rate in [1, 500] Hz")
        self.obs_type = obs_type
        self.cameras = tuple(cameras)
        self.render_mode = render_mode
        self.layout = ActionLayout(arms, base=self.base_command)
        self.obs_render = RenderConfig(observation_width, observation_height)
        self.vis_render = RenderConfig(visualization_width, visualization_height)
        self.metadata = {**self.metadata, "render_fps": fps}

        self.model, self.scene = build_operating_room(scene or OperatingRoomConfig())
        self.data = mujoco.MjData(self.model)
        self.n_substeps = max(1, round(1.0 / (fps * self.model.opt.timestep)))
        self.control_dt = self.n_substeps * self.model.opt.timestep
        self.controller = self._make_controller()
        self.surgeon = Surgeon(self.model, self.scene.surgeon, self.scene.config.surgeon,
                               self.scene.tables[OPERATING_TABLE].config)  # fmt: skip
        self._script: SurgeonScript = working_script()
        self._command = WholeBodyCommand()
        self._index_robot()
        self._renderer: CameraRenderer | None = None
        self._vis_renderer: CameraRenderer | None = None
        self.time = 0.0
        self.sample: EpisodeSample | None = None

        self.action_space = self._make_action_space()
        state = spaces.Box(-np.inf, np.inf, shape=(self.layout.state_dim,), dtype=np.float32)
        obs: dict[str, spaces.Space] = {"agent_pos": state}
        if obs_type == "pixels_agent_pos":
            shape = (observation_height, observation_width, 3)
            obs["pixels"] = spaces.Dict(
                {c: spaces.Box(0, 255, shape=shape, dtype=np.uint8) for c in self.cameras}
            )
        self.observation_space = spaces.Dict(obs)

    @property
    def pd(self) -> JointPD:
        """The fixed-base controller's joint PD (its targets), for tasks that pose the robot at reset."""
        assert isinstance(self.controller, FixedBaseController), "a walking base has no fixed-base PD"
        return self.controller.pd

    # ----------------------------------------------------------------------------------------- setup
    def _index_robot(self) -> None:
        m, layout, robot = self.model, self.layout, self.scene.robot
        for side, hand in (("left", robot.left_hand), ("right", robot.right_hand)):
            if hand.actuators != hand_actuator_names(side):  # the layout's names must be the builder's
                raise ConfigError("robot.hand", self.scene.config.robot.hand, "'inspire' (6-actuator hands)")
        self._hand_act = np.array([m.actuator(a).id for a in layout.hand_actuators()])
        self._hand_names = tuple(layout.hand_actuators())
        state_joints = [j for j in layout.state_names() if not j.startswith("base_")]
        self._state_qpos = np.array([m.jnt_qposadr[m.joint(j).id] for j in state_joints])
        self._robot_bodies = np.array([m.body(b).id for b in self.scene.robot_bodies])
        self._robot_geoms = np.array([m.geom(g).id for g in self.scene.robot_geoms])
        self._object_ids = {
            name: (m.body(obj.body).id, np.array([m.geom(g).id for g in obj.geoms]))
            for name, obj in self.scene.objects.items()
        }  # name lookups cost ~µs each: the success predicates run every step
        surgeon = self.scene.surgeon
        self.surgeon_geoms = np.array([m.geom(g).id for g in surgeon.geoms])
        self.surgeon_hand_geoms = {
            s: np.array([m.geom(g).id for g in gs]) for s, gs in surgeon.hand_geoms.items()
        }
        self._hand_geoms = {
            side: np.array([m.geom(g).id for g in hand.geoms])
            for side, hand in (("left", robot.left_hand), ("right", robot.right_hand))
        }
        self._ready = {j: READY_POSE.get(j, 0.0) for j in G1_BODY_JOINTS}

    def _make_action_space(self) -> spaces.Box:
        """Bounds: the arm joints' ranges (rad), the hand servos' control ranges (rad) and, with a base
        command, +-0.5 m/s forward, +-0.3 m/s sideways, +-0.8 rad/s turning."""
        m = self.model
        arm_range = np.array([m.jnt_range[m.joint(j).id] for j in self.layout.arm_joints()])
        hand_range = m.actuator_ctrlrange[self._hand_act]
        # Per side: that arm's 7 joints, then that hand's 6 actuators (the layout's order).
        per_side = [np.vstack([arm_range[7 * i : 7 * i + 7], hand_range[6 * i : 6 * i + 6]])
                    for i in range(len(self.layout.sides))]  # fmt: skip
        if self.base_command:
            per_side.append(np.array([[-0.5, 0.5], [-0.3, 0.3], [-0.8, 0.8]]))
        bounds = np.vstack(per_side).astype(np.float32)
        return spaces.Box(bounds[:, 0], bounds[:, 1], dtype=np.float32)

    # ------------------------------------------------------------------------------- task interface
    def _spawn_regions(self) -> dict[str, SpawnRegion]:
        """The objects pinned to a spawn region (the grasp targets), on the nominal tables."""
        return {}

    def _sample(self, rng: np.random.Generator) -> EpisodeSample:
        return self.scene.sample(rng, regions=self._spawn_regions() or None)

    def _station(self, sample: EpisodeSample) -> Station:
        raise NotImplementedError

    def _surgeon_script(self, sample: EpisodeSample, rng: np.random.Generator) -> SurgeonScript:
        del rng
        return working_script(base=sample.surgeon_working)

    def _make_controller(self) -> FixedBaseController | WholeBodyController:
        """The body controller, the one writer of ``data.ctrl`` (fixed base for the per-skill tasks)."""
        return FixedBaseController(self.model, self.scene.robot, self.n_substeps)

    def _place_robot(self, station: Station) -> None:
        """Put the robot at ``station`` in its start pose, at rest (``data`` was just reset)."""
        set_base_pose(self.model, self.data, station)
        assert isinstance(self.controller, FixedBaseController)
        self.controller.hold(self.data, self._ready)

    def _after_reset(self, sample: EpisodeSample) -> None:
        """Task-specific initial state (e.g. an object in the hand), after the scene is in place."""

    def _check(self) -> Any:
        """The task's check record (a dataclass with ``success``), or None (no success predicate)."""
        return None

    def _after_step(self) -> None:
        """Per-control-step bookkeeping (e.g. Ω_op history)."""

    def sample_scene(self, seed: int) -> EpisodeSample:
        """The episode ``reset(seed=seed)`` draws, without touching the simulation (for benchmarks of
        the scene sampler: no model write, no physics)."""
        rng, _ = seeding.np_random(seed)
        return self._sample(rng)

    def check_scene(self, sample: EpisodeSample, min_gap: float | None = None) -> SceneCheck:
        """Whether ``sample`` (this env's draw) leaves its grasp targets graspable, and why not
        (:meth:`~roboassist_vla.sim.scene.operating_room.SceneInfo.check`)."""
        return self.scene.check(sample, self._spawn_regions(), min_gap)

    # ----------------------------------------------------------------------------------- gym API
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        rng = self.np_random
        sample = self._sample(rng)
        self.sample = sample
        self.scene.apply(self.model, sample)
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        self.time = 0.0
        height = self.scene.config.surgeon.height_offset + sample.surgeon_height
        self.surgeon.set_placement(sample.tables[OPERATING_TABLE], height)
        self._script = self._surgeon_script(sample, rng)
        self.station = self._station(sample)
        self._place_robot(self.station)
        self._command = WholeBodyCommand()  # hold the start pose until the first action
        self.surgeon.apply(d, self._script.pose_at(0.0))
        mujoco.mj_forward(m, d)
        self.omega = self.surgeon.protected_region()
        self.zone = self.surgeon.handover_zone()
        self._after_reset(sample)
        return self._observation(), self._info()

    def step(self, action: np.ndarray):
        action = np.clip(self._checked_action(action), self.action_space.low, self.action_space.high)
        self._apply_action(action)
        self.surgeon.apply(self.data, self._script.pose_at(self.time + self.control_dt))
        self._simulate(self.n_substeps)
        self._after_step()
        info = self._info()
        success = bool(info["is_success"])
        return self._observation(), float(success), success, False, info

    def _checked_action(self, action: object) -> np.ndarray:
        """``action`` as a flat float64 vector of the layout's size, or ConfigError naming what is wrong.

        Checked before anything else touches it: a clip would broadcast a one-element action over the
        whole space, and a NaN target would reach the PD loop and blow up the physics.
        """
        names = self.layout.action_names()
        try:
            flat = np.asarray(action, dtype=np.float64).reshape(-1)
        except (TypeError, ValueError):
            raise ConfigError("action", action, f"{len(names)} numbers ({self.layout.arms} arms)") from None
        if flat.size != len(names):
            raise ConfigError(
                "action.shape", np.shape(action), f"{len(names)} values ({names[0]} .. {names[-1]})"
            )
        bad = np.flatnonzero(~np.isfinite(flat))
        if bad.size:
            raise ConfigError(f"action[{bad[0]}] ({names[bad[0]]})", float(flat[bad[0]]), "a finite number")
        return flat

    def _apply_action(self, action: np.ndarray) -> None:
        self._command = self.command(action)

    def command(self, action: np.ndarray) -> WholeBodyCommand:
        """The body controller's command for an action of this env's layout (no base velocity)."""
        arm_targets, hand_targets = [], []
        for i in range(len(self.layout.sides)):
            chunk = action[13 * i : 13 * (i + 1)]
            arm_targets.append(chunk[:7])
            hand_targets.append(chunk[7:])
        arms, hands = np.concatenate(arm_targets), np.concatenate(hand_targets)
        return WholeBodyCommand(
            joint_targets=dict(zip(self.layout.arm_joints(), arms.tolist(), strict=True)),
            hand_targets=dict(zip(self._hand_names, hands.tolist(), strict=True)),
        )

    def _simulate(self, n_steps: int) -> None:
        """``n_steps`` physics steps under the last command (the body controller writes ``data.ctrl``)."""
        self.controller.step(self.data, self._command, n_steps)
        self.time += n_steps * self.model.opt.timestep

    # ------------------------------------------------------------------------------ observations
    def _state(self) -> np.ndarray:
        return self.data.qpos[self._state_qpos].astype(np.float32)

    def _observation(self) -> dict[str, Any]:
        obs: dict[str, Any] = {"agent_pos": self._state()}
        if self.obs_type == "pixels_agent_pos":
            if self._renderer is None:
                self._renderer = CameraRenderer(self.model, self.obs_render)
            obs["pixels"] = {
                c: self._renderer.rgb(self.data, camera_for_key(c, self.layout.primary_side))
                for c in self.cameras
            }
        return obs

    def render(self) -> np.ndarray:
        """The global camera at the visualization size (what lerobot-eval writes to its videos)."""
        if self._vis_renderer is None:
            self._vis_renderer = CameraRenderer(self.model, self.vis_render)
        return self._vis_renderer.rgb(self.data, GLOBAL_CAMERA)

    def _info(self) -> dict[str, Any]:
        d = self.data
        check = self._check()
        points = d.xpos[self._robot_bodies]
        pelvis = d.body("pelvis").xpos
        info: dict[str, Any] = {
            "is_success": bool(check.success) if check is not None else False,
            "object_poses": {
                n: d.qpos[self.model.jnt_qposadr[self.model.joint(o.joint).id] :][:7].copy()
                for n, o in self.scene.objects.items()
            },
            "surgeon_contact_force": self.surgeon.contact_force(d, self._robot_geoms),
            "d_t": float(self.omega.clearance(pelvis[:2])),
            "d_min": float(np.min(signed_distances(self.omega, points))),
            "surgeon_phase": self._script.phase_at(self.time),
            "time": self.time,
            "task": self.task,
        }
        if check is not None:
            info["check"] = asdict(check)
        return info

    # ----------------------------------------------------------------------------------- helpers
    def base_pose(self) -> np.ndarray:
        """(x m, y m, yaw rad) of the pelvis."""
        mocap = self.model.body_mocapid[self.model.body("pelvis").id]
        w, _, _, z = self.data.mocap_quat[mocap]
        return np.array([*self.data.mocap_pos[mocap][:2], 2.0 * math.atan2(z, w)])

    def hand_geoms(self, side: str | None = None) -> np.ndarray:
        return self._hand_geoms[side or self.layout.primary_side]

    def object_ids(self, name: str) -> tuple[int, np.ndarray]:
        """(body id, geom ids) of the object of class ``name``."""
        return self._object_ids[name]

    def hand_driven_qpos(self, side: str) -> np.ndarray:
        m = self.model
        return np.array([m.jnt_qposadr[m.joint(j).id] for j in hand_driven_joint_names(side)])

    def close(self) -> None:
        for r in (self._renderer, self._vis_renderer):
            if r is not None:
                r.close()
        self._renderer = self._vis_renderer = None
