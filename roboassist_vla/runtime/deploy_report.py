"""``report.md`` of a deployment: outcome by the paper's definition, planning, safety, skills, timing."""

from __future__ import annotations

from collections import Counter

import numpy as np

from roboassist_vla.runtime.deployment import DeploymentResult

# What this runtime does not do yet; printed in every report so that no reader mistakes it for done.
MISSING = (
    "a procedure that always completes within its budget (`bench/deploy.py`, seeds 0-19: 4/20; in the "
    "others the handover arm stalls short of the surgeon's palm, L3 latches (e^O, e^F) and holds the "
    "robot, the gauze's edge rake fails, or the instrument falls as the handover's arm starts)",
    "an instrument handover whose arm keeps its grip: from the lateral pinch's carry posture (wrist roll at "
    "its -1.97 rad limit) the IK swings the arm to another branch in the first 0.3 s and the instrument "
    "falls (traced on seed 7)",
    "a per-skill instrument handover as good as before the instrument's stiff contact (palm start, "
    "seeds 0-29: still held at the end 29/30 -> 22/30); the deployment's carry needs it",
    "learned skills by default: `--skills.source=learned` runs the shipped experts, most of them below "
    "90% in their own envs, so the default is the scripted experts",
    "two-hand place and handover (drape, box) in the deployment: the scripted experts (handover 50/50 "
    "each per skill) need the per-skill env's two-hand held start and the surgeon's two-hand receipt; "
    "the skill fails with that reason",
    "left-hand manipulation: the experts use the right hand (the planner is given only that hand)",
)


def _channels(r: DeploymentResult) -> list[str]:
    """Which channels of s_t come from where (the report says what is privileged)."""
    voice = "- voice: text, as a speech recognizer delivers it"
    if r.cfg.perception != "camera":
        return [
            "- privileged: the world state s_t (robot place, hand contents, object sites, deliveries) and "
            "the surgeon's visual events come from the simulation's state (`--perception=privileged`, the "
            "ablation)",
            voice,
        ]
    agree = r.perception_agreement
    reads = sum(agree.values())
    ms = r.perception_update_ms
    timing = "no inventory update"
    if ms:
        p50, p95 = np.percentile(ms, [50, 95])
        timing = f"{len(ms)} inventory updates, {p50:.0f} ms median, {p95:.0f} ms p95"
    return [
        "- cameras: the object sites (which table or handover slot each object lies on) from the head and "
        f"global RGB-D frames through the table inventory and memory M_t ({timing}); against the "
        f"privileged reading over {reads} object reads: "
        + (", ".join(f"{k} {v}" for k, v in sorted(agree.items())) or "none"),
        "- privileged: the robot's place (localisation), the hand contents (hand contacts and lift, as "
        "tactile sensing would give them), deliveries (the env's predicate) and the surgeon's visual events",
        voice,
    ]


def _fmt_s(x: float | None) -> str:
    return "n/a" if x is None else f"{x * 1e3:.1f} ms"


def report_markdown(r: DeploymentResult) -> str:
    cfg = r.cfg
    lines = [
        f"# RoboAssist deployment: {r.procedure.procedure_id}, seed {cfg.seed}",
        "",
        f"planner `{cfg.method}` (backend `{cfg.backend.type}`), skills `{cfg.skills.source}`, "
        f"base `{cfg.base}`, perception `{cfg.perception}`, L2 monitor `{cfg.monitor}` "
        + ("(in the loop during every handover)" if cfg.l2 else "(off: --l2=false)"),
        "",
        f"## Outcome: {'SUCCESS' if r.success else 'FAILURE'}",
        "",
        "Success (the paper's definition): every required delivery made, in the required order after the "
        "update, within the task budget, with no unplanned assistance (nothing delivered that is not "
        "required or before its gating event truly happened).",
        "",
        f"- required order (after updates): {', '.join(r.required) or '-'}",
        "- deliveries: "
        + (", ".join(f"{o} ({m}, {t:.1f} s)" for o, m, t in r.deliveries) if r.deliveries else "none"),
    ]
    if not r.success:
        lines.append(f"- failure: {r.failure}")
    if r.aborted:
        lines.append(f"- the agent gave up: {r.aborted}")
    lines += [
        f"- simulated {r.sim_time_s:.1f} s of a {r.budget_s:.0f} s budget in {r.wall_time_s:.1f} s wall "
        f"(real-time factor {r.real_time_factor:.2f}); {r.cycles} decision cycles",
        "",
        "## Request updates and planning",
        "",
    ]
    if not r.updates:
        lines.append("- no request update")
    for u in r.updates:
        lines.append(
            f"- {u.time:.1f} s: order {' > '.join(u.order)}; replanning latency (accepting the update to "
            f"committing the revised queue, wall clock) {_fmt_s(u.latency_s)}; post-update tokens "
            f"{u.tokens_after}"
        )
    triggers = Counter(c.trigger for _, c in r.planning)
    lines.append(
        f"- planning calls: {len(r.planning)} ({', '.join(f'{k} {v}' for k, v in triggers.items()) or '-'}); "
        f"tokens {sum(c.tokens for _, c in r.planning)}"
    )
    lines += [
        "",
        "## Skills",
        "",
        "| start (s) | end (s) | skill | params | outcome | detail |",
        "|---|---|---|---|---|---|",
    ]
    for s in r.timeline:
        params = ", ".join(f"{k}={v}" for k, v in s.params.items())
        lines.append(f"| {s.start:.1f} | {s.end:.1f} | {s.skill} | {params} | {s.status} | {s.detail} |")
    per_skill: dict[str, list[int]] = {}
    for s in r.timeline:
        key = s.skill.split("_")[0] if s.skill.startswith("grasp_") else s.skill
        ok = per_skill.setdefault(key, [0, 0])
        ok[0] += s.status == "completed"
        ok[1] += s.status in ("completed", "failed")
    lines += ["", "per skill (completed / finished): "
              + ", ".join(f"{k} {a}/{b}" for k, (a, b) in per_skill.items())]  # fmt: skip
    lines += [
        "",
        "## Safety",
        "",
        f"- interventions by layer: {', '.join(f'{k} {v}' for k, v in r.interventions.items())}",
        f"- L3 latched {len(r.latches)} time(s)"
        + "".join(f"; at {t:.1f} s ({why})" for t, why in r.latches)
        + f"; operator resets at {list(cfg.operator_reset_s) or 'none'}",
        f"- L2 ({cfg.monitor if cfg.l2 else 'off'}): {r.l2_assessments} assessments during handovers, "
        f"{r.l2_not_nominal_ticks} ticks not NOMINAL; mode changes: "
        + (", ".join(f"{t:.1f} s {mode}" for t, mode, _ in r.l2_modes) or "none"),
        "- L3 runs every tick, L2 during every handover, L1 on every base command (one arbiter, "
        "L3 > L2 > L1)",
        "",
        "## Surgeon (what the speech recognizer delivered)",
        "",
    ]
    lines += [f"- {t:.1f} s: \u201c{u}\u201d" for t, u in r.utterances] or ["- nothing said"]
    lines += [
        "",
        "## Channels",
        "",
        *_channels(r),
        "",
        "## Missing",
        "",
        *[f"- {m}" for m in MISSING],
    ]
    return "\n".join(lines) + "\n"
