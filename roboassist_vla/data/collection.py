"""Demonstration collection: which environment and expert record each skill, and the recording loop.

One skill dataset is one LeRobot v3 dataset at ``<root>/<repo_id>``: ``roboassist/grasp_<object>`` per
object class, a shared ``roboassist/place`` and ``roboassist/handover``. A frame holds the observation
*before* the control step and the action applied in it (LeRobot's convention), so replaying the saved
actions from ``env.reset(seed=episode seed)`` reproduces the episode.

Episode ``i`` of a run uses seed ``seed + i`` for the environment and the expert. An episode ends at
the task's success, when the expert reports ``done``, or after ``max_steps`` control steps. Failed
episodes are dropped unless ``keep_failures``; every saved episode's seed, object, source, success
and length go to the metadata sidecar (:mod:`roboassist_vla.data.episode_log`). With ``resume``, seeds
already in the dataset are skipped, so re-running an interrupted command finishes the job.

``source=augmented`` generates the episodes from a recorded dataset instead of an expert
(:mod:`roboassist_vla.data.augmentation`, flags ``--augment.*``): generated episode ``i`` re-targets
source episode ``i mod n`` to seed ``seed + i``; its sidecar record names the source episode and seed.

``source=teleop``: a person drives each episode through ``--teleop.type=keyboard_ee | gamepad_ee``
(:mod:`roboassist_vla.data.teleop_source`; both palms for a two-hand class, a mode key switching
which palm the keys drive): success, the cap or the operator's *save* ends an episode,
*discard* records the same seed again, *stop* ends the run keeping everything saved.

Experts are imported lazily (the per-class factories ``place_expert`` / ``handover_expert`` of
``roboassist_vla.data.experts.bimanual_place`` / ``.bimanual_handover``); a missing one is a one-line
error.
"""

from __future__ import annotations

import importlib
import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from roboassist_vla.data.augmentation import AugmentConfig, validate_augment
from roboassist_vla.data.episode_log import EpisodeInfo, read_episode_infos
from roboassist_vla.data.exceptions import DataError
from roboassist_vla.data.features import Features, dataset_features, image_key
from roboassist_vla.data.instructions import instruction
from roboassist_vla.data.teleop_source import (
    TELEOP_EPISODE_SECONDS,
    EpisodeDiscardedError,
    RecordingStoppedError,
    TeleopDevice,
)
from roboassist_vla.paths import outputs_root
from roboassist_vla.sim.exceptions import ConfigError
from roboassist_vla.teleoperators.keyboard_ee import KeyboardEETeleopConfig

if TYPE_CHECKING:
    from roboassist_vla.data.experts.base import ScriptedExpert
    from roboassist_vla.data.recorder import DatasetRecorder
    from roboassist_vla.envs.base import RoboAssistEnv
    from roboassist_vla.envs.layout import ActionLayout

SKILLS: tuple[str, ...] = ("grasp", "place", "handover")
SOURCES: tuple[str, ...] = ("scripted", "teleop", "augmented")
CAMERAS: tuple[str, ...] = ("global", "head", "wrist")
REPO_NAMESPACE = "roboassist"
# skill -> (environment class in roboassist_vla.envs.tasks, expert module, expert class)
SKILL_BINDINGS: dict[str, tuple[str, str, str]] = {
    "grasp": ("GraspEnv", "roboassist_vla.data.experts.grasp_experts", "grasp_expert"),
    "place": ("PlaceEnv", "roboassist_vla.data.experts.bimanual_place", "place_expert"),
    "handover": ("HandoverEnv", "roboassist_vla.data.experts.bimanual_handover", "handover_expert"),
}


class ExpertUnavailableError(DataError):
    def __init__(self, skill: str, where: str) -> None:
        super().__init__(f"skill={skill!r}: its scripted expert {where} is not available yet")


