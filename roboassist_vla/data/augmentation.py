"""MimicGen-style augmentation: new demonstrations from a few source ones, re-targeted to new object poses.

For a new seed (a new randomised scene: object pose, table pose, surgeon), one segmented source demo
(:mod:`roboassist_vla.data.source_demos`) becomes a new episode:

1. its object-relative segment's commanded palm poses are carried into the new scene's reference frame,
   ``T_new = T_ref_new · T_ref_src⁻¹ · T_palm_src`` (robot frame); a world-relative segment (grasp: the
   lift) continues from the last carried pose with the source's own displacements in the robot frame's
   axes (``p_new,k = p_new,s + (p_src,k − p_src,s)``, ``R_new,k = R_src,k R_src,s⁻¹ R_new,s`` from its
   first step s);
2. a **transit** from the palm's start pose to the first carried pose replaces the source's free-space
   approach: straight line and geodesic rotation, smooth-step timed, at least as long as the source's
   approach and slow enough for ``transit_speed`` / ``transit_angular_speed``; the hand commands over
   it are the source approach's, resampled in time;
3. the hand servo targets of the object-relative segment are copied from the source step by step;
4. every palm pose becomes arm joint targets by :class:`~roboassist_vla.control.ArmIK`, each solve
   seeded with the previous step's targets (so the plan is a function of the seed alone), and the
   actions run in the sim; after the plan the source's last palm motion goes on for ``settle_steps``
   steps (a source recording stops at its first success, often mid-retract).

The episode stops at the env's own success predicate; a plan that ends without it is a failed
generation. Same source dataset, same config, same seed ⇒ same generated episode. Lengths in metres,
angles in radians, times in control steps.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from roboassist_vla.data.source_demos import (
    SegmentedDemo,
    SourceDatasetError,
    UnusableSourceError,
    arm_qpos_addresses,
    grasp_variant,
    load_source_episodes,
    reference_frame,
    segment_demo,
)
from roboassist_vla.sim.exceptions import ConfigError

if TYPE_CHECKING:
    import mink

    from roboassist_vla.envs.base import RoboAssistEnv


@dataclass
class AugmentConfig:
    """Flags of ``roboassist record --source=augmented`` (``--augment.<name>``)."""

    # the source dataset recorded by `roboassist record`: its folder (the one holding meta/) or the
    # collection root holding it (<root>/roboassist/<skill dataset>)
    source_root: Path | None = None
    # generated episodes per source episode (default: --episodes in all), round-robin over the sources
    per_source: int | None = None
    # m: the object-relative segment starts where the commanded palm comes this close to its pose at
    # the contact event (grasp: hand touches the object; place: object on the table; handover: on the
    # surgeon's hand)
    segment_radius: float = 0.12
    # speed limits of the transit's commanded palm, m/s and rad/s
    transit_speed: float = 0.2
    transit_angular_speed: float = 1.0
    # control steps the source's last palm motion (e.g. a retract) is carried on after the plan, for the
    # hand to clear a released object and the object to come to rest
    settle_steps: int = 20


def validate_augment(cfg: AugmentConfig, prefix: str = "augment.") -> None:
    """Raise :class:`ConfigError` naming the first bad field."""
    if cfg.source_root is None:
        raise ConfigError(f"{prefix}source_root", None, "the source dataset's folder (source=augmented)")
    if cfg.per_source is not None and cfg.per_source < 1:
        raise ConfigError(f"{prefix}per_source", cfg.per_source, "a positive number of episodes, or null")
    for name in ("segment_radius", "transit_speed", "transit_angular_speed"):
        if not getattr(cfg, name) > 0.0:
            raise ConfigError(f"{prefix}{name}", getattr(cfg, name), "a positive number")
    if cfg.settle_steps < 0:
        raise ConfigError(f"{prefix}settle_steps", cfg.settle_steps, "a non-negative number of steps")


def smoothstep(u: float) -> float:
    """0 -> 1 with zero slope at both ends (peak speed 1.5x the mean)."""
    return u * u * (3.0 - 2.0 * u)


def transit(start: mink.SE3, end: mink.SE3, steps: int) -> list[mink.SE3]:
    """``steps`` poses from just after ``start`` to ``end``: straight line, geodesic rotation."""
    import mink

    turn = (start.rotation().inverse() @ end.rotation()).log()
    p0, p1 = start.translation(), end.translation()
    poses = []
    for k in range(1, steps + 1):
        s = smoothstep(k / steps)
        rotation = start.rotation() @ mink.SO3.exp(turn * s)
        poses.append(mink.SE3.from_rotation_and_translation(rotation, p0 + (p1 - p0) * s))
    return poses


def carried_poses(demo: SegmentedDemo, carry: mink.SE3) -> list[mink.SE3]:
    """The commanded palm poses of ``demo`` from its object-relative segment on, in the new scene:
    carried by ``carry`` (new reference frame · source reference frame⁻¹), the world-relative segment
    displaced from its carried first pose (see the module docstring)."""
    import mink

    end = len(demo.palm) if demo.world_start is None else demo.world_start + 1
    poses = [carry @ demo.palm[k] for k in range(demo.relative_start, end)]
    if demo.world_start is None:
        return poses
    anchor_src, anchor_new = demo.palm[demo.world_start], poses[-1]
    for k in range(demo.world_start + 1, len(demo.palm)):
        src = demo.palm[k]
        rotation = src.rotation() @ anchor_src.rotation().inverse() @ anchor_new.rotation()
        position = anchor_new.translation() + (src.translation() - anchor_src.translation())
        poses.append(mink.SE3.from_rotation_and_translation(rotation, position))
    return poses


def demos_of_variant(demos: list[SegmentedDemo], variant: int) -> list[SegmentedDemo]:
    """The demos of grasp ``variant``, in order; all of them when none is of it."""
    return [demo for demo in demos if demo.variant == variant] or list(demos)


@dataclass(frozen=True)
class GeneratedEpisode:
    """One generated demonstration: LeRobot frames, whether the env's predicate held, and bookkeeping."""

    frames: list[dict[str, np.ndarray]]
    success: bool
    source: SegmentedDemo
    transit_steps: int
    unreachable_steps: int  # IK solves whose residual exceeded the tolerance


