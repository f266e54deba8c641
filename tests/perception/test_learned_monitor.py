"""The learned L2 monitor: committed weights vs the geometric ground truth on fresh frames, the backend's
interface, training that learns, and a safety core that still imports without torch."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from roboassist_vla.perception.interaction_classifier.config import DEFAULT_WEIGHTS, TrainConfig
from roboassist_vla.perception.interaction_classifier.dataset import FrameDatasetConfig, sample_motion
from roboassist_vla.safety.config import HandoverConfig
from roboassist_vla.safety.exceptions import InvalidSignalError
from roboassist_vla.safety.handover_regulator import HandoverMode, HandoverRegulator
from roboassist_vla.safety.interaction_monitor import Frames, Label

# Fresh seeds (no dataset split uses them), one per kind of surgeon motion.
HELD_OUT_SEEDS = (3003, 3004, 3001)
# Measured on the test split (24 held-out seeds, 174 risk frames; interaction_cnn.json): balanced
# accuracy 0.76, risk recall 0.60. Three short episodes are a small sample, so the bounds sit well
# below those, and above chance (balanced accuracy 0.5; recall 0.12 for a coin flipped at the risk rate).
MIN_BALANCED_ACCURACY = 0.62
MIN_RISK_RECALL = 0.35


def test_learned_backend_import_keeps_the_safety_core_pure() -> None:
    code = (
        "import sys, roboassist_vla.safety.monitors.learned;"
        "bad = sorted(m for m in sys.modules if m.split('.')[0] in ('mujoco', 'torch', 'mink'));"
        "print(bad); sys.exit(1 if bad else 0)"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stdout + result.stderr


def test_committed_weights_are_small_and_self_describing() -> None:
    from roboassist_vla.perception.interaction_classifier.training import load_weights

    assert DEFAULT_WEIGHTS.stat().st_size < 2_000_000
    model, meta = load_weights()
    assert meta["cameras"] == list(FrameDatasetConfig().cameras)
    assert 0.0 < meta["threshold"] < 1.0
    assert sum(p.numel() for p in model.parameters()) == meta["n_parameters"] < 300_000
    assert DEFAULT_WEIGHTS.with_suffix(".json").exists()


@pytest.fixture(scope="module")
def recorder():
    import roboassist_vla.sim  # noqa: F401
    from roboassist_vla.perception.interaction_classifier.dataset import EpisodeRecorder

    cfg = FrameDatasetConfig()
    rec = EpisodeRecorder(cfg.cameras, cfg.width, cfg.height)
    yield rec
    rec.close()


@pytest.fixture(scope="module")
def held_out(recorder):
    """Freshly rendered episodes (geometric monitor in the loop), one per motion kind."""
    assert {sample_motion(s).kind for s in HELD_OUT_SEEDS} == {"receiving", "sudden", "reach_into_path"}
    return [recorder.run(seed, ticks_after_motion=30)[0] for seed in HELD_OUT_SEEDS]


@pytest.fixture(scope="module")
def monitor():
    from roboassist_vla.safety.monitors.learned import LearnedMonitor

    return LearnedMonitor()


def _frames(monitor, episode, i: int, dt: float = 10 / 480) -> Frames:
    return Frames(i * dt, dict(zip(monitor.cameras, episode.images[i], strict=True)))


def test_committed_weights_agree_with_the_geometric_label_on_held_out_seeds(held_out, monitor) -> None:
    from roboassist_vla.perception.interaction_classifier.training import metrics

    truth, predicted = [], []
    for episode in held_out:
        monitor.reset()
        for i in range(len(episode.labels)):
            predicted.append(monitor.assess(_frames(monitor, episode, i), None).label is Label.RISK)
        truth.extend(episode.labels.astype(bool))
    m = metrics(np.array(truth), np.array(predicted))
    assert m.risk_frames >= 5  # the sample holds real hazards
    assert m.balanced_accuracy >= MIN_BALANCED_ACCURACY, m
    assert m.risk_recall >= MIN_RISK_RECALL, m


def test_backend_obeys_the_monitor_interface(held_out, monitor) -> None:
    episode = held_out[1]
    monitor.reset()
    a = monitor.assess(_frames(monitor, episode, 0), None)
    assert a.source == "learned" and a.label in (Label.SAFE, Label.RISK)
    # Confidence is the softmax probability of the label answered: p(risk) ≥ threshold for risk.
    bound = monitor.threshold if a.label is Label.RISK else 1.0 - monitor.threshold
    assert bound <= a.confidence <= 1.0
    assert a.latency_s > 0.0 and a.observed_at_s == 0.0
    # Same frames twice, same answer: the second call sees no change, as the first did.
    monitor.reset()
    assert monitor.assess(_frames(monitor, episode, 0), None).confidence == a.confidence
    with pytest.raises(InvalidSignalError, match="frames"):
        monitor.assess(None, None)
    image = episode.images[0][0]
    with pytest.raises(InvalidSignalError, match="right_wrist"):
        monitor.assess(Frames(1.0, {"global": image}), None)
    with pytest.raises(InvalidSignalError, match="global"):
        monitor.assess(Frames(1.0, {"global": image[:32], "right_wrist": image}), None)


def test_handover_regulator_runs_on_learned_assessments(held_out, monitor) -> None:
    """The regulator takes the learned answers exactly as the geometric ones: it resumes after K fresh
    safe ones and backs off on the first risk."""
    cfg = HandoverConfig()
    regulator = HandoverRegulator(cfg)
    episode = held_out[1]  # reach_into_path
    monitor.reset()
    modes = []
    for i in range(len(episode.labels)):
        frames = _frames(monitor, episode, i)
        modes.append(regulator.step(frames.timestamp_s, monitor.assess(frames, None)).mode)
    assert HandoverMode.NOMINAL in modes[: episode.trigger_index + 1]
    assert HandoverMode.AVOIDING in modes[episode.trigger_index :]


def test_tiny_training_run_reduces_the_loss_deterministically(held_out) -> None:
    from roboassist_vla.perception.interaction_classifier.training import FrameSplit, train

    split = FrameSplit(
        images=np.concatenate([e.images for e in held_out]),
        labels=np.concatenate([e.labels for e in held_out]).astype(np.int64),
        episode=np.concatenate([np.full(len(e.labels), e.seed) for e in held_out]),
        tick=np.concatenate([np.arange(len(e.labels)) for e in held_out]),
        cameras=FrameDatasetConfig().cameras,
    )
    cfg = TrainConfig(epochs=1, batch_size=16, lr=3e-3, seed=3, threads=1, max_steps=24)
    first = train(split, split, cfg)
    assert np.mean(first.losses[-6:]) < 0.8 * np.mean(first.losses[:6])
    assert train(split, split, cfg).losses == first.losses  # same seed ⇒ same run


def test_monitor_runs_torch_on_one_thread_by_default() -> None:
    import torch

    from roboassist_vla.safety.monitors.learned import LearnedMonitor

    before = torch.get_num_threads()
    try:
        LearnedMonitor()
        assert torch.get_num_threads() == 1
        with pytest.raises(InvalidSignalError, match=r"LearnedMonitor\.threads"):
            LearnedMonitor(threads=0)
    finally:
        torch.set_num_threads(before)
