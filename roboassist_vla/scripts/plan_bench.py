"""`roboassist plan-bench`: the planner benchmark per scenario, as a markdown report and a plot.

RoboAssist (residual), FullReplan, Reactive agent and Scripted FSM run the same seeded symbolic
episodes of each scenario (``--scenario=all`` or one of ``roboassist_vla.planner.scenarios``)
with one backend (``--backend.type=deterministic|llm``, ``--backend.base_url=...``), the explicit
latency model (``--latency.*``) and, optionally, the simulated planner-error model
(``--planner_error.p_task=0.03``; then every scenario is also run with it off). Writes
``report.md``, ``plot.png`` / ``plot.svg`` and ``results.json`` under ``--output_dir`` and prints the
report.

    roboassist plan-bench --scenario=request_order_later --episodes=1000 --workers=2
    roboassist plan-bench --scenario=request_order_later --anticipation_stages=1   # a 1-stage window
"""

from __future__ import annotations

import json
import platform
import sys
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

from roboassist_vla.paths import outputs_root
from roboassist_vla.planner.backends.config import BackendConfig
from roboassist_vla.planner.backends.error_model import PlannerErrorModel
from roboassist_vla.planner.latency_model import LLMLatencyModel
from roboassist_vla.scripts.checks import output_dir, parse_config


@dataclass
class PlanBenchConfig:
    """Benchmark settings; ``latency``, ``planner_error`` and ``backend`` are shared by every method."""

    #: A scenario of ``roboassist_vla.planner.scenarios`` or ``all``.
    scenario: str = "all"
    episodes: int = 1000
    seed0: int = 0
    #: Worker processes (the seeds are split between them).
    workers: int = 2
    #: One procedure id of the workflow file for every trial (empty ⇒ drawn per seed).
    procedure_id: str = ""
    #: Anticipation horizon of every planning method: stages beyond the observed one whose needs
    #: are planned ahead from workflow knowledge; ``null`` (default) ⇒ the whole procedure, as in
    #: the paper (see ``AgentConfig``). The Scripted FSM ignores it.
    anticipation_stages: int | None = None
    history_window: int = 6
    #: Update cycles re-run on identical inputs by RoboAssist and FullReplan (0 ⇒ skip).
    same_state_samples: int = 300
    #: With ``planner_error.p_task > 0``, also run every scenario with the error model off.
    errors_off_too: bool = True
    #: Planner-error sensitivity: comma-separated ``p_task`` values, each run as extra cells beside
    #: the primary (errors-off) results, e.g. ``0.01,0.02,0.05``. Empty ⇒ none.
    sensitivity: str = ""
    #: Seeds per cell of the scaling study (queue length × k* position); 0 ⇒ skip it.
    scaling_seeds: int = 0
    #: Score the utterance reader on the hand-written utterance set.
    utterances: bool = True
    #: Episodes whose every RoboAssist decision cycle is timed (deterministic backend); 0 ⇒ skip.
    cycle_seeds: int = 0
    output_dir: Path = field(default_factory=lambda: outputs_root() / "plan_bench")
    latency: LLMLatencyModel = field(default_factory=LLMLatencyModel)
    planner_error: PlannerErrorModel = field(default_factory=PlannerErrorModel)
    backend: BackendConfig = field(default_factory=BackendConfig)
    # Last on purpose: draccus 0.11 fails reading the docstring of a nested config that ends a class.
    progress: bool = True

    def __post_init__(self) -> None:
        from roboassist_vla.planner.scenarios import SCENARIOS

        if self.scenario not in ("all", "none") and self.scenario not in SCENARIOS:
            raise ValueError(f"scenario={self.scenario!r} must be 'all', 'none' or one of {list(SCENARIOS)}")
        if self.scaling_seeds < 0 or self.cycle_seeds < 0:
            raise ValueError("scaling_seeds and cycle_seeds must be ≥ 0")
        self.sensitivity_rates()  # validates
        if self.episodes < 1:
            raise ValueError(f"episodes={self.episodes} must be ≥ 1")
        if not 1 <= self.workers <= 16:
            raise ValueError(f"workers={self.workers} must be in [1, 16]")
        if self.anticipation_stages is not None and self.anticipation_stages < 0:
            raise ValueError(f"anticipation_stages={self.anticipation_stages} must be ≥ 0 or null")
        if self.same_state_samples < 0:
            raise ValueError(f"same_state_samples={self.same_state_samples} must be ≥ 0")

    def sensitivity_rates(self) -> list[float]:
        try:
            rates = [float(v) for v in self.sensitivity.split(",") if v.strip()]
        except ValueError:
            raise ValueError(f"sensitivity={self.sensitivity!r} must be comma-separated numbers") from None
        if any(not 0.0 < p < 1.0 for p in rates):
            raise ValueError(f"sensitivity={self.sensitivity!r}: every p_task must be in (0, 1)")
        return rates


