"""The simulated surgeon of a deployment: runs the procedure, speaks, is seen, and takes the objects.

The stochastic part is the symbolic simulator's surgeon
(:func:`~roboassist_vla.planner.symbolic_episode.draw_episode`, same seed ⇒ same episode): each
stage's duration (with overruns), whether and how late the completion is said and seen, a false
detection contradicted shortly after, and the time and permutation of one request-order update.
Here it drives the physical world:

- stage k starts when stage k-1 is complete and all of its needs are delivered (the env's predicate);
- evidence arrives as a speech recognizer and an event detector would deliver it: utterance text (one
  of the node's confirmation phrases, said in a seeded paraphrase: "okay, disinfection is done"),
  visual event labels, contradictions ("still disinfecting"), explicit confirmations while waiting;
- the request-order update is an utterance ("the gauze first, then the surgical instrument"), parsed
  back into an :class:`~roboassist_vla.planner.memory.OrderUpdate` by :func:`parse_order`;
- when the robot's handover starts, the surgeon turns and holds the right hand out palm-up
  (``env.set_surgeon_script``), and goes back to work once the env counts the delivery.

Privileged: the visual events come from the surgeon model's ground truth (seeded misses and delays),
not from a detector on frames.
"""

from __future__ import annotations

import heapq
import random
from dataclasses import dataclass, field, replace

from roboassist_vla.envs.workflow import WorkflowEnv
from roboassist_vla.planner.evidence import EvidenceEvent, ExplicitConfirmation, VisualEvent, VoiceUtterance
from roboassist_vla.planner.human_track import Channel
from roboassist_vla.planner.memory import OrderUpdate
from roboassist_vla.planner.symbolic_episode import (
    EpisodeSpec,
    SymbolicEpisodeConfig,
    draw_episode,
    permute_order,
)
from roboassist_vla.planner.vocabulary import OBJECTS
from roboassist_vla.planner.workflow_knowledge import NeedSpec, Procedure, WorkflowKnowledge
from roboassist_vla.sim.scene.surgeon import (
    RECEIVING_ARM,
    Keyframe,
    SurgeonPose,
    SurgeonScript,
    working_script,
)

# How the recognizer hands over a confirmation phrase: said plainly or wrapped in filler words.
PARAPHRASES = ("{}", "okay, {}", "{}, go ahead", "alright, {} now", "{}, thank you")
RETURN_S = 1.5  # the surgeon's hand back to work after taking an object


def restrict(procedure: Procedure, objects: tuple[str, ...]) -> Procedure:
    """``procedure`` with only the needs of ``objects`` (every stage up to the last kept need stays:
    the surgeon still performs them and their gates are unchanged). Empty ``objects``: all needs."""
    if not objects:
        return procedure
    unknown = [o for o in objects if o not in {n.obj for n in procedure.needs}]
    if unknown:
        raise ValueError(f"objects {unknown} are not needs of {procedure.procedure_id}")
    last = max(n.stage_index for n in procedure.needs if n.obj in objects)
    stages = tuple(
        replace(s, needs=tuple(n for n in s.needs if n.obj in objects)) for s in procedure.stages[: last + 1]
    )
    return replace(procedure, stages=stages)


def scaled(procedure: Procedure, factor: float) -> Procedure:
    """Every stage's duration range times ``factor`` (the agent predicts from the same ranges)."""
    stages = tuple(
        replace(s, duration_s=(s.duration_s[0] * factor, s.duration_s[1] * factor)) for s in procedure.stages
    )
    return replace(procedure, stages=stages)


def order_utterance(order: tuple[str, ...]) -> str:
    names = [o.replace("_", " ") for o in order]
    return f"change of plan: the {names[0]} first, then " + ", then ".join(f"the {n}" for n in names[1:])


