"""Running one seeded expert episode in any task environment (generic over the skill).

``run_expert_episode(env, expert, seed, max_steps)`` resets both with ``seed`` and steps until success,
the expert's end plus a short wait, or ``max_steps``; optionally on to the expert's end, to check that
the success lasts (a released object that stays put). The grasp benchmark's runner
(:func:`roboassist_vla.data.experts.grasp.run_episode`) is the same loop with a grasp-specific metric;
it could be built on this one.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym

from roboassist_vla.data.experts.base import ScriptedExpert


@dataclass(frozen=True)
class RolloutResult:
    """One expert episode.

    Attributes:
        seed: the episode's seed.
        success: the task's predicate held at some step (the env terminated there).
        steps: control steps run until success (or the end, when it never held).
        ms_per_step: wall time per control step (physics + IK + expert), ms.
        phase: the expert's phase at success (or at the end).
        check: the task's check record at success (or at the end).
        success_at_end: with ``finish``, the predicate still holds once the expert has finished its
            script (retracted) and waited ``after_done`` steps; else equal to ``success``.
    """

    seed: int
    success: bool
    steps: int
    ms_per_step: float
    phase: str
    check: dict[str, Any] = field(default_factory=dict)
    success_at_end: bool = False


def run_expert_episode(
    env: gym.Env,
    expert: ScriptedExpert,
    seed: int,
    max_steps: int,
    after_done: int = 15,
    finish: bool = False,
) -> RolloutResult:
    """Reset ``env`` and ``expert`` with ``seed``; step until success, ``after_done`` steps after the
    expert finished its script (time for a released object to come to rest), or ``max_steps``.

    With ``finish``, keep stepping after success until the expert is done (+ ``after_done`` steps,
    within ``max_steps``) and report whether the predicate still holds then (``success_at_end``).
    """
    obs, info = env.reset(seed=seed)
    expert.reset(seed)
    steps, since_done = 0, 0
    at_success: tuple[int, str, dict[str, Any]] | None = None
    start = time.perf_counter()
    while steps < max_steps and since_done < after_done:
        obs, _, terminated, truncated, info = env.step(expert.act(obs, info))
        steps += 1
        since_done += int(expert.done)
        if terminated and at_success is None:
            at_success = (steps, expert.phase, dict(info.get("check", {})))
            if not finish:
                break
        if truncated:
            break
    ms = 1000.0 * (time.perf_counter() - start) / max(steps, 1)
    end_success = bool(info.get("is_success", False))
    if at_success is None:
        return RolloutResult(seed, False, steps, ms, expert.phase, dict(info.get("check", {})), False)
    success_steps, phase, check = at_success
    return RolloutResult(seed, True, success_steps, ms, phase, check, end_success if finish else True)
