"""The paper's reported numbers (``paper/roboassist.tex``, "Experiment and Evaluation"), with their n.

Every suite's table prints these beside its own numbers. They were measured on hardware (Unitree G1,
Inspire hands, real LLM/VLM backends); ours come from simulation, so a match is not expected by
construction and a mismatch is reported, not tuned away.
"""

from __future__ import annotations

from dataclasses import dataclass

from roboassist_vla.eval.planner_benchmark import FSM, FULL, REACTIVE
from roboassist_vla.eval.planner_benchmark import RESIDUAL as ROBOASSIST


@dataclass(frozen=True, slots=True)
class PaperValue:
    """One reported number: ``value`` in ``unit``, ± ``sd`` (sample SD) where the paper gives one,
    over ``n`` trials (None where the paper does not say)."""

    value: float
    unit: str
    n: int | None
    sd: float | None = None

    def __str__(self) -> str:
        sd = f" ± {self.sd:g}" if self.sd is not None else ""
        n = f" (n={self.n})" if self.n is not None else " (n not stated)"
        return f"{self.value:g}{sd} {self.unit}{n}".replace(" %", "%")


#: Fig. comparison (a): single-object success, 15 trials per method.
SINGLE_OBJECT_SUCCESS = {
    FSM: PaperValue(80.0, "%", 15),
    REACTIVE: PaperValue(80.0, "%", 15),
    ROBOASSIST: PaperValue(93.3, "%", 15),
}
#: Fig. comparison (a): multi-object success, 7 trials per method.
MULTI_OBJECT_SUCCESS = {
    FSM: PaperValue(57.1, "%", 7),
    REACTIVE: PaperValue(71.4, "%", 7),
    ROBOASSIST: PaperValue(85.7, "%", 7),
}
#: Fig. comparison (b): cumulative completion at subtask checkpoints 1-4; the text gives RoboAssist's
#: only ("100% through the first three ... 85.7% at the final checkpoint").
MULTI_OBJECT_CHECKPOINTS = {ROBOASSIST: (100.0, 100.0, 100.0, 85.7)}
#: Fig. dynamic_task: completion times of five successful runs per method (values only in the figure).
COMPLETION_TIME_RUNS = 5
#: Table planning_ablation: success over 16 matched trials; latency and tokens over 10 logged trials.
REQUEST_ORDER_SUCCESS = {
    FSM: PaperValue(0.0, "%", 16),
    REACTIVE: PaperValue(56.25, "%", 16),
    FULL: PaperValue(68.75, "%", 16),
    ROBOASSIST: PaperValue(81.25, "%", 16),
}
REPLANNING_LATENCY_S = {
    REACTIVE: PaperValue(3.97, "s", 10, 0.52),
    FULL: PaperValue(3.62, "s", 10, 0.70),
    ROBOASSIST: PaperValue(1.20, "s", 10, 0.21),
}
POST_UPDATE_KTOKENS = {
    REACTIVE: PaperValue(20.77, "k tokens", 10, 5.68),
    FULL: PaperValue(20.02, "k tokens", 10, 3.84),
    ROBOASSIST: PaperValue(11.41, "k tokens", 10, 2.98),
}
#: Fig. embodiment (b): protective-response success in the visual-blind-zone trials (5 trials).
BLIND_ZONE_PROTECTED = {"L3 off": PaperValue(40.0, "%", 5), "L3 on": PaperValue(100.0, "%", 5)}
#: Fig. embodiment (c): mean trigger-to-response time per pathway, each on its own trigger.
FORCE_RESPONSE_MS = PaperValue(20.11, "ms", None)
VLM_RESPONSE_S = PaperValue(4.833, "s", None)
