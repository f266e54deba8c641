"""The surgeon's hand hazards of the supervised handover: what the benchmark injects and what the learned
L2 monitor is trained on.

A hazard is one motion of the surgeon's receiving palm (:func:`~.safety_scenarios.dart_trace`):
a displacement (m, in the trace's frame: towards the robot's hand, sideways, up), a speed (m/s), how
long the hand stays out (s) and whether it goes back to the receiving pose (at a calm 0.4 m/s).

* :data:`HAZARDS` — the issue's benchmark kinds (flinch, dart, sudden reach), each fast near the robot
  but not into its hand: a hand that darts into a gripper a few cm away hits it within one 33 ms tick,
  before any monitor can answer (that contact is L3's);
* :data:`TRAINING_MOTIONS` — those plus what the monitor must *not* call risk or must see in all
  speeds: ``withdraw`` (the hand moves away, slow or fast), ``adjust`` (a slow small correction of the
  receiving hand) and ``none`` (no hazard: only the robot's own approach, release and retract).
"""

from __future__ import annotations

import numpy as np

HAZARDS = ("flinch", "dart", "sudden_reach")
TRAINING_MOTIONS = (*HAZARDS, "withdraw", "adjust", "none")
RETURN_SPEED_MPS = 0.4


def draw_hazard(kind: str, rng: np.random.Generator, returns: bool) -> dict[str, object]:
    """The palm motion of one hazard kind as :class:`~.handover_episode.HandoverEpisodeConfig` fields
    (``dart`` m, ``dart_speed_mps``, ``dart_hold_s`` s, ``return_speed_mps``, ``dart_returns``).

    ``none`` is not drawn here (the episode simply has no hazard)."""
    side = float(rng.choice([-1.0, 1.0]))
    if kind == "flinch":  # a startle: the hand jerks back and up
        move = (
            -float(rng.uniform(0.04, 0.08)),
            side * float(rng.uniform(0.03, 0.08)),
            float(rng.uniform(0.04, 0.08)),
        )
        speed, hold = float(rng.uniform(1.2, 2.0)), float(rng.uniform(0.1, 0.3))
    elif kind == "dart":  # a quick jab past the robot's hand
        move = (
            float(rng.uniform(0.03, 0.06)),
            side * float(rng.uniform(0.06, 0.10)),
            float(rng.uniform(0.0, 0.04)),
        )
        speed, hold = float(rng.uniform(1.5, 2.5)), 0.2
    elif kind == "sudden_reach":  # the receiving hand shoots aside and up for something else
        move = (0.0, side * float(rng.uniform(0.15, 0.25)), float(rng.uniform(0.05, 0.15)))
        speed, hold = float(rng.uniform(1.2, 1.8)), 0.5
    elif kind == "withdraw":  # the hand moves away from the robot, at any speed
        move = (
            -float(rng.uniform(0.08, 0.20)),
            side * float(rng.uniform(0.0, 0.06)),
            float(rng.uniform(-0.03, 0.05)),
        )
        speed, hold = float(rng.uniform(0.2, 2.0)), float(rng.uniform(0.2, 1.0))
    elif kind == "adjust":  # a slow small correction of the receiving hand
        move = tuple(float(x) for x in rng.uniform([-0.03, -0.04, -0.03], [0.03, 0.04, 0.03]))
        speed, hold = float(rng.uniform(0.1, 0.5)), float(rng.uniform(0.2, 1.0))
    else:
        raise ValueError(f"hazard kind {kind!r}: one of {TRAINING_MOTIONS[:-1]}")
    return {"dart": move, "dart_speed_mps": speed, "dart_hold_s": hold,
            "return_speed_mps": RETURN_SPEED_MPS, "dart_returns": returns}  # fmt: skip