def run(cfg: PlanBenchConfig, command: str) -> str:
    """Run every requested cell, write the report files, return the markdown."""
    from tqdm import tqdm

    from roboassist_vla.eval.figures import save_figure
    from roboassist_vla.eval.planner_benchmark import METHODS, BenchmarkSetup, run_scenario
    from roboassist_vla.eval.planner_report import markdown, plot
    from roboassist_vla.planner.agent_state import AgentConfig
    from roboassist_vla.planner.backends.config import make_backend
    from roboassist_vla.planner.scenarios import SCENARIOS

    make_backend(cfg.backend, cfg.planner_error)  # refuse a bad combination before any work
    names = {"all": list(SCENARIOS), "none": []}.get(cfg.scenario, [cfg.scenario])
    error_settings = [cfg.planner_error]
    if cfg.planner_error.enabled and cfg.errors_off_too:
        error_settings.insert(0, PlannerErrorModel())
    error_settings += [replace(cfg.planner_error, p_task=p) for p in cfg.sensitivity_rates()]
    agent = AgentConfig(anticipation_stages=cfg.anticipation_stages, history_window=cfg.history_window)
    seeds = list(range(cfg.seed0, cfg.seed0 + cfg.episodes))
    same_samples = cfg.same_state_samples if cfg.backend.type == "deterministic" else 0
    cells = []
    bar = tqdm(
        total=len(names) * len(error_settings) * len(METHODS), disable=not cfg.progress, desc="plan-bench"
    )
    for errors in error_settings:
        for name in names:
            sc = SCENARIOS[name]
            episode = replace(sc.config, latency=cfg.latency, procedure_id=cfg.procedure_id)
            setup = BenchmarkSetup(name, episode, agent, cfg.backend, errors)

            def progress(method: str, name: str = name) -> None:
                bar.set_postfix_str(f"{name}: {method} done")
                bar.update(1)

            cells.append(run_scenario(setup, sc.description, seeds, cfg.workers, same_samples, progress))
    bar.close()
    studies = _studies(cfg, cells, agent)
    preamble = [
        f"Python {platform.python_version()}, {cfg.workers} worker(s); backend `{cfg.backend.type}`"
        + (
            " (token counts: o200k_base BPE of what an LLM would have been sent and replied)"
            if cfg.backend.type == "deterministic"
            else f" at {cfg.backend.base_url}"
        )
        + f"; latency {cfg.latency.describe()}; anticipation horizon "
        + (
            "the whole procedure"
            if cfg.anticipation_stages is None
            else f"{cfg.anticipation_stages} stage(s) beyond the observed one"
        )
        + " for every planning method.",
        "Goals: on the paper-like request-order trial RoboAssist ≤ 0.33× FullReplan's replanning latency "
        "and ≤ 0.57× its post-update tokens (the paper: 1.20 s vs 3.62 s, 11.41k vs 20.02k tokens) with "
        "success no lower; at 40 queued tasks with a two-delivery swap ≤ 0.25× latency and ≤ 0.40× "
        "tokens; utterance reading ≥ 98 % correct with 0 false confirmations from negations or questions; "
        "agent update p95 ≤ 5 ms. The planner-error model is off for the primary cells; its p_task values "
        "are assumptions (no LLM's error rate was measured here), swept as a sensitivity curve.",
    ]
    text = markdown(cells, command, preamble) + "\n" + "\n".join(studies)
    out = Path(cfg.output_dir)
    out.mkdir(parents=True, exist_ok=True)
    (out / "report.md").write_text(text + "\n", encoding="utf-8")
    save_figure(plot(cells), out, "plot")
    data = [asdict(c) for c in cells]
    (out / "results.json").write_text(json.dumps(data, indent=1, default=str), encoding="utf-8")
    return text


def _studies(cfg: PlanBenchConfig, cells: list, agent: object) -> list[str]:  # type: ignore[type-arg]
    """The sections beside the scenario cells: ratio floor, cycle time, scaling, utterance reading."""
    from roboassist_vla.eval.planner_benchmark import FULL
    from roboassist_vla.eval.planner_scaling import scaling_study
    from roboassist_vla.eval.planner_studies import (
        cycle_times,
        floor_markdown,
        ratio_floor,
        scaling_markdown,
        utterance_markdown,
        utterance_scores,
    )
    from roboassist_vla.planner.scenarios import SCENARIOS
    from roboassist_vla.planner.symbolic_episode import draw_episode
    from roboassist_vla.planner.workflow_knowledge import default_workflow
    from roboassist_vla.planner.world_state import WorldState

    lines: list[str] = []
    paper = next(
        (c for c in cells if c.scenario == "paper_request_order" and not c.setup.errors.enabled), None
    )
    if paper is not None and paper.same_state is not None:
        comps = paper.same_state.components["full"]
        n = paper.same_state.compute_ms["full"].n
        spec = draw_episode(cfg.seed0, paper.setup.episode, default_workflow())
        world = WorldState.from_layout("standby", spec.procedure.initial_object_sites())
        floor = ratio_floor(world, cfg.latency, sum(comps.values()) / max(n, 1),
                            paper.reports[FULL].update["latency_s"].mean)  # fmt: skip
        lines += floor_markdown(floor, None)
    if cfg.cycle_seeds and cfg.backend.type == "deterministic":
        episode = replace(SCENARIOS["paper_request_order"].config, latency=cfg.latency)
        lines += floor_markdown(None, cycle_times(episode, range(cfg.seed0, cfg.seed0 + cfg.cycle_seeds)))
    if cfg.scaling_seeds:
        seeds = list(range(cfg.seed0, cfg.seed0 + cfg.scaling_seeds))
        lines += scaling_markdown(scaling_study(seeds, cfg.latency, agent))  # type: ignore[arg-type]
    if cfg.utterances:
        lines += utterance_markdown(utterance_scores())
    return lines


def main(argv: Sequence[str] | None = None) -> int:
    args = list(sys.argv[1:] if argv is None else argv)
    cfg = parse_config(PlanBenchConfig, args, prog="roboassist plan-bench")
    output_dir("output_dir", cfg.output_dir)  # before the benchmark, not after its minutes
    text = run(cfg, " ".join(["roboassist plan-bench", *args]))
    print(text)
    print(f"\nwrote {Path(cfg.output_dir) / 'report.md'}, plot.png, plot.svg, results.json")
    return 0
