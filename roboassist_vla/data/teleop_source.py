"""Teleoperation as a recording source (``roboassist record --source=teleop``).

A person drives the skill's task environment (the same env, cameras and layout as the scripted
source) through an end-effector teleoperator (``--teleop.type=keyboard_ee | gamepad_ee``, the
LeRobot teleoperators of :mod:`roboassist_vla.teleoperators`): palm velocity and hand closure become
arm and hand joint targets through the sim G1's own teleop processor
(:class:`~roboassist_vla.robots.sim_g1.ee_control.EEVelocityControl`, mink IK), so the dataset's
``action`` is the same joint-target action a scripted expert records. The per-skill tasks hold the
pelvis, so base commands are ignored.

A two-hand class (the aluminium box, the surgical drape: an env whose action drives both arms, 26
numbers, the same features as the scripted two-hand experts' datasets) is driven with the device's
two-palm command (``teleop.palms`` is set to ``two``): a mode key switches which palm the motion keys
drive, both together, the left or the right one, and squeeze keys close the palms toward each other
(:mod:`roboassist_vla.teleoperators.bimanual_command`). Closure 0 is the class's two-hand preshape, 1
its closed shape (the drape's hands stay flat either way: its grip is the squeeze); a place of a
two-hand class starts closed, the arms at the held start's squeeze targets.

One episode per scene reset (episode seed as for the scripted source). An episode ends when

- the task's success predicate holds (saved), or the length cap is reached (saved if it succeeded or
  with ``--keep_failures``);
- the operator asks (:class:`~roboassist_vla.teleoperators.episode_control.EpisodeSignal`):
  **save** (enter / start: ends it now, kept like a capped episode), **discard** (backspace / back:
  dropped, the same seed is recorded again) or **stop** (esc / guide, or the end of a key script:
  the recording ends, every saved episode stays, the one in progress is dropped).

A live device (a physical keyboard through pynput, a gamepad) runs the loop at the control rate and
opens MuJoCo's viewer when a display exists; a key script (``--teleop.key_script="w:20,c:10"``)
runs headless and as fast as the simulation.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import draccus
import numpy as np

from roboassist_vla.data.exceptions import DataError
from roboassist_vla.data.features import image_key
from roboassist_vla.teleoperators.gamepad_ee import GamepadEETeleopConfig
from roboassist_vla.teleoperators.keyboard_ee import KeyboardEETeleopConfig

if TYPE_CHECKING:
    from roboassist_vla.control.hand_control import HandPreset
    from roboassist_vla.envs.base import RoboAssistEnv
    from roboassist_vla.robots.sim_g1.ee_control import EEVelocityControl
    from roboassist_vla.teleoperators.ee_teleop import EETeleopConfig, EETeleoperator

# A person needs longer than an expert: the default episode cap of a teleoperated episode, s.
TELEOP_EPISODE_SECONDS = 60.0
# The teleop processor's limits (the sim G1 robot's defaults): m/s, rad/s, m.
MAX_LINEAR_SPEED, MAX_ANGULAR_SPEED, MAX_LEAD = 0.3, 1.5, 0.05


class TeleopDevice(draccus.ChoiceRegistry):
    """``--teleop.type``: which device drives a ``--source=teleop`` recording; its fields are the
    LeRobot teleoperator config's (``--teleop.linear_speed``, ``--teleop.key_script``, ...).

    ``keyboard_ee``: :class:`~roboassist_vla.teleoperators.keyboard_ee.KeyboardEETeleopConfig`;
    ``gamepad_ee``: :class:`~roboassist_vla.teleoperators.gamepad_ee.GamepadEETeleopConfig`.
    """

    @classmethod
    def default_choice_name(cls) -> str | None:
        return "keyboard_ee"


TeleopDevice.register_subclass("keyboard_ee", KeyboardEETeleopConfig)
TeleopDevice.register_subclass("gamepad_ee", GamepadEETeleopConfig)


class TeleopSourceError(DataError):
    """The teleoperation device cannot drive a recording here (one line naming the field)."""


class EpisodeDiscardedError(Exception):
    """The operator discarded the episode: record the same seed again."""


class RecordingStoppedError(Exception):
    """The operator stopped the recording."""


@dataclass(frozen=True)
class TeleopEpisode:
    """One teleoperated episode: LeRobot frames, the predicate's verdict, why it ended
    (``success`` | ``save`` | ``cap``)."""

    frames: list[dict[str, np.ndarray]]
    success: bool
    ending: str


def device_name(cfg: EETeleopConfig) -> str:
    return TeleopDevice.get_choice_name(type(cfg))


def hand_shapes(object_class: str) -> tuple[HandPreset, HandPreset]:
    """The hand shapes of ``hand.closure = 0`` and ``1`` for an object class: open and its grasp
    style's closed shape (the wrap for upright objects, the pinch for flat ones), or for a two-hand
    class its two-hand style's preshape and closed shape, as hand presets."""
    from roboassist_vla.control.hand_control import OPEN, HandPreset
    from roboassist_vla.grasping.bimanual_styles import BIMANUAL_STYLES
    from roboassist_vla.grasping.styles import GRASP_STYLES

    two_hand = BIMANUAL_STYLES.get(object_class)
    if two_hand is not None:
        return (HandPreset(f"{object_class}_preshape", two_hand.preshape),
                HandPreset(f"{object_class}_grasp", two_hand.closed))  # fmt: skip
    return OPEN, HandPreset(f"{object_class}_grasp", GRASP_STYLES[object_class].closed)


