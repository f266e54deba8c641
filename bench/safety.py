"""Safety-core benchmark: per-tick cost of the L3 supervisor and the arbiter, trigger → latched-stop latency.

Run: ``.venv/bin/python bench/safety.py`` (pure Python + numpy, CPU only). Targets: ≤ 50 µs per
tick for supervisor and arbiter together; trigger → latched stop ≤ 1 control tick (20 ms at 50 Hz;
the paper measured 20.11 ms on hardware for its force path).

``--baseline REV`` also measures the per-tick costs of the safety package at git revision REV (checked
out into a temporary worktree, measured by this same script in a subprocess, alternating with the
current tree) and prints both with their ratio: the machine's load changes over minutes, so only
ratios measured side by side in one run mean anything.
"""

from __future__ import annotations

import argparse
import gc
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

if os.environ.get("SAFETY_BENCH_TREE"):  # measuring another revision's package (--baseline)
    sys.path.insert(0, os.environ["SAFETY_BENCH_TREE"])

import numpy as np

from roboassist_vla.safety import (
    BaseVelocity,
    BodyRegion,
    Disc,
    HandoverRegulator,
    Layer,
    MotionCommand,
    NavigationConfig,
    NavigationRegulator,
    OrientedBox,
    Proprioception,
    ProtectedRegion,
    RuntimeSupervisor,
    SafetyArbiter,
    SupervisorConfig,
    fault_injection,
)
from roboassist_vla.safety.interaction_monitor import Assessment, Label

N_JOINTS = 29  # G1: legs 12, waist 3, arms 14
LINK_REGIONS = (BodyRegion.HAND,) * 4 + (
    BodyRegion.ARM,
) * 4  # both hands (palm, fingers), both arms (fore, upper)
QD_LIMITS = np.full(N_JOINTS, 20.0)
CONTROL_HZ = 50.0
TICKS = 20_000


def _time_per_call(fn: Callable[[int], object], n: int = TICKS) -> tuple[float, float, float]:
    """Median and 99th percentile of single calls, and the best mean over 10 batches, in µs.

    ``fn`` gets a tick counter that keeps increasing over both passes (the regulators refuse time
    running backwards); it indexes its input data modulo ``n``. The objects alive before the
    measurement (input data, logs) are moved out of the collector's generations, as a long-running
    control loop would do with its setup, so the numbers measure the tick and not GC scans.
    """
    gc.collect()
    gc.freeze()
    samples = np.empty(n)
    for i in range(n):
        start = time.perf_counter_ns()
        fn(i)
        samples[i] = time.perf_counter_ns() - start
    batch, means = n // 10, []
    for b in range(10):
        start = time.perf_counter_ns()
        for i in range(n + b * batch, n + (b + 1) * batch):
            fn(i)
        means.append((time.perf_counter_ns() - start) / batch)
    return float(np.median(samples)) / 1e3, float(np.percentile(samples, 99)) / 1e3, min(means) / 1e3


def _supervisor() -> RuntimeSupervisor:
    return RuntimeSupervisor(SupervisorConfig(control_rate_hz=CONTROL_HZ), QD_LIMITS, LINK_REGIONS)


