"""``roboassist eval --suite=experts``: every shipped expert closed-loop in its own env.

Each expert runs ``episodes`` held-out seeds (``seed0`` on; the training corpus uses seeds below
it) in its task env with the cameras and frame size it was trained on; success is the env's own
predicate (``info["is_success"]``: the task's check on physics state). Beside it, on the same seeds,
the scripted expert that made its demonstrations (and any other checkpoint given as a baseline).
Place and handover experts cycle through their object classes by seed. Writes ``episodes.jsonl``
(one row per episode; resumable), ``report.md`` (table with 95% Wilson intervals) and
``success.png`` / ``success.svg``.
"""

from __future__ import annotations

import functools
import json
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from matplotlib.figure import Figure
from tqdm import tqdm

from roboassist_vla.data.collection import RecordConfig, expert_class, make_env
from roboassist_vla.data.experts.rollout import run_expert_episode
from roboassist_vla.envs.registration import EPISODE_STEPS
from roboassist_vla.eval.figures import save_figure
from roboassist_vla.eval.statistics import wilson_interval
from roboassist_vla.paths import outputs_root
from roboassist_vla.policies.errors import PolicyConfigError
from roboassist_vla.policies.expert_skill import WEIGHTS_DIR, LearnedExpert, shipped_checkpoint
from roboassist_vla.policies.experts import EXPERTS, ExpertSpec


@dataclass
class ExpertSuiteConfig:
    """Attributes:
    experts: experts to evaluate (default: every one with a checkpoint under ``checkpoints``).
    checkpoints: folder of ``<expert>/`` checkpoints (default: the shipped ones).
    baselines: named checkpoint folders evaluated beside ours on the same seeds,
        ``{label: folder holding <expert>/}`` (e.g. stock ACT trained for the same CPU time).
    scripted: also run the scripted expert on the same seeds.
    episodes: seeds per expert and method.
    seed0: first held-out seed.
    max_steps: episode cap, control steps (default: the task's own).
    output_dir: where rows, report and plot go.
    """

    experts: list[str] | None = None
    checkpoints: Path = WEIGHTS_DIR
    baselines: dict[str, Path] = field(default_factory=dict)
    scripted: bool = True
    episodes: int = 50
    seed0: int = 1000
    max_steps: int | None = None
    output_dir: Path = field(default_factory=lambda: outputs_root() / "eval" / "experts")
    progress: bool = True

    def __post_init__(self) -> None:
        if self.episodes < 1:
            raise PolicyConfigError("episodes", self.episodes, ">= 1")
        for name in self.experts or ():
            if name not in EXPERTS:
                raise PolicyConfigError("experts", name, f"names of {list(EXPERTS)}")


def episode_object(spec: ExpertSpec, seed: int) -> str:
    return spec.objects[seed % len(spec.objects)]


def _env_for(spec: ExpertSpec, seed: int, cameras: list[str], size: int):
    skill = spec.task.split("_")[0]
    return make_env(
        RecordConfig(
            skill=skill,
            object=episode_object(spec, seed),
            cameras=cameras,
            width=size,
            height=size,
            progress=False,
        )
    )


@functools.lru_cache(maxsize=4)
def _learned_expert(checkpoint: Path) -> LearnedExpert:
    """One load per checkpoint for all its episodes (``reset`` clears its chunk queue per episode)."""
    return LearnedExpert(checkpoint)


class _TimedExpert:
    """An expert whose ``act`` calls are timed (the policy's share of a control step)."""

    def __init__(self, expert: Any) -> None:
        self.expert, self.seconds = expert, 0.0

    @property
    def done(self) -> bool:
        return self.expert.done

    @property
    def phase(self) -> str:
        return self.expert.phase

    def reset(self, seed: int | None = None) -> None:
        self.expert.reset(seed)

    def act(self, obs: dict[str, Any], info: dict[str, Any]) -> Any:
        t0 = time.perf_counter()
        action = self.expert.act(obs, info)
        self.seconds += time.perf_counter() - t0
        return action


def run_episode(
    spec: ExpertSpec, method: str, checkpoint: Path | None, seed: int, max_steps: int
) -> dict[str, Any]:
    """One seeded episode of ``method`` (``scripted`` or a checkpoint) in ``spec``'s env; success is the
    env's predicate (the episode ends at its first success)."""
    learned = _learned_expert(checkpoint) if checkpoint is not None else None
    cameras = learned.cameras if learned else ["global", "head", "wrist"]
    size = learned.config.image_features[learned.config.camera_keys[0]].shape[-1] if learned else 96
    env = _env_for(spec, seed, cameras, size)
    try:
        expert = _TimedExpert(learned if learned else expert_class(spec.task.split("_")[0])(env))
        t0 = time.perf_counter()
        result = run_expert_episode(env, expert, seed, max_steps)
        return {
            "expert": spec.name,
            "method": method,
            "seed": seed,
            "object": episode_object(spec, seed),
            "success": result.success,
            "steps": result.steps,
            "wall_s": time.perf_counter() - t0,
            "policy_ms_per_step": 1000 * expert.seconds / max(result.steps, 1),
        }
    finally:
        env.close()


