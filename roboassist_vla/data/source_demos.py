"""Source demonstrations for augmentation: read back from a recorded dataset, replayed in the sim with
their seed (privileged state), and split into object-centric segments.

A source episode is what ``roboassist record`` saved: the seed in ``meta/roboassist_episodes.jsonl``
and the applied ``action`` per frame. Replaying the actions from ``env.reset(seed=seed)`` reproduces
the episode, so everything the recording did not store is recovered from the replay:

- the **commanded palm pose** of every step: the palm site's pose (robot frame) at the joint targets
  of the step's action (forward kinematics of the command, not the lagging measured pose, so a
  re-targeted command keeps the source's tracking lag);
- the skill's **reference frame** (robot frame) at the episode's start: the target object for grasp
  (position and yaw; the yaw is the symmetric turn of the object that the episode's grasp takes, the
  one nearest where the arm reaches: ``grasping.styles.style_for``, ``yaw_center``), the handover table's
  target area for place, the handover zone (the surgeon's receiving palm) for handover;
- the **contact event**: the first step at which the object touches what the skill is about (the
  hand for grasp, the table top for place, the surgeon's hand for handover).

Segments, in order:

- the **free-space approach**: the steps before the first step whose commanded palm is within
  ``segment_radius`` of its pose at the contact event; augmentation replaces it by a transit;
- the **object-relative** segment: from there (the pre-grasp / final approach, the contact, for grasp
  the closing hand), carried into a new scene's reference frame;
- grasp only, the **lift** (world-relative): from the step after the hand's last change of command
  (it has closed) on, the palm's motion is a displacement in the robot frame's gravity-aligned axes
  from wherever the grasp ended, not a pose in the object's frame: the held object goes straight up
  whatever the object's yaw was. (Place and handover keep their retract object-relative: it backs
  off along the release's line.)

Lengths in metres; "robot frame" is :mod:`~roboassist_vla.control.robot_frame` (the level pelvis
of the per-skill tasks).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from roboassist_vla.data.episode_log import read_episode_infos
from roboassist_vla.data.exceptions import DataError

if TYPE_CHECKING:
    import mink

    from roboassist_vla.control import ArmIK
    from roboassist_vla.envs.base import RoboAssistEnv


class SourceDatasetError(DataError):
    """The augmentation source is not usable; the message names ``augment.source_root``."""

    def __init__(self, root: Path, reason: str) -> None:
        self.root = root
        super().__init__(f"augment.source_root={str(root)!r}: {reason}")


@dataclass(frozen=True)
class SourceEpisode:
    """One saved episode: its index in the source dataset, seed, object class and applied actions
    (steps x action dim, the env's layout)."""

    index: int
    seed: int
    object: str | None
    actions: np.ndarray


@dataclass(frozen=True)
class SegmentedDemo:
    """A source episode reconstructed in the sim and split into segments.

    Attributes:
        source: the saved episode.
        frame: the skill's reference frame at the episode's start, robot frame.
        palm: commanded palm pose of every step, robot frame (one per action).
        hand: the hand servo targets of every step, rad (steps x 6), copied from the actions.
        relative_start: first step of the object-relative segment (0: no free-space approach).
        event: the contact event's step.
        world_start: first step of the world-relative segment (grasp: the lift), or None.
        variant: which of the class's grasps the source used (:func:`grasp_variant`).
    """

    source: SourceEpisode
    frame: mink.SE3
    palm: tuple[mink.SE3, ...]
    hand: np.ndarray
    relative_start: int
    event: int
    world_start: int | None = None
    variant: int = 0

    def palm_in_frame(self, step: int) -> mink.SE3:
        """The commanded palm pose of ``step`` in the reference frame."""
        return self.frame.inverse() @ self.palm[step]


# ----------------------------------------------------------------------------------------- loading
def source_records(root: Path, skill: str) -> list[dict[str, Any]]:
    """The sidecar records of the successful ``skill`` episodes of the dataset at ``root`` (the folder
    holding ``meta/``).

    Raises:
        SourceDatasetError: ``root`` is not a recorded dataset, or holds no successful ``skill``
            episode (one line naming ``augment.source_root``).
    """
    root = Path(root)
    info_path = root / "meta" / "info.json"
    if not info_path.is_file():
        raise SourceDatasetError(root, "not a dataset written by `roboassist record` (no meta/info.json)")
    try:
        total = int(json.loads(info_path.read_text()).get("total_episodes", 0))
    except (json.JSONDecodeError, ValueError, AttributeError):
        raise SourceDatasetError(root, "meta/info.json is not LeRobot dataset metadata") from None
    records = [r for r in read_episode_infos(root, total) if r.get("success")]
    skills = {r.get("extra", {}).get("skill") for r in records}
    records = [r for r in records if r.get("extra", {}).get("skill") == skill]
    if not records:
        held = ", ".join(sorted(str(s) for s in skills)) or "none"
        raise SourceDatasetError(root, f"holds no successful {skill!r} episode (skills held: {held})")
    return records


def load_source_episodes(root: Path, skill: str) -> list[SourceEpisode]:
    """The successful ``skill`` episodes of the dataset at ``root``, with their actions (raises as
    :func:`source_records`)."""
    records = source_records(root, skill)
    actions = _episode_actions(Path(root))
    return [
        SourceEpisode(int(r["episode_index"]), int(r["seed"]), r.get("object"), actions[r["episode_index"]])
        for r in records
        if r["episode_index"] in actions
    ]


def _episode_actions(root: Path) -> dict[int, np.ndarray]:
    """Episode index -> its actions (frames in order), read with stock LeRobot."""
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    try:
        dataset = LeRobotDataset("roboassist/augmentation_source", root=root)
    except Exception as err:  # a folder with a sidecar but broken LeRobot files
        raise SourceDatasetError(root, f"LeRobot cannot open it ({type(err).__name__})") from None
    table = dataset.hf_dataset.with_format("numpy")
    episode, frame = np.asarray(table["episode_index"]), np.asarray(table["frame_index"])
    action = np.stack(table["action"]).astype(np.float32)
    order = np.lexsort((frame, episode))
    episode, action = episode[order], action[order]
    return {int(e): action[episode == e] for e in np.unique(episode)}


# ------------------------------------------------------------------------------------------ frames
def _yaw_frame(position: np.ndarray, yaw: float) -> mink.SE3:
    """A gravity-aligned frame: ``position`` (m) and a turn of ``yaw`` (rad) about z."""
    import mink

    return mink.SE3.from_rotation_and_translation(mink.SO3.from_z_radians(yaw), np.asarray(position, float))


def reference_frame(env: RoboAssistEnv, skill: str) -> mink.SE3:
    """The skill's reference frame in the robot frame, from the env's privileged state now
    (see the module docstring). Every frame is gravity-aligned (a yaw about z)."""
    from roboassist_vla.control.robot_frame import robot_frame_pose
    from roboassist_vla.grasping.styles import GRASP_STYLES, grasp_frame_yaw, style_for
    from roboassist_vla.sim.scene.tables import HANDOVER_TABLE

    m, d = env.model, env.data
    robot = robot_frame_pose(d)
    if skill == "grasp":
        obj = _target_in_robot_frame(env)
        style = style_for(GRASP_STYLES[env.target], obj)  # the grasp the expert uses for this object turn
        yaw = 0.0  # a class grasped the same way at every yaw (a bottle): the robot's heading
        if style.follow_yaw:  # the symmetric turn the grasp frame takes (nearest where the arm reaches)
            yaw = grasp_frame_yaw(style, obj) - style.palm_yaw
        return _yaw_frame(obj.translation(), yaw)  # already in the robot frame
    if skill == "place":
        area = env.target_area()
        top = m.geom(env.scene.tables[HANDOVER_TABLE].top_geom).id
        world = _yaw_frame(np.r_[area.center[:2], d.geom_xpos[top][2] + m.geom_size[top][2]], area.yaw)
    elif skill == "handover":
        world = _yaw_frame(np.asarray(env.zone.center), env.zone.yaw)
    else:
        raise ValueError(f"skill={skill!r}: no reference frame")
    return robot.inverse() @ world


def _target_in_robot_frame(env: RoboAssistEnv) -> mink.SE3:
    """The grasp target's pose in the robot frame now (privileged state)."""
    from roboassist_vla.control.robot_frame import in_robot_frame

    body, _ = env.object_ids(env.target)
    return in_robot_frame(env.data, np.r_[env.data.xpos[body], env.data.xquat[body]])


def grasp_variant(env: RoboAssistEnv, skill: str) -> int:
    """Which of the target class's grasps the grasp expert uses in the scene now: 0 for its
    ``GRASP_STYLES`` entry, 1 for that entry's ``alternate`` (syringe and instrument: the lateral pinch
    at the object turns the claw can't reach), and so on; 0 for place and handover. A demo re-targets
    only to a scene of its own variant: the other grasp's palm turns are out of the arm's reach."""
    from roboassist_vla.grasping.styles import GRASP_STYLES, style_for

    if skill != "grasp":
        return 0
    style = GRASP_STYLES[env.target]
    chosen, variant = style_for(style, _target_in_robot_frame(env)), 0
    while style is not chosen and style.alternate is not None:
        style, variant = style.alternate, variant + 1
    return variant


def contact_event(env: RoboAssistEnv, skill: str) -> bool:
    """Whether the skill's contact event holds now (privileged contact state)."""
    from roboassist_vla.sim.scene.contacts import touching
    from roboassist_vla.sim.scene.tables import HANDOVER_TABLE

    if skill == "grasp":
        _, geoms = env.object_ids(env.target)
        return touching(env.data, geoms, env.hand_geoms())
    _, geoms = env.object_ids(env.held)
    if skill == "place":
        top = env.model.geom(env.scene.tables[HANDOVER_TABLE].top_geom).id
        return touching(env.data, geoms, np.array([top]))
    return touching(env.data, geoms, env.surgeon_hand_geoms["right"])


def commanded_palm(env: RoboAssistEnv, ik: ArmIK, arm_targets: np.ndarray) -> mink.SE3:
    """The primary palm's pose (robot frame) with the arm at ``arm_targets`` (rad, layout order)."""
    qpos = env.data.qpos.copy()
    qpos[arm_qpos_addresses(env)] = arm_targets
    return ik.palm_pose(qpos, env.layout.primary_side)


def arm_qpos_addresses(env: RoboAssistEnv) -> np.ndarray:
    """``qpos`` addresses of the primary arm's 7 joints, in the action's order."""
    m = env.model
    return np.array([m.jnt_qposadr[m.joint(j).id] for j in env.layout.arm_joints()])


# ------------------------------------------------------------------------------------ segmentation
class UnusableSourceError(DataError):
    """A source episode's replay does not reproduce what it needs (its contact event)."""


def segment_demo(
    env: RoboAssistEnv, ik: ArmIK, skill: str, source: SourceEpisode, segment_radius: float
) -> SegmentedDemo:
    """Replay ``source`` in ``env`` (a state-only env of the source's task) and segment it.

    Raises:
        UnusableSourceError: the replay never reaches the contact event.
    """
    if len(env.layout.sides) != 1:
        raise ValueError("augmentation drives one arm: the per-skill tasks' layout")
    env.reset(seed=source.seed)
    frame, variant = reference_frame(env, skill), grasp_variant(env, skill)
    palm, event = [], None
    for step, action in enumerate(source.actions):
        palm.append(commanded_palm(env, ik, action[:7]))
        env.step(action)
        if event is None and contact_event(env, skill):
            event = step
    if event is None:
        raise UnusableSourceError(f"source episode {source.index} (seed {source.seed}): no contact event")
    at_event = palm[event].translation()
    far = [k for k in range(event + 1) if np.linalg.norm(palm[k].translation() - at_event) > segment_radius]
    start = far[-1] + 1 if far else 0
    hand = source.actions[:, 7:13].copy()
    world = lift_start(hand, event) if skill == "grasp" else None
    return SegmentedDemo(source, frame, tuple(palm), hand, start, event, world, variant)


def lift_start(hand: np.ndarray, event: int) -> int | None:
    """The first step, after the contact ``event``, from which the hand commands (steps x 6) no longer
    change (the grasp has closed; what follows moves the held object), or None when that is the last
    step."""
    changed = np.flatnonzero(np.any(np.diff(hand, axis=0) != 0.0, axis=1))  # k: hand[k + 1] != hand[k]
    start = max(event + 1, int(changed[-1]) + 1 if changed.size else 0)
    return start if start < len(hand) - 1 else None