def measure_costs() -> dict[str, tuple[float, float, float]]:
    """Per-tick costs (µs: median, p99, best batch mean) of each safety stage, by name."""
    # Nominal motion (no anomaly, the every-tick path): smooth joint velocities of 1 rad/s at
    # 0.2-1 Hz with sensor noise, light contact forces.
    rng = np.random.default_rng(0)
    t = np.arange(TICKS)[:, None] / CONTROL_HZ
    freq, phase = rng.uniform(0.2, 1.0, N_JOINTS), rng.uniform(0, 2 * np.pi, N_JOINTS)
    qd = np.sin(2 * np.pi * freq * t + phase) + rng.normal(0.0, 0.02, (TICKS, N_JOINTS))
    q = -np.cos(2 * np.pi * freq * t + phase) / (2 * np.pi * freq)
    forces = np.abs(rng.normal(20.0, 5.0, (TICKS, len(LINK_REGIONS))))
    proprio = [Proprioception(i / CONTROL_HZ, qd[i], forces[i], q[i]) for i in range(TICKS)]
    supervisor = _supervisor()
    if any(supervisor.step(p).latched for p in proprio):
        raise RuntimeError(
            "the nominal benchmark signal latched the supervisor; it must measure the every-tick path"
        )
    sup_cost = _time_per_call(lambda i: supervisor.step(proprio[i % TICKS]))

    region = ProtectedRegion(
        (OrientedBox(np.array([3.0, 0.0]), np.array([1.0, 0.4])), Disc(np.array([3.0, 0.8]), 0.35))
    )
    arbiter = SafetyArbiter(NavigationRegulator.from_config(NavigationConfig()))
    walk = MotionCommand(base=BaseVelocity(0.4, 0.0, 0.1), hand_targets=np.zeros(7))  # transport
    positions = np.column_stack([np.linspace(0.0, 1.5, TICKS), np.zeros(TICKS)])
    clearances = [region.clearance(p) for p in positions]
    status = supervisor.step(proprio[0])
    arb_cost = _time_per_call(
        lambda i: arbiter.arbitrate(i / CONTROL_HZ, walk, status, None, clearances[i % TICKS])
    )
    clr_cost = _time_per_call(lambda i: region.clearance(positions[i % TICKS]))

    handover = HandoverRegulator()
    handover_cmd = MotionCommand(arm_targets=np.zeros(7), handover_nominal=True)
    safe = [Assessment(Label.SAFE, 0.9, 0.0, i / CONTROL_HZ, "bench") for i in range(2 * TICKS)]

    def handover_tick(i: int) -> None:
        decision = handover.step(i / CONTROL_HZ, safe[i] if i % 10 else None)
        arbiter.arbitrate(i / CONTROL_HZ, handover_cmd, status, decision, 5.0)

    l2_cost = _time_per_call(handover_tick)

    def full_tick_along(path: np.ndarray) -> Callable[[int], None]:
        """Supervisor + clearance + arbiter for a pelvis moving along ``path`` (TICKS × 2, m)."""

        def tick(i: int) -> None:
            s = supervisor.step(proprio[i % TICKS])
            arbiter.arbitrate(i / CONTROL_HZ, walk, s, None, region.clearance(path[i % TICKS]))

        return tick

    full_cost = _time_per_call(full_tick_along(positions))

    # L1 scaling the base command on every tick (d = 0.5 m, inside the slow-down band): each
    # tick builds the regulated command and logs an intervention, the arbiter's costliest path.
    beside = np.column_stack([np.full(TICKS, 1.5), np.linspace(-0.3, 0.3, TICKS)])  # 0.5 m off the box face
    arb_near_cost = _time_per_call(lambda i: arbiter.arbitrate(i / CONTROL_HZ, walk, status, None, 0.5))

    full_near_cost = _time_per_call(full_tick_along(beside))
    return {
        "L3 supervisor step (3 detectors + latch)": sup_cost,
        "arbiter, walking towards Ω_op (d 2.0 → 0.5 m)": arb_cost,
        "arbiter, L1 scaling every tick (d = 0.5 m)": arb_near_cost,
        "clearance, 2-shape Ω_op": clr_cost,
        "L2 handover regulator step + arbiter": l2_cost,
        "supervisor + clearance + arbiter": full_cost,
        "the same, L1 scaling every tick": full_near_cost,
    }


def _print_costs(costs: dict[str, tuple[float, float, float]]) -> None:
    print(
        f"per-tick cost, {TICKS} ticks (µs: median / p99 / best batch mean), "
        f"{N_JOINTS} joints, {len(LINK_REGIONS)} links:"
    )
    for name, cost in costs.items():
        flag = "" if cost[0] <= 50.0 else "  (median above the 50 µs target)"
        print(f"  {name:<48s} {cost[0]:7.2f} / {cost[1]:7.2f} / {cost[2]:7.2f}{flag}")


def _costs_in_subprocess(tree: Path | None) -> dict[str, tuple[float, float, float]]:
    env = dict(os.environ, SAFETY_BENCH_TREE=str(tree) if tree else "")
    out = subprocess.run(
        [sys.executable, __file__, "--costs-json"], env=env, check=True, capture_output=True, text=True
    ).stdout
    return {k: tuple(v) for k, v in json.loads(out).items()}


