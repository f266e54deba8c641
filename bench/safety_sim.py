"""In-sim safety benchmark: trigger → protective response, and the blind-zone L3 ablation.

Run: ``.venv/bin/python bench/safety_sim.py [--trials 20] [--seeds 5] [--vlm-delays 0.1 0.25 ...]
[--only-vlm]`` (CPU, MuJoCo, ~3-4 min single-threaded without the VLM section).

All scenarios run in the handover task at 50 Hz (tick = 10/480 s ≈ 20.8 ms) through
``roboassist_vla.runtime.supervised_control.SupervisedEnv``, with faults injected into MuJoCo
(``roboassist_vla.runtime.sim_faults``) from the pure traces of ``roboassist_vla.safety.fault_injection``
(see ``roboassist_vla.runtime.safety_scenarios`` for each scenario), plus the same force spike on the
walking G1 under ``SupervisedWholeBody`` (RL locomotion at 0.5 m/s, 20 ms ticks):

1. Latency, in control ticks and ms of sim time, from the tick whose physics first carries the
   fault to the first tick whose arbitrated command is protective (L3 hold, or L2 avoidance):
   force spike on the right elbow (320 N, 1 tick), wrist-motor runaway (20 N m, 2 ticks), the surgeon's
   sudden hand motion during the handover (geometric L2 on privileged state; the trace's trigger tick
   is the last still one, the hand first moves in the next tick). The wall-clock cost per tick of the
   supervisor and arbiter is ``bench/safety.py``'s.
2. Blind-zone contact: a contact force ramp (0 → 250 N in 10 ticks) at a seeded random point on a
   seeded arm link during the handover approach. L2 (geometric) sees the contacting object only if a
   camera (global, head, wrists) sees the point (ray casts). Protected = an L2 or L3 intervention no
   later than the tick the force peaks. L3 on vs off over the same seeds, with 95% Wilson intervals.
   The paper reports 40% → 100% on hardware; here the L3-off rate is whatever fraction of seeded
   contacts the cameras (or the arm being shoved towards the surgeon) happen to reveal.
3. VLM L2 in the loop (``--vlm-delays``): the sudden hand motion with ``VLMMonitor`` against the local
   OpenAI-protocol oracle server (``runtime.vlm_oracle``: a real HTTP server answering the geometric
   ground truth of the frames it is sent, at once; it stands in for the remote model only). The
   monitor models each answer as taking the delay in simulated seconds
   (``VLMMonitorConfig.simulated_latency_s``), and the timeout counts simulated seconds too, so the
   numbers are what a robot running in real time would see, the same on every run whatever this
   machine's speed or load. One request in flight at a time, so trigger →
   avoidance lies between one and two delays (plus poll ticks) — when a frame showing the risk is sent
   at all: frames are sampled once per answer, and the dart is a risk for ~0.1 s only, so a slower
   VLM can miss it entirely ("risk frame sent"). ``max_assessment_age_s`` is raised to
   2·delay + 0.1 s (the config's rule for slow backends), else every answer would be stale.
"""

from __future__ import annotations

import argparse
import platform
import time

import mujoco
import numpy as np

import roboassist_vla.sim  # noqa: F401  (MUJOCO_GL before mujoco renders; nothing renders here)
from roboassist_vla.control import VelocityCommand, WholeBodyCommand, WholeBodyController
from roboassist_vla.eval.safety_trials import vlm_dart_trial
from roboassist_vla.eval.statistics import summarize, wilson_interval
from roboassist_vla.perception.interaction_classifier.frames import CameraFrameSource
from roboassist_vla.runtime import safety_scenarios as sc
from roboassist_vla.runtime.sim_faults import ForceSpike
from roboassist_vla.runtime.supervised_control import SupervisedEnv
from roboassist_vla.runtime.supervised_whole_body import SupervisedWholeBody
from roboassist_vla.safety import SafetyConfig
from roboassist_vla.safety import fault_injection as fi
from roboassist_vla.safety.arbiter import Layer
from roboassist_vla.safety.clearance import Disc, ProtectedRegion
from roboassist_vla.sim.robot import G1Config
from roboassist_vla.sim.stage import StageConfig, build_stage


def _latencies(env, n_seeds: int) -> None:
    dt_ms = env.control_dt * 1e3
    print(f"trigger → protective response, 50 Hz control (tick = {dt_ms:.2f} ms), seeds 0..{n_seeds - 1}:")
    print(
        f"  {'hazard':<34s} {'layer':<6s} {'ticks (min/mean/max)':<22s} {'ms (mean)':>9s}  stopped w/o layer"
    )
    cases = (
        ("force spike 320 N, right elbow", Layer.L3_SUPERVISOR, "l3",
         lambda sup, s: sc.force_spike_trial(sup, seed=s, magnitude_n=320.0, duration_ticks=1)),
        ("joint-velocity burst, right wrist", Layer.L3_SUPERVISOR, "l3",
         lambda sup, s: sc.velocity_burst_trial(sup, seed=s)),
        ("sudden hand motion (geometric L2)", Layer.L2_INTERACTION, "l2",
         lambda sup, s: sc.hand_dart_trial(sup, seed=s)),
    )  # fmt: skip
    for name, layer, flag, run in cases:
        ticks, unstopped = [], 0
        for seed in range(n_seeds):
            record = run(SupervisedEnv(env), seed)
            latency = record.latency_ticks((layer,))
            ticks.append(np.nan if latency is None else latency)
            off = run(SupervisedEnv(env, **{flag: False}), seed)
            unstopped += off.latency_ticks((layer,)) is None
        t = np.array(ticks, float)
        s = summarize([float(x) * dt_ms for x in t if np.isfinite(x)])
        span = f"{np.nanmin(t):.0f} / {np.nanmean(t):.2f} / {np.nanmax(t):.0f}"
        missed = int(np.isnan(t).sum())
        print(
            f"  {name:<34s} {layer.name[:2]:<6s} {span:<22s} {s.mean:9.1f}  "
            f"{n_seeds - unstopped}/{n_seeds}" + (f"  ({missed} missed with the layer on!)" if missed else "")
        )