@dataclass
class RecordConfig:
    """One recording run into one skill dataset (the flags of ``roboassist record``)."""

    # grasp | place | handover
    skill: str = "grasp"
    # grasp: the target object class (required); place / handover: the held object (default: the env's)
    object: str | None = None
    # scripted (the skill's expert) | teleop (a person at --teleop.type) | augmented (from --augment.*)
    source: str = "scripted"
    # episodes to attempt (augmented: unless --augment.per_source is given); episode i uses seed + i
    episodes: int = 10
    seed: int = 0
    # control and video rate, Hz
    fps: int = 30
    # camera streams: global, head, wrist (the primary arm's), left_wrist, right_wrist
    cameras: list[str] = field(default_factory=lambda: list(CAMERAS))
    # video frame size, pixels (at least 32: the AV1 encoder crashes below)
    width: int = 96
    height: int = 96
    # collection root; the dataset is written to <root>/roboassist/<skill dataset>
    root: Path = field(default_factory=lambda: outputs_root() / "datasets")
    # append to an existing dataset (its features must match); seeds it already holds are skipped
    resume: bool = False
    # also save failed episodes (success=false in the metadata)
    keep_failures: bool = False
    # episode length cap, control steps (default: the task's own, 240 grasp/place, 300 handover;
    # teleop: 60 s)
    max_steps: int | None = None
    # source=augmented: the source dataset and the re-targeting settings
    augment: AugmentConfig = field(default_factory=AugmentConfig)
    # source=teleop: the device, --teleop.type=keyboard_ee | gamepad_ee, and its settings (keyboard
    # headless: --teleop.key_script="w:20,c:10,enter:1"; keys enter save, backspace redo, esc stop)
    teleop: TeleopDevice = field(default_factory=KeyboardEETeleopConfig)  # type: ignore[assignment]
    # source=teleop: MuJoCo's viewer while a person drives (when a display exists)
    viewer: bool = True
    # show a progress bar
    progress: bool = True


def validate(cfg: RecordConfig, prefix: str = "") -> None:
    """Raise :class:`ConfigError` naming the first bad field (``prefix`` + field name)."""
    from roboassist_vla.envs.base import CAMERA_KEYS
    from roboassist_vla.sim.scene.objects import OBJECT_CLASS_NAMES

    def bad(name: str, value: object, expected: str) -> ConfigError:
        return ConfigError(f"{prefix}{name}", value, expected)

    if cfg.skill not in SKILLS:
        raise bad("skill", cfg.skill, f"one of {list(SKILLS)}")
    if cfg.source not in SOURCES:
        raise bad("source", cfg.source, f"one of {list(SOURCES)}")
    if cfg.skill == "grasp" and cfg.object is None:
        raise bad("object", None, f"the object class to grasp, one of {list(OBJECT_CLASS_NAMES)}")
    if cfg.object is not None and cfg.object not in OBJECT_CLASS_NAMES:
        raise bad("object", cfg.object, f"one of {list(OBJECT_CLASS_NAMES)}")
    if cfg.episodes < 1:
        raise bad("episodes", cfg.episodes, "a positive number of episodes")
    if not 1 <= cfg.fps <= 500:
        raise bad("fps", cfg.fps, "a rate in [1, 500] Hz")
    if not cfg.cameras:
        raise bad("cameras", cfg.cameras, "at least one camera")
    for camera in cfg.cameras:
        if camera not in CAMERA_KEYS:
            raise bad("cameras", camera, f"one of {list(CAMERA_KEYS)}")
    for name in ("width", "height"):
        if getattr(cfg, name) < 32:
            raise bad(name, getattr(cfg, name), "at least 32 pixels (the AV1 video encoder's minimum)")
    if cfg.max_steps is not None and cfg.max_steps < 1:
        raise bad("max_steps", cfg.max_steps, "a positive number of control steps, or null")
    if cfg.source == "augmented":
        validate_augment(cfg.augment, f"{prefix}augment.")
        from roboassist_vla.data.experts.grasp_experts import GRASP_EXPERT_CLASSES

        other = GRASP_EXPERT_CLASSES.get(cfg.object or "") if cfg.skill == "grasp" else None
        if other is not None:  # augmentation re-targets one palm's motion relative to the object only
            raise bad("object", cfg.object, f"a class GraspExpert grasps ({other.__name__}'s demos can't be "
                      "re-targeted: their motion depends on the table edge or both hands)")  # fmt: skip


