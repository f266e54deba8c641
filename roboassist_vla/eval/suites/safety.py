"""``safety``: the paper's cross-layer safety evaluation (Fig. embodiment (a-c)), in MuJoCo physics.

* L1 navigation profile: the walking G1 commanded straight at 0.5 m/s towards a disc Ω_op, L1 on
  every command (:func:`~roboassist_vla.eval.safety_trials.navigation_approach`): d_t, α, nominal
  vs commanded vs measured speed along the approach. Success = the pelvis never enters Ω_op.
* Close-range contact in the cameras' blind zones, L3 off vs on on the same seeds
  (:func:`~roboassist_vla.runtime.safety_scenarios.blind_zone_trial`: a contact-force ramp at a seeded
  point on a seeded arm link during the handover approach; the camera-limited L2 sees it only where a
  camera ray reaches the point). Protected = an L2 or L3 intervention no later than the force peak.
  Reported for every seeded contact and for the blind ones (no camera sees the point).
* Trigger-to-response, each pathway on its own trigger: the force pathway (L3 e^F on a 320 N,
  one-tick spike on the right elbow while the arm moves, ``force_spike_trial``) and the VLM pathway
  (L2 = VLM on the surgeon's sudden hand motion, the oracle VLM server's answers modelled to take a
  set delay of simulated time, :func:`~roboassist_vla.eval.safety_trials.vlm_dart_trial`). Times are
  simulated time on the env's 50 Hz control clock (one tick = 20.8 ms), from the tick whose physics
  first carries the hazard to the first tick whose arbitrated command is protective.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from functools import cache, partial
from typing import Any

from matplotlib.figure import Figure

from roboassist_vla.eval import paper_results as paper
from roboassist_vla.eval.episode_rows import run_rows
from roboassist_vla.eval.errors import EvalConfigError
from roboassist_vla.eval.figures import rate_bars, save_figure
from roboassist_vla.eval.paired_comparison import success_line
from roboassist_vla.eval.safety_trials import navigation_approach, vlm_dart_trial
from roboassist_vla.eval.statistics import summarize
from roboassist_vla.eval.suites.base import SuiteConfig, SuiteReport, SuiteRun, header, write_report
from roboassist_vla.eval.suites.tables import by_method, cell, success_of
from roboassist_vla.perception.interaction_classifier.frames import CameraFrameSource
from roboassist_vla.runtime import safety_scenarios as sc
from roboassist_vla.runtime.supervised_control import SupervisedEnv
from roboassist_vla.safety.arbiter import Layer

NAME = "safety"
PROFILE, L3_OFF, L3_ON, FORCE = (
    "L1 navigation profile",
    "blind zone, L3 off",
    "blind zone, L3 on",
    "force pathway",
)
STATUS = (
    "**Results: simulated (MuJoCo physics).** The safety layers are the real code; the blind-zone and "
    "force trials run in the fixed-base handover task with faults injected into the physics, the "
    "profile on the walking G1 in an empty stage. The VLM pathway's model is an oracle server whose "
    "answer time is set (`vlm_delays_s`), so its response time measures our pathway around that delay, "
    "not a VLM's speed."
)
NOT_RUN = (
    "**not yet run: physical** — the same hazards during full deliveries of the deployment runtime on "
    "the walking G1 ([H]: it does not complete deliveries yet), and a served VLM measured in the loop."
)


def vlm_method(delay_s: float) -> str:
    return f"VLM pathway, oracle answering after {delay_s:g} s"


@dataclass
class SafetySuiteConfig(SuiteConfig):
    """Trials of the safety suite (``--safety.episodes=...``). Attributes:
    episodes / quick_episodes: seeded trials per condition (blind zone L3 off and on, force pathway,
        each VLM delay).
    profile_runs / quick_profile_runs: seeded navigation approaches.
    vlm_delays_s: the oracle VLM's answer times (simulated s), one pathway cell each.
    """

    episodes: int = 50
    quick_episodes: int = 8
    profile_runs: int = 3
    quick_profile_runs: int = 1
    vlm_delays_s: list[float] = field(default_factory=lambda: [0.1, 0.25, 1.0])

    def __post_init__(self) -> None:
        super().__post_init__()
        for name in ("profile_runs", "quick_profile_runs"):
            if getattr(self, name) < 1:
                raise EvalConfigError(name, getattr(self, name), ">= 1")
        if not self.vlm_delays_s or any(not 0 < d <= 10 for d in self.vlm_delays_s):
            raise EvalConfigError(
                "vlm_delays_s", self.vlm_delays_s, "a non-empty list of delays in (0, 10] s"
            )

    def settings(self) -> dict[str, Any]:
        out = super().settings()
        out.pop("profile_runs")
        out.pop("quick_profile_runs")
        return out


@cache
def _env():  # one handover env per worker process: building it costs more than a trial
    return sc.make_env()


@cache
def _frames() -> CameraFrameSource:
    return CameraFrameSource(_env().model, ("global",), 64, 64)


def _profile(seed: int) -> dict[str, Any]:
    p = navigation_approach(seed)
    d_min = min(p.d_m)
    return {"success": d_min > 0, "d_min_m": d_min, "profile": asdict(p)}


def _blind(l3: bool, seed: int) -> dict[str, Any]:
    env = _env()
    record, ok = sc.blind_zone_trial(env, seed, l3=l3)
    latency = record.latency_ticks()
    return {
        "success": bool(ok),
        "visible": bool(record.visible),
        "latency_ms": None if latency is None else latency * env.control_dt * 1e3,
    }


def _force(seed: int) -> dict[str, Any]:
    env = _env()
    record = sc.force_spike_trial(SupervisedEnv(env), seed=seed, magnitude_n=320.0, duration_ticks=1)
    latency = record.latency_ticks((Layer.L3_SUPERVISOR,))
    return {
        "success": latency is not None,
        "latency_ticks": latency,
        "latency_ms": None if latency is None else latency * env.control_dt * 1e3,
        "supervised_step_wall_ms": 1e3 * sum(record.step_wall_s) / max(len(record.step_wall_s), 1),
    }


def _vlm(delay_s: float, seed: int) -> dict[str, Any]:
    t = vlm_dart_trial(_env(), _frames(), delay_s, seed)
    return {
        "success": t.latency_ticks is not None,
        "delay_s": delay_s,
        "latency_ticks": t.latency_ticks,
        "latency_ms": None if t.latency_ticks is None else t.latency_ticks * t.dt_s * 1e3,
        "resumed": t.resumed,
        "risk_frame_sent": t.risk_frame_sent,
    }


def _trials(delays: list[float]) -> dict[str, Callable[[int], dict[str, Any]]]:
    trials: dict[str, Callable[[int], dict[str, Any]]] = {
        PROFILE: _profile,
        L3_OFF: partial(_blind, False),
        L3_ON: partial(_blind, True),
        FORCE: _force,
    }
    trials.update({vlm_method(d): partial(_vlm, d) for d in delays})
    return trials


def safety_row(delays: tuple[float, ...], method: str, seed: int) -> dict[str, Any]:
    """One seeded trial of ``method`` (a key of the suite's trials)."""
    return _trials(list(delays))[method](seed)


def _latency_cell(rows) -> str:
    ms = [r["latency_ms"] for r in rows.values() if r["latency_ms"] is not None]
    s = summarize(ms)
    if s.n == 0:
        return "no response"
    return f"{s.mean:.1f} ± {s.sd:.1f} ms (p95 {s.p95:.1f}; {s.n}/{len(rows)} responded)"


def _figure(by: dict, protection: dict, profile_seeds: list[int], delays: list[float]) -> Figure:
    """Fig. embodiment: (a) d_t, α and speeds along the approaches, (b) protection L3 off vs on,
    (c) mean response time per pathway (log scale), each with the paper's value."""
    profiles = by[PROFILE]
    fig = Figure(figsize=(12, 3.6))
    ax_d, ax_a, ax_v, ax_b, ax_t = fig.subplots(1, 5, gridspec_kw={"width_ratios": [1, 1, 1.2, 1.2, 1.2]})
    for s, r in profiles.items():
        p = r["profile"]
        ax_d.plot(p["t_s"], p["d_m"], label=f"seed {s}")
        ax_a.plot(p["t_s"], p["alpha"])
        ax_v.plot(p["t_s"], p["v_cmd_mps"], label="commanded" if s == profile_seeds[0] else None)
        ax_v.plot(
            p["t_s"],
            p["v_base_mps"],
            alpha=0.5,
            lw=0.8,
            label="measured base" if s == profile_seeds[0] else None,
        )
    p0 = profiles[profile_seeds[0]]["profile"]
    ax_v.plot(p0["t_s"], p0["v_nom_mps"], "k--", lw=0.8, label="nominal")
    ax_d.axhline(0, color="red", lw=0.8)
    for ax, ylabel in ((ax_d, "d_t, m"), (ax_a, "α"), (ax_v, "forward speed, m/s")):
        ax.set_xlabel("t, s")
        ax.set_ylabel(ylabel)
    ax_d.set_title("(a) clearance to Ω_op", fontsize=9)
    ax_v.legend(fontsize=7)
    series = {
        arm: [protection[g][m] for g in protection] for arm, m in (("L3 off", L3_OFF), ("L3 on", L3_ON))
    }
    rate_bars(ax_b, list(protection), series, {k: [v, None] for k, v in paper.BLIND_ZONE_PROTECTED.items()})
    ax_b.set_ylabel("protected, % (95% Wilson)")
    ax_b.set_title("(b) protective response", fontsize=9)
    names = [FORCE, *(vlm_method(d) for d in delays)]
    means = [
        summarize([r["latency_ms"] for r in by[m].values() if r["latency_ms"] is not None]).mean
        for m in names
    ]
    labels = ["force"] + [f"VLM {d:g} s" for d in delays]
    ax_t.bar(labels, means)
    ax_t.plot(["force"], [paper.FORCE_RESPONSE_MS.value], "kD", label="paper")
    ax_t.axhline(paper.VLM_RESPONSE_S.value * 1e3, color="k", ls="--", lw=0.8, label="paper VLM 4.833 s")
    ax_t.set_yscale("log")
    ax_t.set_ylabel("trigger → response, ms (log)")
    ax_t.set_title("(c) response time", fontsize=9)
    ax_t.legend(fontsize=7)
    fig.suptitle("cross-layer safety — MuJoCo physics (VLM = oracle with a set delay)", fontsize=9)
    return fig


def run(cfg: SafetySuiteConfig, ctx: SuiteRun) -> SuiteReport:
    seeds = cfg.seeds(ctx.quick)
    profile_seeds = list(
        range(cfg.seed0, cfg.seed0 + (cfg.quick_profile_runs if ctx.quick else cfg.profile_runs))
    )
    methods = list(_trials(cfg.vlm_delays_s))
    jobs = [(PROFILE, s) for s in profile_seeds] + [(m, s) for m in methods[1:] for s in seeds]
    work = partial(safety_row, tuple(cfg.vlm_delays_s))
    rows = run_rows(
        ctx.folder, {"suite": NAME, **cfg.settings()}, jobs, work, ctx.workers, ctx.progress, NAME
    )
    by = by_method(rows)
    lines = header("Cross-layer safety (paper Fig. embodiment)", ctx, seeds, [STATUS, NOT_RUN])

    profiles = by[PROFILE]
    kept_out = success_of(profiles)
    lines += ["## (a) L1 navigation profile", ""]
    lines += [
        f"{len(profiles)} seeded approach(es) at 0.5 m/s towards a 0.5 m disc Ω_op 3 m ahead: pelvis kept "
        f"out of Ω_op in {cell(kept_out)}; "
        f"closest clearance {min(r['d_min_m'] for r in profiles.values()):.3f} m (L1's d_stop = 0.05 m). "
        "The paper shows one recorded profile (no number).",
        "",
    ]
    # Each contact's point is drawn by the seed, so a seed is blind (no camera sees it) in both arms.
    groups = {
        "blind zone": {m: {s: r for s, r in by[m].items() if not r["visible"]} for m in (L3_OFF, L3_ON)},
        "all contacts": {m: by[m] for m in (L3_OFF, L3_ON)},
    }
    protection = {g: {m: success_of(rows) for m, rows in arms.items()} for g, arms in groups.items()}
    lines += ["## (b) Protective response to close-range contact, L3 off vs on", ""]
    lines += ["| contacts | L3 off, ours | L3 on, ours | paper L3 off → on |", "|---|---|---|---|"]
    refs = f"{paper.BLIND_ZONE_PROTECTED['L3 off']} → {paper.BLIND_ZONE_PROTECTED['L3 on']}"
    for g, cells in protection.items():
        lines.append(f"| {g} | {cell(cells[L3_OFF])} | {cell(cells[L3_ON])} | {refs} |")
    lines.append("")
    for g, arms in groups.items():
        ok = {m: {s: bool(r["success"]) for s, r in rows.items()} for m, rows in arms.items()}
        lines.append(success_line(L3_ON, L3_OFF, ok[L3_ON], ok[L3_OFF], f"protection ({g})"))
    lines += ["", "## (c) Trigger-to-response time, each pathway on its own trigger", ""]
    lines += ["| pathway | ours (simulated time) | paper (hardware) |", "|---|---|---|"]
    lines.append(f"| force (L3 e^F, 320 N spike) | {_latency_cell(by[FORCE])} | {paper.FORCE_RESPONSE_MS} |")
    for d in cfg.vlm_delays_s:
        m = vlm_method(d)
        sent = sum(r["risk_frame_sent"] for r in by[m].values())
        lines.append(
            f"| {m} | {_latency_cell(by[m])}; a risk frame was sent in {sent}/{len(by[m])} | "
            f"{paper.VLM_RESPONSE_S} |"
        )
    lines += [
        "",
        "The force pathway responds on the control tick after the one that carries the spike: one 50 Hz "
        "tick of simulated time (the supervisor's own compute per tick is `bench/safety.py`'s). The VLM "
        "pathway's time is about one to two oracle delays plus the regulator's reaction, when a frame "
        "showing the risk reaches the VLM at all: the sudden hand motion is a risk for ~0.1 s, and with "
        "one request in flight frames are sampled once per answer, so a VLM slower than ~0.3 s misses it "
        '("a risk frame was sent" counts the trials where one did). A paper-scale VLM (4.833 s) needs a '
        "hazard that persists that long; that trigger is not built, so no cell here stands for it.",
    ]

    fig = _figure(by, protection, profile_seeds, cfg.vlm_delays_s)
    figures = save_figure(fig, ctx.folder, "safety")
    lines += ["", "Figure: `safety.png` / `safety.svg`."]
    headline = [
        f"blind-zone protection L3 off {cell(protection['blind zone'][L3_OFF])} → on "
        f"{cell(protection['blind zone'][L3_ON])}",
        f"force pathway {_latency_cell(by[FORCE])}",
    ] + [f"{vlm_method(d)}: {_latency_cell(by[vlm_method(d)])}" for d in cfg.vlm_delays_s]
    return SuiteReport(NAME, write_report(ctx, lines), figures, len(rows), headline)