def start_closure(env: RoboAssistEnv) -> float:
    """The hand closure an episode starts with: 1 when the task starts with the object in a closed
    grasp (place / handover of a grasp-start class or of a two-hand class), else 0 (open)."""
    from roboassist_vla.envs.in_hand import start_kind
    from roboassist_vla.envs.two_hand_start import TwoHandHeldStart

    if isinstance(getattr(env, "held_start", None), TwoHandHeldStart):
        return 1.0
    held = getattr(env, "held", None)
    return 1.0 if held is not None and start_kind(held) == "grasp" else 0.0


def start_arm_targets(env: RoboAssistEnv) -> dict[str, float] | None:
    """The arm joint targets an episode starts holding: a two-hand held start's (the squeeze or press
    of its grasp lives in the arms' tracking error, so holding the measured joints would let go),
    else None (hold the measured joints)."""
    from roboassist_vla.envs.two_hand_start import TwoHandHeldStart

    start = getattr(env, "held_start", None)
    return start.arm_targets if isinstance(start, TwoHandHeldStart) else None


class TeleopSession:
    """A connected device driving one env, episode after episode.

    Args:
        env: the task environment to record in (rendering the dataset's cameras).
        device: the teleoperator's config (``output`` is forced to ``ee``: the session converts;
            ``palms`` to ``two`` when the env's action drives both arms, else ``one``).
        object_class: the episode's object (its grasp shape is the hand's closed shape).
        viewer: open MuJoCo's passive viewer when a display exists and the device is live.

    Raises:
        TeleopSourceError: the device cannot be read here (pynput or pygame missing, no display,
            no joystick), or a keyboard would receive no keys at all.
    """

    def __init__(self, env: RoboAssistEnv, device: EETeleopConfig, object_class: str, viewer: bool) -> None:
        from roboassist_vla.robots.sim_g1.ee_control import EEVelocityControl
        from roboassist_vla.robots.sim_g1.viewer import open_passive_viewer
        from roboassist_vla.teleoperators.exceptions import TeleopError

        self.env = env
        self.name = device_name(device)
        self.two_palms = env.layout.arms == "both"
        try:
            self.teleop = make_teleoperator(replace(device, palms="two" if self.two_palms else "one"))
            self.teleop.connect()
        except TeleopError as err:
            raise TeleopSourceError(str(err)) from None
        hand_open, hand_closed = hand_shapes(object_class)
        self.control: EEVelocityControl = EEVelocityControl(
            env, MAX_LINEAR_SPEED, MAX_ANGULAR_SPEED, MAX_LEAD, hand_closed, hand_open
        )
        self._viewer = open_passive_viewer(env.model, env.data) if viewer and self.teleop.is_live else None

    def close(self) -> None:
        if self._viewer is not None:
            self._viewer.close()
            self._viewer = None
        self.teleop.disconnect()

    def episode(self, seed: int, max_steps: int) -> TeleopEpisode:
        """Reset the env with ``seed`` and record until success, the cap or the operator's save.

        Raises:
            EpisodeDiscardedError, RecordingStoppedError: the operator's request.
        """
        from roboassist_vla.teleoperators.episode_control import EpisodeSignal

        env, control, teleop = self.env, self.control, self.teleop
        obs, _ = env.reset(seed=seed)
        closure = start_closure(env)
        teleop.start_episode(closure)
        # Hold the arms where the task starts them, the hands as it does (open, or in its closed grasp).
        control.reset(control.holding_action(closure, start_arm_targets(env)))
        low, high = env.action_space.low, env.action_space.high
        frames: list[dict[str, np.ndarray]] = []
        success, period, next_tick = False, env.control_dt, time.perf_counter()
        while len(frames) < max_steps and not success:
            command = teleop.read_bimanual_command() if self.two_palms else teleop.read_command()
            signal = teleop.episode_signal()
            if signal is EpisodeSignal.STOP:
                raise RecordingStoppedError
            if signal is EpisodeSignal.DISCARD:
                raise EpisodeDiscardedError
            if signal is EpisodeSignal.SAVE:
                return TeleopEpisode(frames, False, "save")
            action = np.clip(control(command), low, high).astype(np.float32)
            frame = {"observation.state": np.asarray(obs["agent_pos"], dtype=np.float32), "action": action}
            frame.update({image_key(c): image for c, image in obs["pixels"].items()})
            frames.append(frame)
            obs, _, success, _, _ = env.step(action)
            if self._viewer is not None and self._viewer.is_running():
                if self.two_palms:  # the operator sees which palms the keys drive
                    self._viewer.set_texts((None, None, "palm mode", teleop.mode))
                self._viewer.sync()
            if teleop.is_live:  # a person needs the sim at the control rate
                next_tick += period
                time.sleep(max(0.0, next_tick - time.perf_counter()))
        return TeleopEpisode(frames, bool(success), "success" if success else "cap")