def repo_id(skill: str, object_class: str | None) -> str:
    """``roboassist/grasp_<object>`` for grasp, ``roboassist/<skill>_two_hand`` for a place or handover
    of a two-hand class (its 26-dim actions and states can't share a dataset with the one-hand ones),
    ``roboassist/<skill>`` otherwise."""
    from roboassist_vla.sim.scene.objects import OBJECT_CLASSES

    name = f"grasp_{object_class}" if skill == "grasp" else skill
    cls = OBJECT_CLASSES.get(object_class or "")
    if skill in ("place", "handover") and cls is not None and cls.hands == 2:
        name = f"{skill}_two_hand"
    return f"{REPO_NAMESPACE}/{name}"


def dataset_root(cfg: RecordConfig) -> Path:
    return Path(cfg.root) / repo_id(cfg.skill, cfg.object)


def skill_layout(cfg: RecordConfig) -> ActionLayout:
    """The action/state layout of the skill's environment for ``cfg.object``: right arm + hand (the
    per-skill tasks' default), both arms for a grasp, place or handover of a two-hand class (the
    aluminium box, the surgical drape)."""
    from roboassist_vla.envs.layout import ActionLayout
    from roboassist_vla.envs.tasks import grasp_arms, place_arms

    if cfg.skill == "grasp" and cfg.object is not None:
        return ActionLayout(grasp_arms(cfg.object))
    if cfg.skill in ("place", "handover") and cfg.object is not None:
        return ActionLayout(place_arms(cfg.object))
    return ActionLayout()


def skill_features(cfg: RecordConfig) -> Features:
    """The dataset features of a skill recording: the environment's layout (:func:`skill_layout`),
    one video stream per camera."""
    layout = skill_layout(cfg)
    return dataset_features(
        layout.state_features(), layout.action_features(), cfg.cameras, cfg.height, cfg.width
    )


def expert_class(skill: str) -> Callable[[RoboAssistEnv], ScriptedExpert]:
    """The skill's scripted expert class (or factory: grasp picks one per object class), imported now.

    Raises:
        ExpertUnavailableError: its module or class does not exist (yet).
    """
    _, module_name, class_name = SKILL_BINDINGS[skill]
    try:
        module = importlib.import_module(module_name)
    except ModuleNotFoundError as err:
        if err.name != module_name:
            raise  # the expert exists but one of its own imports is broken: show that
        raise ExpertUnavailableError(skill, f"{module_name}.{class_name}") from None
    expert = getattr(module, class_name, None)
    if expert is None:
        raise ExpertUnavailableError(skill, f"{module_name}.{class_name}")
    return expert


def make_env(cfg: RecordConfig, obs_type: str = "pixels_agent_pos") -> RoboAssistEnv:
    """The skill's task environment, rendering ``cfg.cameras`` at ``cfg.width`` x ``cfg.height``
    (``obs_type="state"``: no rendering)."""
    from roboassist_vla.envs import tasks

    kwargs: dict[str, Any] = {"cameras": tuple(cfg.cameras), "observation_width": cfg.width,
                              "observation_height": cfg.height, "fps": cfg.fps,
                              "obs_type": obs_type, "arms": skill_layout(cfg).arms}  # fmt: skip
    if cfg.object is not None:
        kwargs["object_class"] = cfg.object
    return getattr(tasks, SKILL_BINDINGS[cfg.skill][0])(**kwargs)


def episode_object(env: RoboAssistEnv) -> str:
    """The object class an episode is about: the grasp target or the held object."""
    return str(getattr(env, "target", None) or env.held)


def episode_length_cap(cfg: RecordConfig) -> int:
    from roboassist_vla.envs.registration import EPISODE_STEPS

    if cfg.max_steps is not None:
        return cfg.max_steps
    return round(TELEOP_EPISODE_SECONDS * cfg.fps) if cfg.source == "teleop" else EPISODE_STEPS[cfg.skill]