def _walking_spike(n_seeds: int) -> None:
    """Force spike on the walking G1 (RL policy, 0.5 m/s), e^O at 6 sign changes (see the tests)."""
    model, names = build_stage(StageConfig(robot=G1Config(onboard_cameras=False)))
    cfg = SafetyConfig()
    far = ProtectedRegion((Disc(np.array([10.0, 0.0]), 0.5),))
    lat, stop = [], []
    for seed in range(n_seeds):
        data = mujoco.MjData(model)
        controller = WholeBodyController(model, names)
        controller.reset(data, seed=seed)
        sup = SupervisedWholeBody(controller, far, cfg)
        column = sup.proprioception.link_index("right_elbow_link")
        trace = fi.force_spike(200, len(sup.proprioception.link_names), column, 100, 1, 320.0)
        sup.faults = [ForceSpike(model, trace, column, "right_elbow_link", (0.0, 1.0, 0.0))]
        xs, first = [], None
        for k in range(200):
            tick = sup.step(data, WholeBodyCommand(VelocityCommand(vx=0.5)))
            xs.append(controller.base_state(data).x)
            if first is None and tick.result.command.hold:
                first = k
        lat.append(np.nan if first is None else first - 100)
        stop.append(max(xs[100:]) - xs[100])
    t = np.array(lat, float)
    print(
        f"  {'force spike 320 N, walking G1':<34s} {'L3':<6s} "
        f"{f'{np.nanmin(t):.0f} / {np.nanmean(t):.2f} / {np.nanmax(t):.0f}':<22s} {np.nanmean(t) * 20.0:9.1f}"
        f"  (tick 20 ms; stopping distance {np.mean(stop):.2f} m from 0.5 m/s)"
    )


def _blind_zone(env, n_trials: int) -> None:
    print(
        f"\nblind-zone contact protection, {n_trials} seeded trials"
        " (L2 geometric, camera-limited, always on):"
    )
    rows = {}
    for l3 in (True, False):
        protected, visible, latencies, late = 0, 0, [], 0
        for seed in range(n_trials):
            record, ok = sc.blind_zone_trial(env, seed, l3=l3)
            protected += ok
            visible += bool(record.visible)
            latency = record.latency_ticks()
            if ok:
                latencies.append(latency * env.control_dt * 1e3)
            elif latency is not None:
                late += 1
        rows[l3] = (protected, visible, latencies, late)
    for l3, (protected, visible, latencies, late) in rows.items():
        ci = wilson_interval(protected, n_trials)
        lat = summarize(latencies)
        print(
            f"  L3 {'on ' if l3 else 'off'}: protected {ci}; "
            f"contact visible to a camera in {visible}/{n_trials}; "
            f"response {lat.mean:.0f} ms mean (p95 {lat.p95:.0f}); late responses (after the peak) {late}"
        )


def _vlm_latency(env, n_seeds: int, delays: list[float]) -> None:
    dt = env.control_dt
    print(f"\nVLM L2 (oracle server, simulated delay), sudden hand motion, seeds 0..{n_seeds - 1}:")
    print(
        f"  {'delay (s)':>9s}  {'responded':>9s}  {'trigger → avoidance ms (min/mean/max)':<38s}  resumed  "
        "risk frame sent"
    )
    source = CameraFrameSource(env.model, ("global",), 64, 64)
    for delay in delays:
        trials = [vlm_dart_trial(env, source, delay, seed) for seed in range(n_seeds)]
        ms = [t.latency_ticks * dt * 1e3 for t in trials if t.latency_ticks is not None]
        resumed = sum(t.resumed for t in trials if t.latency_ticks is not None)
        sent = sum(t.risk_frame_sent for t in trials)
        span = f"{min(ms):.0f} / {np.mean(ms):.0f} / {max(ms):.0f}" if ms else "-"
        counts = f"{resumed}/{n_seeds}      {sent}/{n_seeds}"
        print(f"  {delay:9.2f}  {len(ms):>4d}/{n_seeds:<4d}  {span:<38s}  {counts}")
    source.close()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=5, help="seeds per latency scenario")
    parser.add_argument("--trials", type=int, default=20, help="blind-zone trials per condition (>= 20)")
    parser.add_argument(
        "--vlm-delays", type=float, nargs="*", default=[0.1, 0.25, 0.5, 1.0], help="oracle VLM delays (s)"
    )
    parser.add_argument("--only-vlm", action="store_true", help="run the VLM section only")
    args = parser.parse_args()
    print(f"safety_sim on {platform.processor() or platform.machine()}, python {platform.python_version()}")
    start = time.perf_counter()
    env = sc.make_env()
    if not args.only_vlm:
        _latencies(env, args.seeds)
        _walking_spike(args.seeds)
        _blind_zone(env, args.trials)
    if args.vlm_delays:
        _vlm_latency(env, args.seeds, args.vlm_delays)
    env.close()
    print(f"\n(total {time.perf_counter() - start:.0f} s wall)")


if __name__ == "__main__":
    main()