def compare_with(revision: str, rounds: int = 2) -> None:
    """Median per-tick costs of this tree and of ``revision``, alternating, with their ratio."""
    repo = Path(__file__).resolve().parents[1]
    with tempfile.TemporaryDirectory() as tmp:
        tree = Path(tmp) / "baseline"
        subprocess.run(
            ["git", "-C", str(repo), "worktree", "add", "--detach", "-q", str(tree), revision], check=True
        )
        try:
            runs: dict[str, list[dict]] = {"current": [], "baseline": []}
            for _ in range(rounds):
                runs["baseline"].append(_costs_in_subprocess(tree))
                runs["current"].append(_costs_in_subprocess(None))
        finally:
            subprocess.run(["git", "-C", str(repo), "worktree", "remove", "--force", str(tree)], check=True)
    print(f"median per-tick cost (µs), best of {rounds} alternating runs, baseline = {revision}:")
    print(f"  {'':<48s} {'baseline':>9s} {'current':>9s} {'ratio':>7s}")
    for name in runs["current"][0]:
        if name not in runs["baseline"][0]:
            continue
        base = min(r[name][0] for r in runs["baseline"])
        now = min(r[name][0] for r in runs["current"])
        print(f"  {name:<48s} {base:9.2f} {now:9.2f} {base / now:6.2f}×")


OSC = SupervisorConfig()


def bench_latency() -> None:
    n = 80
    fi = fault_injection
    traces = {
        "force spike 150 N on hand (> 140 N, persistence 2)": fi.force_spike(n, 8, 0, 20, 10, 150.0),
        "force spike 400 N on arm (> 300 N transient)": fi.force_spike(n, 8, 5, 20, 1, 400.0),
        "joint-velocity burst 25 rad/s (> 20 rad/s)": fi.joint_velocity_burst(n, N_JOINTS, 17, 20, 3, 25.0),
        "blind-zone contact, 0→250 N in 5 ticks (arm)": fi.blind_zone_contact(n, 8, 6, 20, 250.0, 5),
        f"oscillation 8 Hz, 1.5 rad/s ({OSC.oscillation_min_sign_changes} changes / "
        f"{OSC.oscillation_window_ticks} ticks)": fi.oscillation(n, N_JOINTS, 3, 20, 50, 1.5, 8.0),
    }
    force_kinds = (fi.FaultKind.FORCE_SPIKE, fi.FaultKind.BLIND_ZONE_CONTACT)
    print(f"trigger → latched stop (HOLD out of the arbiter), control rate {CONTROL_HZ:.0f} Hz:")
    for name, trace in traces.items():
        supervisor = _supervisor()
        arbiter = SafetyArbiter(NavigationRegulator.from_config(NavigationConfig()))
        walk = MotionCommand(base=BaseVelocity(0.3, 0.0, 0.0))
        stopped_at = None
        for t in range(trace.n_ticks):
            is_force = trace.kind in force_kinds
            qd = np.zeros(N_JOINTS) if is_force else trace.values[t]
            forces = trace.values[t] if is_force else np.zeros(len(LINK_REGIONS))
            status = supervisor.step(Proprioception(t / CONTROL_HZ, qd, forces))
            out = arbiter.arbitrate(t / CONTROL_HZ, walk, status, None, 5.0)
            if out.command.hold and stopped_at is None:
                stopped_at = t
        response = arbiter.log.response_time_s(trace.trigger_time_s, Layer.L3_SUPERVISOR)
        if stopped_at is None or response is None:
            raise RuntimeError(f"{name}: the supervisor never latched")
        ticks = stopped_at - trace.trigger_tick
        print(
            f"  {name:<52s} {ticks} tick(s) = {1e3 * ticks / CONTROL_HZ:5.1f} ms "
            f"(log: {1e3 * response:5.1f} ms)"
        )


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--baseline", metavar="REV", help="also measure the safety package at git REV")
    parser.add_argument("--costs-json", action="store_true", help=argparse.SUPPRESS)  # subprocess mode
    args = parser.parse_args()
    if args.costs_json:
        print(json.dumps(measure_costs()))
        sys.exit(0)
    print(
        f"python {platform.python_version()}, numpy {np.__version__}, "
        f"{platform.processor() or platform.machine()}"
    )
    _print_costs(measure_costs())
    bench_latency()
    if args.baseline:
        compare_with(args.baseline)