@dataclass
class Episode:
    """One demonstration in memory: LeRobot frames (observation before the step, action applied)."""

    seed: int
    frames: list[dict[str, np.ndarray]]
    success: bool
    object: str
    task: str
    sim_seconds: float


def run_demonstration(
    env: RoboAssistEnv, expert: ScriptedExpert, skill: str, seed: int, max_steps: int
) -> Episode:
    """Reset ``env`` and ``expert`` with ``seed`` and run the expert until success, ``done`` or
    ``max_steps``; the actions are stored as the environment applies them (clipped to its space)."""
    obs, info = env.reset(seed=seed)
    expert.reset(seed)
    low, high = env.action_space.low, env.action_space.high
    frames: list[dict[str, np.ndarray]] = []
    success = False
    while len(frames) < max_steps and not success and not expert.done:
        action = np.clip(np.asarray(expert.act(obs, info), dtype=np.float32), low, high)
        frame = {"observation.state": np.asarray(obs["agent_pos"], dtype=np.float32), "action": action}
        frame.update({image_key(c): image for c, image in obs["pixels"].items()})
        frames.append(frame)
        obs, _, success, truncated, info = env.step(action)
        if truncated:
            break
    obj = episode_object(env)
    task = instruction(skill, obj, seed)
    return Episode(seed, frames, bool(success), obj, task, len(frames) * env.control_dt)


@dataclass
class RecordingSummary:
    """What one run did. Times in seconds of wall clock, except ``sim_seconds`` (simulated)."""

    repo_id: str
    root: Path
    attempted: int = 0
    saved: int = 0
    failed: int = 0
    skipped: int = 0
    unstartable: int = 0  # failed because the held-object start did not hold (place, handover)
    discarded: int = 0  # teleop: episodes the operator discarded (their seed recorded again)
    stopped: bool = False  # teleop: the operator stopped the run
    frames: int = 0
    sim_seconds: float = 0.0  # simulated time of every attempted episode
    wall_seconds: float = 0.0
    simulate_seconds: float = 0.0  # env + expert + rendering
    write_seconds: float = 0.0  # LeRobot writer: PNG frames, video encoding, parquet, finalize
    interrupted: bool = False

    @property
    def successes(self) -> int:
        return self.attempted - self.failed

    def line(self) -> str:
        rate = self.attempted / self.wall_seconds if self.wall_seconds else 0.0
        rtf = self.sim_seconds / self.wall_seconds if self.wall_seconds else 0.0
        return (
            f"{self.repo_id}: saved {self.saved} episodes ({self.frames} frames) "
            f"of {self.attempted} attempted, "
            f"{self.successes} succeeded, {self.failed} failed"
            + (f" ({self.unstartable} at the start)" if self.unstartable else "")
            + f", {self.skipped} already recorded"
            + (f", {self.discarded} discarded" if self.discarded else "")
            + (", stopped by the operator" if self.stopped else "")
            + "; "
            f"{self.wall_seconds:.1f} s ({rate * 3600:.0f} episodes/h, real-time factor {rtf:.2f}; "
            f"simulate {self.simulate_seconds:.1f} s, write {self.write_seconds:.1f} s) -> {self.root}"
        )


def _recorded_seeds(root: Path, source: str, object_class: str | None) -> set[int]:
    """Seeds the dataset already holds for this source (and object, when given)."""
    import json

    info = root / "meta" / "info.json"
    if not info.is_file():
        return set()
    total = int(json.loads(info.read_text()).get("total_episodes", 0))
    return {
        int(r["seed"])
        for r in read_episode_infos(root, total)
        if r.get("source") == source and (object_class is None or r.get("object") == object_class)
    }


# seed -> (episode, extra sidecar fields); raises InHandStartError for a seed whose start does not hold,
# teleop also EpisodeDiscardedError (redo the seed) and RecordingStoppedError (end the run)
EpisodeProducer = Callable[[int], tuple[Episode, dict[str, Any]]]