class DemoAugmenter:
    """Generates re-targeted episodes of ``skill`` in ``env`` from the demos of a source dataset.

    Args:
        env: the environment the new episodes run (and are recorded) in.
        skill: grasp | place | handover.
        source_root: the source dataset's folder.
        cfg: augmentation settings.
        analysis_env: a state-only env of the same task to replay the sources in (default: ``env``).

    Raises:
        SourceDatasetError: the source is missing, not a dataset, of another skill or object, or no
            episode of it replays to its contact event.
    """

    def __init__(
        self,
        env: RoboAssistEnv,
        skill: str,
        source_root: Path,
        cfg: AugmentConfig,
        analysis_env: RoboAssistEnv | None = None,
    ) -> None:
        from roboassist_vla.control import ArmIK, ArmIKConfig
        from roboassist_vla.data.collection import episode_object

        self.env, self.skill, self.cfg = env, skill, cfg
        self.ik = ArmIK(env.model, env.scene.robot, ArmIKConfig(max_iterations=15, position_tolerance=0.02),
                        mocap_source=env.data)  # fmt: skip
        self._arm_qpos = arm_qpos_addresses(env)
        episodes = load_source_episodes(source_root, skill)
        obj = episode_object(env)
        others = sorted({str(e.object) for e in episodes if e.object != obj})
        episodes = [e for e in episodes if e.object == obj]
        if not episodes:
            raise SourceDatasetError(Path(source_root), f"holds no {obj!r} episode (objects: {others})")
        replay = analysis_env or env
        replay_ik = ArmIK(replay.model, replay.scene.robot, mocap_source=replay.data)
        self.demos: list[SegmentedDemo] = []
        self.unusable = 0
        for episode in episodes:
            try:
                self.demos.append(segment_demo(replay, replay_ik, skill, episode, cfg.segment_radius))
            except UnusableSourceError:
                self.unusable += 1
        if not self.demos:
            raise SourceDatasetError(Path(source_root), "no episode replays to its contact event")

    def demo_for(self, index: int) -> SegmentedDemo:
        """The source demo of generated episode ``index`` for the scene ``env`` is in now: round-robin
        over the sources of the scene's grasp variant (:func:`grasp_variant`; when no source has it,
        over all of them, and the replay then mostly fails and is filtered out as a failure)."""
        matching = demos_of_variant(self.demos, grasp_variant(self.env, self.skill))
        return matching[index % len(matching)]

    def plan(self, demo: SegmentedDemo) -> tuple[list[mink.SE3], np.ndarray, int]:
        """Palm poses (robot frame) and hand targets of every step for the scene ``env`` is in now
        (just reset), and the transit's length."""
        import mink

        env, cfg = self.env, self.cfg
        new_frame = reference_frame(env, self.skill)
        relative = carried_poses(demo, new_frame @ demo.frame.inverse())
        start = self.ik.palm_pose(env.data.qpos, env.layout.primary_side)
        distance = float(np.linalg.norm(relative[0].translation() - start.translation()))
        angle = float(np.linalg.norm((start.rotation().inverse() @ relative[0].rotation()).log()))
        dt = env.control_dt
        # the smooth step's peak speed is 1.5x its mean
        n = max(demo.relative_start, 1, math.ceil(1.5 * distance / (cfg.transit_speed * dt)),
                math.ceil(1.5 * angle / (cfg.transit_angular_speed * dt)))  # fmt: skip
        approach_hand = demo.hand[: max(demo.relative_start, 1)]
        resampled = approach_hand[(np.arange(n) * len(approach_hand)) // n]
        hand = np.concatenate([resampled, demo.hand[demo.relative_start :]])
        # A source recording ends at its first success, often mid-retract: carry the last motion on
        # for the settling steps, so a hand that must clear the object a few mm later still does.
        last = relative[-1]
        step = relative[-2].inverse() @ last if len(relative) > 1 else mink.SE3.identity()
        for _ in range(cfg.settle_steps):
            last = last @ step
            relative.append(last)
        hand = np.concatenate([hand, np.repeat(hand[-1:], cfg.settle_steps, axis=0)])
        return transit(start, relative[0], n) + relative, hand, n

    def generate(self, index: int, seed: int, max_steps: int) -> GeneratedEpisode:
        """Generated episode ``index``: reset ``env`` with ``seed``, plan from source
        :meth:`demo_for` ``(index)``, run until success or the plan's end (settling included, within
        ``max_steps``). Raises :class:`~roboassist_vla.envs.in_hand.InHandStartError` when the seed's
        held-object start does not hold."""
        from roboassist_vla.control import PalmTarget
        from roboassist_vla.data.features import image_key

        env = self.env
        obs, _ = env.reset(seed=seed)
        demo = self.demo_for(index)
        poses, hand, n_transit = self.plan(demo)
        side = env.layout.primary_side
        low, high = env.action_space.low, env.action_space.high
        seed_q = env.data.qpos.copy()  # IK seed: the previous step's joint targets on the arm
        frames: list[dict[str, Any]] = []
        unreachable, success, action = 0, False, None
        total = min(max_steps, len(poses))
        while len(frames) < total and not success:
            k = len(frames)
            if k < len(poses):
                position, wxyz = poses[k].translation(), poses[k].rotation().wxyz
                target = PalmTarget(side, tuple(position.tolist()), tuple(wxyz.tolist()))
                result = self.ik.solve(seed_q, [target])
                unreachable += not result.reachable
                arm = np.array([result.joint_targets[j] for j in env.layout.arm_joints()])
                seed_q[self._arm_qpos] = arm
                action = np.clip(np.r_[arm, hand[k]].astype(np.float32), low, high)
            assert action is not None
            frame = {"observation.state": np.asarray(obs["agent_pos"], dtype=np.float32), "action": action}
            frame.update({image_key(c): image for c, image in obs.get("pixels", {}).items()})
            frames.append(frame)
            obs, _, success, truncated, _ = env.step(action)
            if truncated:
                break
        return GeneratedEpisode(frames, bool(success), demo, n_transit, unreachable)
