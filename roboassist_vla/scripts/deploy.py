"""`roboassist deploy`: Algorithm 1 in the simulated operating room, one procedure end to end.

The walking G1 (``--base=kinematic`` for quick checks) runs a procedure of ``procedures.yaml``
with the simulated surgeon, the chosen planner (``--method=roboassist|fullreplan|reactive|fsm``,
``--backend.type=deterministic|llm``), manipulation skills from ``--skills.source`` and the safety
layers in the loop. Writes ``<output_dir>/<run>/{deploy.rrd, agent_log.jsonl, report.md}`` and
prints the report. Settings: ``configs/deploy.yaml`` (``--config_path=configs/deploy.yaml``).

    roboassist deploy --objects='[surgical_instrument,gauze]' --seed=3
    roboassist deploy --method=fsm --base=kinematic --rerun.enabled=false
"""

from __future__ import annotations

from collections.abc import Sequence

import draccus

from roboassist_vla.runtime.agent_log import AgentLog
from roboassist_vla.runtime.deploy_recording import DeployRecorder
from roboassist_vla.runtime.deploy_report import report_markdown
from roboassist_vla.runtime.deployment import Deployment, DeploymentResult
from roboassist_vla.runtime.deployment_config import DeploymentConfig
from roboassist_vla.viz import RolloutLogger


def run(cfg: DeploymentConfig) -> DeploymentResult:
    """Run ``cfg``, write its recording, agent log and report; returns the result."""
    out = cfg.output_dir / cfg.name
    out.mkdir(parents=True, exist_ok=True)
    logger = recorder = None
    if cfg.rerun.enabled:
        rrd = None if cfg.rerun.spawn else out / "deploy.rrd"
        logger = RolloutLogger(
            rrd_path=rrd, recording_id=cfg.name, cameras=cfg.rerun.cameras, spawn=cfg.rerun.spawn
        )
        recorder = DeployRecorder(logger, cfg.rerun)
    deployment = Deployment(cfg, on_step=recorder)
    log = AgentLog(out / "agent_log.jsonl")
    try:
        result = deployment.run(log)
    finally:
        log.close()
        if recorder is not None:
            recorder.close()
        if logger is not None:
            logger.close()
    result.frames = recorder.frames if recorder is not None else 0
    (out / "report.md").write_text(report_markdown(result))
    return result


def main(argv: Sequence[str] | None = None) -> int:
    cfg = draccus.parse(DeploymentConfig, args=argv, prog="roboassist deploy")
    result = run(cfg)
    out = cfg.output_dir / cfg.name
    print(report_markdown(result))
    print(
        f"  recording -> {out / 'deploy.rrd'}\n  agent log -> {out / 'agent_log.jsonl'}\n"
        f"  report    -> {out / 'report.md'}"
    )
    return 0 if result.success else 3