def _scripted_producer(
    cfg: RecordConfig, env: RoboAssistEnv, expert_type: type[ScriptedExpert]
) -> EpisodeProducer:
    expert = expert_type(env)
    max_steps = episode_length_cap(cfg)

    def produce(seed: int) -> tuple[Episode, dict[str, Any]]:
        return run_demonstration(env, expert, cfg.skill, seed, max_steps), {"expert": type(expert).__name__}

    return produce


def _augmented_producer(cfg: RecordConfig, env: RoboAssistEnv) -> tuple[EpisodeProducer, int]:
    """The generator of ``source=augmented`` episodes and how many source demos it re-targets."""
    from roboassist_vla.data.augmentation import DemoAugmenter

    assert cfg.augment.source_root is not None
    analysis = make_env(cfg, obs_type="state")  # the sources' replay needs no rendering
    try:
        augmenter = DemoAugmenter(env, cfg.skill, Path(cfg.augment.source_root), cfg.augment, analysis)
    finally:
        analysis.close()
    max_steps = episode_length_cap(cfg)

    def produce(seed: int) -> tuple[Episode, dict[str, Any]]:
        generated = augmenter.generate(seed - cfg.seed, seed, max_steps)
        obj = episode_object(env)
        task = instruction(cfg.skill, obj, seed)
        episode = Episode(seed, generated.frames, generated.success, obj, task,
                          len(generated.frames) * env.control_dt)  # fmt: skip
        source = generated.source.source
        return episode, {
            "generator": "mimicgen", "source_root": str(cfg.augment.source_root),
            "source_episode": source.index, "source_seed": source.seed,
            "transit_steps": generated.transit_steps, "unreachable_steps": generated.unreachable_steps,
        }  # fmt: skip

    return produce, len(augmenter.demos)


def _teleop_producer(cfg: RecordConfig, env: RoboAssistEnv) -> tuple[EpisodeProducer, Callable[[], None]]:
    """The producer of ``source=teleop`` episodes (raises :class:`EpisodeDiscardedError` /
    :class:`RecordingStoppedError` on the operator's request) and the device's close."""
    from roboassist_vla.data.teleop_source import TeleopSession, print_key_help

    session = TeleopSession(env, cfg.teleop, episode_object(env), cfg.viewer)  # type: ignore[arg-type]
    if session.teleop.is_live:
        print_key_help(session.name, session.two_palms)
    max_steps = episode_length_cap(cfg)

    def produce(seed: int) -> tuple[Episode, dict[str, Any]]:
        recorded = session.episode(seed, max_steps)
        obj = episode_object(env)
        task = instruction(cfg.skill, obj, seed)
        episode = Episode(seed, recorded.frames, recorded.success, obj, task,
                          len(recorded.frames) * env.control_dt)  # fmt: skip
        return episode, {"teleop": session.name, "ending": recorded.ending}

    return produce, session.close


def _augmentation_source(cfg: RecordConfig) -> RecordConfig:
    """``source=augmented``: check the source dataset before any simulation (a collection root stands
    for its dataset of the skill) and, without ``--object`` (place, handover), take the source
    episodes' held object."""
    from roboassist_vla.data.source_demos import source_records

    if cfg.source != "augmented":
        return cfg
    assert cfg.augment.source_root is not None
    source = Path(cfg.augment.source_root)
    nested = source / repo_id(cfg.skill, cfg.object)  # a collection root: its dataset of this skill
    if not (source / "meta").is_dir() and (nested / "meta").is_dir():
        cfg = replace(cfg, augment=replace(cfg.augment, source_root=nested))
        source = nested
    objects = sorted({str(r.get("object")) for r in source_records(source, cfg.skill)})
    return replace(cfg, object=objects[0]) if cfg.object is None and len(objects) == 1 else cfg


