"""The Rerun recording of a deployment, on the simulation-time timeline (``sim_time``, ``step``).

Entities (besides :class:`~roboassist_vla.viz.RolloutLogger`'s ``cameras/<name>``, ``robot/joints``,
``robot/base``): ``safety/l1/{clearance_m,alpha}`` (d_t, α), ``safety/l3/latched`` and
``safety/events``; ``skills/timeline`` (each skill's start and outcome) and ``skills/running``;
``agent/U/<node>`` (1 confirmed, 0 not) and ``agent/U/text`` (each node's status and evidence);
``agent/R/text`` (each task's σ and gate) and ``agent/R/executing``; ``agent/kstar`` (every planning
call: trigger, k*, retained and regenerated counts); ``deliveries`` (each counted delivery).
Cameras are rendered every ``rerun.every_s`` simulated seconds; the rest is logged at that rate or
when it changes.
"""

from __future__ import annotations

import numpy as np

from roboassist_vla.runtime.deployment import Deployment
from roboassist_vla.runtime.deployment_config import RerunConfig
from roboassist_vla.sim.rendering import CameraRenderer, RenderConfig
from roboassist_vla.viz import RolloutLogger


class DeployRecorder:
    """``on_step`` hook of a :class:`~roboassist_vla.runtime.deployment.Deployment` writing to ``logger``."""

    def __init__(self, logger: RolloutLogger, cfg: RerunConfig) -> None:
        self.logger = logger
        self.cfg = cfg
        self.renderer: CameraRenderer | None = None
        self.next_frame = 0.0
        self.frames = 0
        self.trail: list[tuple[float, float, float]] = []
        self._timeline_seen = 0
        self._planning_seen = 0
        self._deliveries_seen = 0
        self._latched = False
        self._u_text = self._r_text = ""

    def __call__(self, dep: Deployment) -> None:
        env, log = dep.env, self.logger
        t = env.time
        log.set_time(t, dep.step_count)
        self._events(dep)
        if t < self.next_frame:
            return
        self.next_frame = t + self.cfg.every_s
        if self.cfg.cameras:
            if self.renderer is None:
                self.renderer = CameraRenderer(env.model, RenderConfig(self.cfg.width, self.cfg.height))
            log.log_images({c: self.renderer.rgb(env.data, c) for c in self.cfg.cameras})
            self.frames += 1
        joints = env.scene.robot.body_joints
        log.log_joints(joints, env.data.qpos[[env.model.joint(j).qposadr[0] for j in joints]])
        x, y, _ = env.base_pose()
        self.trail.append((float(x), float(y), 0.02))
        log.log_base(np.asarray(self.trail))
        s = dep.safety.sample
        log.log_scalar("safety/l1/clearance_m", s.clearance_m)
        log.log_scalar("safety/l1/alpha", s.alpha)
        log.log_scalar("safety/l3/latched", float(s.latched))
        self._tracks(dep)

    def _events(self, dep: Deployment) -> None:
        log = self.logger
        timeline = dep.executor.timeline
        for rec in timeline[self._timeline_seen :]:
            level = "INFO" if rec.status == "completed" else "WARN"
            log.log_event("skills/timeline", f"{rec.skill} {rec.params}: {rec.status} ({rec.detail})", level)
        self._timeline_seen = len(timeline)
        running = dep.executor.task
        if self._changed(running):
            log.log_event("skills/running", running.skill if running else "idle")
        history = getattr(dep.state, "history", ())
        calls = [h for h in history if type(h).__name__ == "PlanningCall"]
        for call in calls[self._planning_seen :]:
            log.log_event("agent/kstar", f"{call.trigger}: k*={call.k_star}, retained {call.retained}, "
                                         f"regenerated {call.regenerated}, {call.tokens} tokens")  # fmt: skip
        self._planning_seen = len(calls)
        for obj, mode, t in [(d.object, d.mode, d.time) for d in dep.env.deliveries][self._deliveries_seen :]:
            log.log_event("deliveries", f"{obj} delivered ({mode}) at {t:.1f} s")
        self._deliveries_seen = len(dep.env.deliveries)
        latched = dep.safety.latched
        if latched != self._latched:
            text = f"L3 latched: {dep.safety.sample.reason}" if latched else "L3 released (operator reset)"
            log.log_event("safety/events", text, "ERROR" if latched else "INFO")
            self._latched = latched

    def _changed(self, running: object) -> bool:
        key = getattr(running, "task_id", None)
        changed = key != getattr(self, "_running_key", "unset")
        self._running_key = key
        return changed

    def _tracks(self, dep: Deployment) -> None:
        state, log = dep.state, self.logger
        track = getattr(state, "track", None)
        if track is not None:
            for node in track.nodes:
                log.log_scalar(f"agent/U/{node.node_id}", float(node.confirmed))
            text = "; ".join(f"{n.node_id}: {'confirmed' if n.confirmed else 'unconfirmed'} "
                             f"({len(n.evidence)} evidence)" for n in track.nodes)  # fmt: skip
            if text != self._u_text:
                log.log_event("agent/U/text", text)
                self._u_text = text
        tasks = getattr(state, "tasks", ())
        phi = getattr(state, "phi", None)
        text = "; ".join(
            f"{t.task_id} {t.skill} {t.status.value}"
            + (
                f" gate={'open' if phi.g(t.task_id, track) else 'closed'}"
                if phi is not None and track is not None
                else ""
            )
            for t in tasks
            if t.status.unfinished
        )
        if text != self._r_text:
            log.log_event("agent/R/text", text or "(empty)")
            self._r_text = text
        log.log_scalar("agent/R/executing", float(any(t.status.value == "executing" for t in tasks)))

    def close(self) -> None:
        if self.renderer is not None:
            self.renderer.close()
