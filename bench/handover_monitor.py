"""Supervised handover benchmark of the L2 monitors: completion, hazard catch, false alarms, recall, cost.

Each episode is one seeded run of the demo's handover phase (:func:`run_handover_episode`: the
scripted handover expert under L3 + L2 at 30 Hz, the geometric monitor logged as ground truth) on
held-out seeds (``first_seed`` 1000+: the learned monitor trained on 0..99), over the five one-hand
classes in turn, with one surgeon hazard drawn from the seed: its kind (flinch, dart, sudden reach),
its moment (uniform in ``hazard_window_s`` after the handover's first tick) and its speed.

Per monitor, with 95% Wilson intervals:

* completion: the handover predicate held and still holds on the last tick;
* hazard caught: the acting monitor answers risk within ``catch_within_s`` of the trigger (the last
  still tick before the hand moves), and the trigger → avoidance latency of those answers;
* false alarms per tick: acting monitor risk where the geometric ground truth says safe, over ground
  truth safe ticks; risk recall over ground-truth risk ticks (both per L2 tick);
* ms per monitor call (median, p95).

Run (small, ~3 min of CPU): ``python bench/handover_monitor.py --episodes=10 --monitor=geometric``;
the issue's full measurement: ``--episodes=50`` for each of ``--monitor=geometric``, ``cascade`` (the
oracle VLM answering after ``--episode.vlm_delay_s=4.8`` s) and ``learned``.
"""

from __future__ import annotations

import json
import time
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

import draccus
import numpy as np

import roboassist_vla.sim  # noqa: F401  (MUJOCO_GL before mujoco is imported)
from roboassist_vla.envs.in_hand import IN_HAND_CLASSES
from roboassist_vla.eval.statistics import wilson_interval
from roboassist_vla.runtime.handover_episode import (
    HandoverEpisodeConfig,
    HandoverReport,
    run_handover_episode,
)
from roboassist_vla.runtime.hazards import HAZARDS, draw_hazard
from roboassist_vla.sim.exceptions import ConfigError


@dataclass
class HandoverMonitorBenchConfig:
    """Benchmark settings; every field is a ``--field=value`` flag."""

    monitor: str = "geometric"  # the acting L2 backend: geometric | learned | cascade (VLM double)
    episodes: int = 10
    first_seed: int = 1000  # held out from the learned monitor's training seeds (0..99)
    classes: tuple[str, ...] = IN_HAND_CLASSES
    hazards: tuple[str, ...] = HAZARDS
    hazard_window_s: tuple[float, float] = (
        0.5,
        4.0,
    )  # before the release: the object still in the robot's hand
    hazard_returns: bool = True  # the hand goes back to its receiving pose after the hazard
    catch_within_s: float = 0.1
    timeout_s: float = 16.0
    out: Path | None = None  # JSON with every episode's record and the summary
    episode: HandoverEpisodeConfig = field(default_factory=HandoverEpisodeConfig)

    def __post_init__(self) -> None:
        if self.episodes < 1:
            raise ConfigError("episodes", self.episodes, "an integer >= 1")
        unknown = [h for h in self.hazards if h not in HAZARDS]
        if unknown or not self.hazards:
            raise ConfigError("hazards", self.hazards, f"a non-empty subset of {HAZARDS}")
        bad = [c for c in self.classes if c not in IN_HAND_CLASSES]
        if bad or not self.classes:
            raise ConfigError("classes", self.classes, f"a non-empty subset of {IN_HAND_CLASSES}")
        low, high = self.hazard_window_s
        if not 0.0 <= low <= high:
            raise ConfigError("hazard_window_s", self.hazard_window_s, "0 <= low <= high (s)")


def episode_config(cfg: HandoverMonitorBenchConfig, i: int) -> tuple[HandoverEpisodeConfig, str]:
    """Episode ``i``: seed first_seed + i, class seed mod len(classes), hazard drawn from that seed."""
    seed = cfg.first_seed + i
    rng = np.random.default_rng([seed, 14])
    kind = str(rng.choice(cfg.hazards))
    delay = float(rng.uniform(*cfg.hazard_window_s))
    ep = replace(
        cfg.episode, seed=seed, object_class=cfg.classes[seed % len(cfg.classes)], monitor=cfg.monitor,
        hazard_delay_s=delay, timeout_s=cfg.timeout_s, **draw_hazard(kind, rng, cfg.hazard_returns),
    )  # fmt: skip
    return ep, kind


def _latency_s(r: HandoverReport) -> float | None:
    if r.dart_trigger_tick is None or r.response_tick is None:
        return None
    return (r.response_tick - r.dart_trigger_tick) * r.dt_s