def _methods(cfg: ExpertSuiteConfig, name: str) -> dict[str, Path | None]:
    methods: dict[str, Path | None] = {}
    ours = shipped_checkpoint(name, cfg.checkpoints)
    if ours is not None:
        methods["roboassist_expert"] = ours
    for label, root in cfg.baselines.items():
        if (root / name / "config.json").exists():
            methods[label] = root / name
    if cfg.scripted:
        methods["scripted"] = None
    return methods


def run_suite(cfg: ExpertSuiteConfig) -> list[dict[str, Any]]:
    """Every (expert, method, seed) row, reusing the rows ``episodes.jsonl`` already holds."""
    names = cfg.experts or [n for n in EXPERTS if shipped_checkpoint(n, cfg.checkpoints)]
    if not names:
        raise PolicyConfigError("checkpoints", str(cfg.checkpoints), "a folder holding <expert>/config.json")
    cfg.output_dir.mkdir(parents=True, exist_ok=True)
    rows_path = cfg.output_dir / "episodes.jsonl"
    rows = (
        [json.loads(x) for x in rows_path.read_text().splitlines() if x.strip()] if rows_path.exists() else []
    )
    done = {(r["expert"], r["method"], r["seed"]) for r in rows}
    jobs = [
        (n, m, ck, s)
        for n in names
        for m, ck in _methods(cfg, n).items()
        for s in range(cfg.seed0, cfg.seed0 + cfg.episodes)
        if (n, m, s) not in done
    ]
    with rows_path.open("a") as f:
        for name, method, ckpt, seed in tqdm(jobs, desc="eval experts", disable=not cfg.progress):
            spec = EXPERTS[name]
            row = run_episode(
                spec, method, ckpt, seed, cfg.max_steps or EPISODE_STEPS[spec.task.split("_")[0]]
            )
            f.write(json.dumps(row) + "\n")
            f.flush()
            rows.append(row)
    wanted = {(n, s) for n in names for s in range(cfg.seed0, cfg.seed0 + cfg.episodes)}
    return [r for r in rows if (r["expert"], r["seed"]) in wanted]


def summarize(rows: list[dict[str, Any]]) -> dict[tuple[str, str], dict[str, Any]]:
    cells: dict[tuple[str, str], list[dict]] = {}
    for r in rows:
        cells.setdefault((r["expert"], r["method"]), []).append(r)
    out = {}
    for key, rs in cells.items():
        p = wilson_interval(sum(r["success"] for r in rs), len(rs))
        ms = sorted(r["policy_ms_per_step"] for r in rs)
        out[key] = {"proportion": p, "policy_ms": ms[len(ms) // 2]}
    return out


def write_report(cfg: ExpertSuiteConfig, rows: list[dict[str, Any]]) -> str:
    table = summarize(rows)
    experts = sorted({k[0] for k in table}, key=list(EXPERTS).index)
    methods = sorted({k[1] for k in table}, key=lambda m: (m != "roboassist_expert", m == "scripted", m))
    seeds = sorted({r["seed"] for r in rows})
    lines = [
        "# Action experts, closed loop",
        "",
        f"Held-out seeds {seeds[0]}..{seeds[-1]} ({len(seeds)} per cell); "
        "success = the env's own predicate; "
        "95% Wilson intervals; policy ms = median per control step (amortised over chunks).",
        "",
        "| expert | " + " | ".join(methods) + " |",
        "|---|" + "---|" * len(methods),
    ]
    for e in experts:
        cells = []
        for m in methods:
            c = table.get((e, m))
            if c is None:
                cells.append("-")
                continue
            p = c["proportion"]
            ms = f", {c['policy_ms']:.1f} ms" if m != "scripted" else ""
            cells.append(
                f"{p.successes}/{p.trials} = {100 * p.rate:.0f}% [{100 * p.low:.0f}, {100 * p.high:.0f}]{ms}"
            )
        lines.append(f"| {e} | " + " | ".join(cells) + " |")
    text = "\n".join(lines) + "\n"
    (cfg.output_dir / "report.md").write_text(text)
    _plot(cfg.output_dir / "success.png", table, experts, methods)
    return text


def _plot(path: Path, table, experts: list[str], methods: list[str]) -> None:
    # A bare Figure renders with matplotlib's Agg canvas: no pyplot state, no display backend.
    fig = Figure(figsize=(max(4, 1.4 * len(experts) + 2), 3.2))
    ax = fig.subplots()
    width = 0.8 / len(methods)
    for i, m in enumerate(methods):
        xs, ys, lo, hi = [], [], [], []
        for j, e in enumerate(experts):
            c = table.get((e, m))
            if c is None:
                continue
            p = c["proportion"]
            xs.append(j + (i - (len(methods) - 1) / 2) * width)
            ys.append(100 * p.rate)
            lo.append(100 * (p.rate - p.low))
            hi.append(100 * (p.high - p.rate))
        ax.bar(xs, ys, width, yerr=[lo, hi], capsize=3, label=m)
    ax.set_xticks(range(len(experts)), experts, rotation=20, ha="right")
    ax.set_ylabel("success, % (95% Wilson)")
    ax.set_ylim(0, 105)
    ax.axhline(90, color="grey", lw=0.8, ls="--")
    ax.legend(fontsize=8, loc="lower right")
    save_figure(fig, path.parent, path.stem)