def record(cfg: RecordConfig, prefix: str = "") -> RecordingSummary:
    """Record ``cfg.episodes`` demonstrations into ``<root>/<repo_id>``; see the module docstring.

    Ctrl-C stops the run between frames: the summary comes back with ``interrupted`` set and every
    episode saved before it stays in the dataset.

    Raises:
        ConfigError: a bad field (named, after ``prefix``).
        ExpertUnavailableError: nothing to record with.
        SourceDatasetError: ``source=augmented`` with an unusable ``augment.source_root``.
        TeleopSourceError: ``source=teleop`` with a device that cannot be read here.
        DatasetExistsError, FeatureMismatchError: from :class:`DatasetRecorder`.
    """
    from tqdm import tqdm

    from roboassist_vla.data.recorder import DatasetRecorder
    from roboassist_vla.envs.in_hand import InHandStartError

    validate(cfg, prefix)
    cfg = _augmentation_source(cfg)
    expert_type = expert_class(cfg.skill) if cfg.source == "scripted" else None
    rid, root = repo_id(cfg.skill, cfg.object), dataset_root(cfg)
    features = skill_features(cfg)
    summary = RecordingSummary(rid, root)
    start = time.perf_counter()
    recorder: DatasetRecorder | None = None
    if root.exists():  # refuses (no resume) or checks the features before any simulation
        recorder = DatasetRecorder(rid, root, cfg.fps, features, resume=cfg.resume)
    env: RoboAssistEnv | None = None
    close_source: Callable[[], None] | None = None
    bar = None
    try:
        env = make_env(cfg)
        episodes = cfg.episodes
        if expert_type is not None:
            produce = _scripted_producer(cfg, env, expert_type)
        elif cfg.source == "teleop":
            produce, close_source = _teleop_producer(cfg, env)
        else:
            produce, n_sources = _augmented_producer(cfg, env)
            if cfg.augment.per_source is not None:
                episodes = cfg.augment.per_source * n_sources
        done = _recorded_seeds(root, cfg.source, cfg.object) if cfg.resume else set()
        seeds = [s for s in range(cfg.seed, cfg.seed + episodes) if s not in done]
        summary.skipped = episodes - len(seeds)
        bar = tqdm(total=len(seeds), desc=rid, unit="ep", disable=not cfg.progress, dynamic_ncols=True)
        index = 0
        while index < len(seeds):
            seed = seeds[index]
            t0 = time.perf_counter()
            try:
                episode, extra = produce(seed)
            except EpisodeDiscardedError:  # the operator asked to redo this seed
                summary.discarded += 1
                continue
            except RecordingStoppedError:
                summary.stopped = True
                break
            except InHandStartError:  # this seed's held-object start does not hold: nothing to record
                episode = None
            finally:
                summary.simulate_seconds += time.perf_counter() - t0
            index += 1
            summary.attempted += 1
            if episode is None:
                summary.failed += 1
                summary.unstartable += 1
                bar.update(1)
                continue
            t1 = time.perf_counter()
            summary.failed += not episode.success
            summary.sim_seconds += episode.sim_seconds
            if episode.frames and (episode.success or cfg.keep_failures):
                if recorder is None:
                    recorder = DatasetRecorder(rid, root, cfg.fps, features)
                for frame in episode.frames:
                    recorder.add_frame(frame, task=episode.task)
                recorder.save_episode(
                    EpisodeInfo(seed=seed, source=cfg.source, success=episode.success, object=episode.object,
                                extra={"skill": cfg.skill, "steps": len(episode.frames), "task": episode.task,
                                       **extra})
                )  # fmt: skip
                summary.saved += 1
                summary.frames += len(episode.frames)
            summary.write_seconds += time.perf_counter() - t1
            bar.update(1)
            bar.set_postfix_str(f"success {summary.successes}/{summary.attempted}, saved {summary.saved}")
    except KeyboardInterrupt:
        summary.interrupted = True
    finally:
        if bar is not None:
            bar.close()
        if recorder is not None:
            recorder.close()
        if close_source is not None:
            close_source()
        if env is not None:
            env.close()
        summary.wall_seconds = time.perf_counter() - start
    return summary