def make_teleoperator(device: EETeleopConfig) -> EETeleoperator:
    """The LeRobot teleoperator of ``device`` with ``output="ee"``, not yet connected.

    Raises:
        TeleopSourceError: a keyboard that would receive no keys (no pynput capture, no key script).
    """
    from roboassist_vla.teleoperators.gamepad_ee import GamepadEETeleop
    from roboassist_vla.teleoperators.keyboard_ee import KeyboardEETeleop, PynputKeySource, ScriptedKeySource

    device = replace(device, output="ee")
    if isinstance(device, GamepadEETeleopConfig):
        return GamepadEETeleop(device)
    assert isinstance(device, KeyboardEETeleopConfig)
    teleop = KeyboardEETeleop(device)
    if not isinstance(teleop.events, PynputKeySource | ScriptedKeySource):
        raise TeleopSourceError(
            f"teleop.source={device.source!r}: no keyboard to read here (pynput and a display are needed); "
            "pass --teleop.key_script=... for a headless recording"
        )
    return teleop


def print_key_help(name: str, two_palms: bool = False) -> None:
    """The bindings, for the person at the device (``two_palms``: with the palm mode's)."""
    if name == "keyboard_ee":
        print("keys: w/s a/d t/g move the palm (x, y, z), u/o i/k j/l turn it, c/v close/open the hand; "
              "enter save, backspace discard & redo, esc stop", flush=True)  # fmt: skip
        if two_palms:
            print("two palms: m switches the palm mode (both -> left -> right), z/x squeeze/spread the "
                  "palms; the keys move and close the palms of the mode", flush=True)  # fmt: skip
    else:
        print("gamepad: sticks move the palm, right trigger closes the hand; start save, back discard & "
              "redo, guide stop", flush=True)  # fmt: skip
        if two_palms:
            print("two palms: Y switches the palm mode (both -> left -> right), A / left-stick click "
                  "squeeze / spread the palms, the left / right trigger closes the left / right hand",
                  flush=True)  # fmt: skip