def parse_order(text: str, time: float) -> OrderUpdate | None:
    """An order update from an utterance naming two or more objects after an order cue, in the
    order they are said ("... the gauze first, then the surgical instrument"); else None."""
    lowered = text.lower()
    if not any(cue in lowered for cue in ("first", "before", "then", "change of plan")):
        return None
    found = sorted((lowered.find(o.replace("_", " ")), o) for o in OBJECTS if o.replace("_", " ") in lowered)
    return OrderUpdate(tuple(o for _, o in found), time) if len(found) >= 2 else None


@dataclass(order=True)
class _Event:
    time: float
    seq: int
    kind: str = field(compare=False)
    payload: object = field(compare=False, default=None)


class SimulatedSurgeon:
    """See the module docstring. Call :meth:`poll` once per decision cycle."""

    def __init__(self, env: WorkflowEnv, procedure: Procedure, seed: int, cfg: SymbolicEpisodeConfig) -> None:
        self.env = env
        self.cfg = cfg
        self.spec: EpisodeSpec = draw_episode(seed, replace(cfg, procedure_id=procedure.procedure_id),
                                              WorkflowKnowledge((procedure,)))  # fmt: skip
        self.procedure = procedure
        self.rng = random.Random(f"utterances-{seed}")
        self.required: list[NeedSpec] = list(procedure.needs)
        self.stage = -1
        self.stage_done: list[float | None] = [None] * len(procedure.stages)
        self.confirmed_at: dict[int, float] = {}
        self.queue: list[_Event] = []
        self._seq = 0
        self.utterances: list[tuple[float, str]] = []
        self.update_time: float | None = None
        self.receiving: str | None = None
        self._returning = False

    # ---------------------------------------------------------------------------- schedule
    def _at(self, time: float, kind: str, payload: object = None) -> None:
        self._seq += 1
        heapq.heappush(self.queue, _Event(time, self._seq, kind, payload))

    def start(self) -> None:
        self._start_stage(0, self.env.time)
        if self.spec.update_at is not None:
            self._at(self.spec.update_at, "order_update")

    def _say(self, phrase: str) -> str:
        return self.rng.choice(PARAPHRASES).format(phrase)

    def _start_stage(self, k: int, time: float) -> None:
        self.stage = k
        if k >= len(self.procedure.stages):
            return
        plan, node = self.spec.stages[k], self.procedure.stages[k].completion
        end = time + plan.duration
        self._at(end, "stage_complete", k)
        if plan.voice_delay is not None:
            self._at(end + plan.voice_delay, "voice", self._say(node.voice_confirm[0]))
        if plan.visual_delay is not None:
            self._at(end + plan.visual_delay, "visual", (node.visual_event, True))
        if plan.false_positive_at is not None:
            t, t2 = time + plan.false_positive_at, time + plan.false_positive_at + plan.contradiction_delay
            if Channel.VISUAL in node.channels:
                self._at(t, "visual", (node.visual_event, True))
                self._at(t2, "visual", (node.visual_event, False))
            else:
                self._at(t, "voice", self._say(node.voice_confirm[0]))
                self._at(t2, "voice", node.voice_contradict[0])

    # --------------------------------------------------------------------------- the truth
    def gate_done(self, node_id: str) -> bool:
        """Whether the surgeon has truly completed the stage that ``node_id`` closes."""
        k = next(i for i, s in enumerate(self.procedure.stages) if s.completion.node_id == node_id)
        return self.stage_done[k] is not None

    def delivered(self) -> list[str]:
        return [d.object for d in self.env.deliveries]

    def _maybe_advance(self, now: float) -> None:
        k = self.stage
        if k < len(self.stage_done) and self.stage_done[k] is not None:
            needs = [n for n in self.required if n.stage_index == k]
            if all(n.obj in self.delivered() for n in needs):
                self._start_stage(k + 1, now)

    @property
    def finished(self) -> bool:
        return all(n.obj in self.delivered() for n in self.required)

    def _order_update(self, now: float) -> tuple[OrderUpdate | None, str | None]:
        """Permute a run of 2-3 undelivered needs of one stage (the symbolic surgeon's rule)."""
        done = set(self.delivered())
        undelivered = [n for n in self.required if n.obj not in done]
        new = permute_order(self.required, undelivered, max(self.stage, 0), len(self.procedure.stages),
                            self.cfg.update_target == "later", self.spec.update_rng_seed)  # fmt: skip
        if new is None:
            return None, None
        self.update_time = now
        text = order_utterance(tuple(n.obj for n in new))
        return parse_order(text, now), text

    # -------------------------------------------------------------------------- per cycle
    def poll(self) -> tuple[tuple[EvidenceEvent, ...], tuple[OrderUpdate, ...]]:
        """Evidence and request updates that arrived since the last poll (and the physical surgeon)."""
        now = self.env.time
        evidence: list[EvidenceEvent] = []
        updates: list[OrderUpdate] = []
        self._maybe_advance(now)
        while self.queue and self.queue[0].time <= now:
            ev = heapq.heappop(self.queue)
            if ev.kind == "stage_complete":
                self.stage_done[int(ev.payload)] = ev.time  # type: ignore[arg-type]
                self.confirmed_at[int(ev.payload)] = ev.time  # type: ignore[arg-type]
            elif ev.kind == "voice":
                evidence.append(VoiceUtterance(str(ev.payload), ev.time))
                self.utterances.append((ev.time, str(ev.payload)))
            elif ev.kind == "visual":
                label, affirms = ev.payload  # type: ignore[misc]
                evidence.append(VisualEvent(label, affirms, ev.time))
            elif ev.kind == "order_update":
                update, text = self._order_update(ev.time)
                if text is not None:
                    self.utterances.append((ev.time, text))
                if update is not None:
                    updates.append(update)
        evidence += self._explicit(now)
        self._maybe_advance(now)
        self._animate(now)
        return tuple(evidence), tuple(updates)

    def _explicit(self, now: float) -> list[EvidenceEvent]:
        """While a completed stage waits for its deliveries, the surgeon confirms it explicitly."""
        k = self.stage
        if k >= len(self.stage_done) or self.stage_done[k] is None:
            return []
        if now - self.confirmed_at[k] < self.cfg.confirm_after_s:
            return []
        self.confirmed_at[k] = now
        node = self.procedure.stages[k].completion
        self.utterances.append((now, f"I'm ready: {node.voice_confirm[0]}"))
        return [ExplicitConfirmation(node.node_id, True, now)]

    # ----------------------------------------------------------------- the physical surgeon
    def on_handover(self, obj: str) -> None:
        """The robot starts handing ``obj`` over: turn to the handover zone, hand out palm-up."""
        env = self.env
        assert env.sample is not None
        base = env.sample.surgeon_working
        turn = env.scene.config.surgeon.handover_turn
        turned = SurgeonPose(turn, left=base.left, right=base.right)
        receiving = turned.with_arm("right", RECEIVING_ARM)
        t = env.time
        env.set_surgeon_script(SurgeonScript([
            Keyframe(t, base, "working"), Keyframe(t + 1.2, turned, "turning_to_handover"),
            Keyframe(t + 2.0, receiving, "extending_hand"), Keyframe(t + 1e6, receiving, "receiving"),
        ]))  # fmt: skip
        self.receiving, self._returning = obj, False

    def _animate(self, now: float) -> None:
        if self.receiving is None or self._returning or self.receiving not in self.delivered():
            return
        env = self.env
        assert env.sample is not None
        base = env.sample.surgeon_working
        turned = SurgeonPose(env.scene.config.surgeon.handover_turn, left=base.left, right=base.right)
        receiving = turned.with_arm("right", RECEIVING_ARM)
        back = now + RETURN_S
        env.set_surgeon_script(SurgeonScript([
            Keyframe(now, receiving, "receiving"), Keyframe(back, base, "working"),
            *working_script(1e6, base).keyframes[1:],
        ]))  # fmt: skip
        self._returning = True
        self.receiving = None