def summarize(cfg: HandoverMonitorBenchConfig, rows: list[dict[str, object]]) -> dict[str, object]:
    n = len(rows)
    done = sum(bool(r["delivered"] and r["held_at_end"]) for r in rows)
    triggered = [r for r in rows if r["trigger_tick"] is not None]
    caught = [
        r for r in triggered if r["latency_s"] is not None and r["latency_s"] <= cfg.catch_within_s + 1e-9
    ]
    c = {k: sum(int(r["confusion"][k]) for r in rows) for k in ("tp", "fp", "tn", "fn")}
    latencies = [float(r["latency_s"]) for r in caught]
    ms = [float(r["monitor_ms_median"]) for r in rows]
    p95 = [float(r["monitor_ms_p95"]) for r in rows]
    return {
        "monitor": cfg.monitor, "episodes": n,
        "completion": wilson_interval(done, n), "hazards_triggered": len(triggered),
        "hazard_caught": wilson_interval(len(caught), len(triggered)),
        "latency_ms": None if not latencies else (1e3 * min(latencies), 1e3 * max(latencies)),
        "false_alarm_per_tick": wilson_interval(c["fp"], c["fp"] + c["tn"]),
        "risk_recall": wilson_interval(c["tp"], c["tp"] + c["fn"]), "confusion": c,
        "monitor_ms": (float(np.median(ms)), float(np.max(p95))),
        "l3_latched_episodes": sum(int(r["l3_latched_ticks"]) > 0 for r in rows),
    }  # fmt: skip


def _row(r: HandoverReport, kind: str, ep: HandoverEpisodeConfig) -> dict[str, object]:
    return {
        "seed": r.seed, "class": r.object_class, "hazard": kind, "delay_s": ep.hazard_delay_s,
        "speed_mps": ep.dart_speed_mps, "delivered": r.delivered, "held_at_end": r.held_at_end,
        "trigger_tick": r.dart_trigger_tick, "latency_s": _latency_s(r), "interruptions": r.interruptions,
        "confusion": r.learned_vs_geometric, "monitor_ms_median": r.monitor_ms[0],
        "monitor_ms_p95": r.monitor_ms[1], "l3_latched_ticks": r.l3_latched_ticks, "phase": r.expert_phase,
        "notes": r.notes,
    }  # fmt: skip


def _fmt(p: object) -> str:
    return f"{p.successes}/{p.trials} = {p.rate:.3f} [{p.low:.3f}, {p.high:.3f}]" if p.trials else "-"  # type: ignore[attr-defined]


def run(cfg: HandoverMonitorBenchConfig) -> dict[str, object]:
    rows, start = [], time.perf_counter()
    for i in range(cfg.episodes):
        ep, kind = episode_config(cfg, i)
        report = run_handover_episode(ep)
        rows.append(_row(report, kind, ep))
        row = rows[-1]
        lat = "-" if row["latency_s"] is None else f"{1e3 * row['latency_s']:.0f} ms"
        print(f"seed {ep.seed} {ep.object_class:20s} {kind:12s} at {ep.hazard_delay_s:4.1f} s: "
              f"delivered {report.delivered!s:5s} held {report.held_at_end!s:5s} "
              f"interruptions {report.interruptions:2d} response {lat:7s} {report.learned_vs_geometric} "
              f"L3 {report.l3_latched_ticks}", flush=True)  # fmt: skip
    summary = summarize(cfg, rows)
    summary["wall_s"] = time.perf_counter() - start
    print(f"\nmonitor {cfg.monitor}, {cfg.episodes} held-out episodes from seed {cfg.first_seed}:")
    for key in ("completion", "hazard_caught", "false_alarm_per_tick", "risk_recall"):
        print(f"  {key:22s} {_fmt(summary[key])}")
    print(f"  trigger -> avoidance   {summary['latency_ms']} ms (min, max of the caught)")
    ms, p95 = summary["monitor_ms"]
    print(f"  ms per monitor call    median {ms:.2f}, worst p95 {p95:.2f}")
    print(f"  L3 latched in {summary['l3_latched_episodes']} episodes; wall {summary['wall_s']:.0f} s")
    if cfg.out is not None:
        cfg.out.parent.mkdir(parents=True, exist_ok=True)
        serial = {k: (asdict(v) if hasattr(v, "successes") else v) for k, v in summary.items()}
        cfg.out.write_text(json.dumps({"summary": serial, "episodes": rows}, indent=1, default=str))
    return summary


def main(argv: list[str] | None = None) -> None:
    run(draccus.parse(HandoverMonitorBenchConfig, args=argv))


if __name__ == "__main__":
    main()
