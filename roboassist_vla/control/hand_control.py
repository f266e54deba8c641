"""Open / power grasp / pinch presets for the Inspire hand's 6 servos, and grasp detection from contacts.

A preset is a fraction of each actuator's control range (0 = its lower end, open; 1 = its upper end,
fully flexed) in the hand's actuator order: thumb yaw, thumb flexion, index, middle, ring, little
(:mod:`roboassist_vla.sim.hands.inspire`). Fractions make the presets independent of the exact
joint ranges; the controller turns them into servo targets (rad) for
:class:`~roboassist_vla.control.whole_body_controller.WholeBodyCommand.hand_targets`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import mujoco
import numpy as np

from roboassist_vla.control.exceptions import ControlConfigError
from roboassist_vla.sim.hands import HandModel, Side
from roboassist_vla.sim.robot import G1Model

N_HAND_ACTUATORS = 6


@dataclass(frozen=True)
class HandPreset:
    """Servo targets as fractions of each actuator's range (thumb yaw, thumb flex, 4 fingers)."""

    name: str
    fractions: tuple[float, float, float, float, float, float]

    def __post_init__(self) -> None:
        if len(self.fractions) != N_HAND_ACTUATORS or not all(0.0 <= f <= 1.0 for f in self.fractions):
            raise ControlConfigError(
                f"HandPreset({self.name}).fractions", self.fractions, "6 numbers in [0, 1]"
            )


OPEN = HandPreset("open", (0.0, 0.0, 0.0, 0.0, 0.0, 0.0))
# All four fingers fully closed around a cylinder held against the palm, the thumb left in the palm
# plane where it backs the object. Measured on a 6 cm bottle (tests/control): this holds it through a
# 10 cm lift; swinging the thumb over the palm (yaw) instead sweeps through the bottle and knocks it away.
POWER_GRASP = HandPreset("power_grasp", (0.0, 0.0, 1.0, 1.0, 1.0, 1.0))
# A claw pinch for thin objects lying on a table: the thumb, opposed and flexed, stands under the palm as a
# post (its tip ~4 cm below the palm surface, under the middle finger); index and middle curl down in
# front of the object and press it against the thumb; ring and little tucked out of the way.
PINCH = HandPreset("pinch", (1.0, 1.0, 0.56, 0.56, 0.95, 0.95))
# The claw for a flat object (8 mm tall; the middle phalanges of index and middle stop ~1 cm short of it at
# 0.56): all four fingers curl fully, sweeping the object back onto the thumb post and hooking over it
# (surgical instrument at the claw's 25 yaws of the 50 benchmark seeds: 22/25, PINCH 18/25; the 16 mm
# syringe blocks them: 7/25, PINCH 23/25).
FLAT_CLAW = HandPreset("flat_claw", (1.0, 1.0, 0.95, 0.95, 0.95, 0.95))
# A lateral pinch of a thin object lying along the fingers under the palm (palm down): middle and ring
# curl down beside the object as a wall, the index curls under the palm above it as a roof, and the
# opposed thumb, swung down on the other side, flexes across under the palm and presses the object
# against the wall (the thumb tip sweeps ~1 cm above the table at full yaw; measured in the palm-site
# frame: middle tip 3.8 cm below the site at 0.6, index 1.8 cm below at 0.95).
LATERAL_PINCH = HandPreset("lateral_pinch", (1.0, 1.0, 0.95, 0.6, 0.6, 0.0))
PRESETS: dict[str, HandPreset] = {p.name: p for p in (OPEN, POWER_GRASP, PINCH, FLAT_CLAW, LATERAL_PINCH)}


class HandController:
    """Servo targets and contact queries for both hands of a compiled G1 model."""

    def __init__(self, model: mujoco.MjModel, robot: G1Model) -> None:
        self.model = model
        self.hands: dict[str, HandModel] = {"left": robot.left_hand, "right": robot.right_hand}
        for hand in self.hands.values():
            if len(hand.actuators) != N_HAND_ACTUATORS:
                raise ControlConfigError(
                    f"{hand.side} hand actuators", hand.actuators, "the Inspire hand's 6 servos"
                )
        self._ranges = {
            side: np.array([model.actuator(a).ctrlrange for a in hand.actuators])
            for side, hand in self.hands.items()
        }
        self._geoms = {
            side: frozenset(model.geom(g).id for g in hand.geoms) for side, hand in self.hands.items()
        }
        # Which finger each hand geom belongs to: a grasp needs opposing digits, not one finger twice.
        self._digit = {
            model.geom(g).id: g.removeprefix(f"{side}_hand_").split("_")[0]
            for side, hand in self.hands.items()
            for g in hand.geoms
        }

    def targets(self, side: Side, preset: HandPreset | str, blend: float = 1.0) -> dict[str, float]:
        """Servo targets (actuator -> rad) of ``preset``, ``blend`` of the way from open (0..1)."""
        preset = PRESETS[preset] if isinstance(preset, str) else preset
        if not 0.0 <= blend <= 1.0:
            raise ControlConfigError("blend", blend, "in [0, 1]")
        return self.fraction_targets(side, np.asarray(preset.fractions) * blend)

    def fraction_targets(self, side: Side, fractions: Sequence[float]) -> dict[str, float]:
        """Per-actuator targets from 6 fractions of the range (the learned-policy interface)."""
        f = np.clip(np.asarray(fractions, dtype=float), 0.0, 1.0)
        if f.shape != (N_HAND_ACTUATORS,):
            raise ControlConfigError("fractions", fractions, "6 numbers")
        lo, hi = self._ranges[side].T
        return dict(zip(self.hands[side].actuators, (lo + f * (hi - lo)).tolist(), strict=True))

    def fractions_of(self, side: Side, targets: Sequence[float]) -> np.ndarray:
        """The 6 fractions of the range that :meth:`fraction_targets` maps to ``targets`` (rad or m,
        actuator order): its inverse, for a hand already holding something."""
        t = np.asarray(targets, dtype=float)
        if t.shape != (N_HAND_ACTUATORS,):
            raise ControlConfigError("targets", targets, "6 numbers")
        lo, hi = self._ranges[side].T
        return np.clip((t - lo) / (hi - lo), 0.0, 1.0)

    def flexion(self, data: mujoco.MjData, side: Side) -> np.ndarray:
        """Current angles (rad) of the 6 driven joints, in actuator order."""
        model = self.model
        joints = [model.actuator(a).trnid[0] for a in self.hands[side].actuators]
        return data.qpos[model.jnt_qposadr[joints]].copy()

    def touching_digits(self, data: mujoco.MjData, side: Side, geom: str | int) -> set[str]:
        """Which parts of the hand (``palm``, ``thumb``, ``index`` ...) touch ``geom`` now."""
        target = geom if isinstance(geom, int) else self.model.geom(geom).id
        hand = self._geoms[side]
        digits: set[str] = set()
        for contact in data.contact[: data.ncon]:
            pair = (int(contact.geom1), int(contact.geom2))
            if target in pair:
                other = pair[1] if pair[0] == target else pair[0]
                if other in hand:
                    digits.add(self._digit[other])
        return digits

    def is_grasping(self, data: mujoco.MjData, side: Side, geom: str | int, min_fingers: int = 2) -> bool:
        """A grasp: the thumb and at least ``min_fingers`` other digits (palm included) touch ``geom``."""
        digits = self.touching_digits(data, side, geom)
        return "thumb" in digits and len(digits - {"thumb"}) >= min_fingers
