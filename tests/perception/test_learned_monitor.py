"""The learned L2 monitor: committed weights vs the geometric ground truth on fresh handover episodes, the
backend's interface, training that learns (the safety core's purity: tests/safety/test_purity.py)."""

from __future__ import annotations

import numpy as np
import pytest

from roboassist_vla.eval.interaction_frames import record_episode, sample_episode
from roboassist_vla.perception.interaction_classifier.config import DEFAULT_WEIGHTS, TrainConfig
from roboassist_vla.perception.interaction_classifier.dataset import FrameDatasetConfig
from roboassist_vla.safety.config import HandoverConfig
from roboassist_vla.safety.exceptions import InvalidSignalError
from roboassist_vla.safety.handover_regulator import HandoverMode, HandoverRegulator
from roboassist_vla.safety.interaction_monitor import Frames, Label

# Fresh seeds (no dataset split, no benchmark seed), one per benchmark hazard kind.
HELD_OUT_SEEDS = (3000, 3002, 3003)
DT_S = 1.0 / 30.0  # the handover loop's tick
# Measured on the test split (interaction_cnn.json: balanced accuracy 0.86, risk recall 0.75) and on
# these three episodes (0.91, 0.85 over 41 risk ticks). Three episodes are a small sample, so the
# bounds sit below those, and well above chance (0.5; recall 0.07 for a coin flipped at the risk rate).
MIN_BALANCED_ACCURACY = 0.75
MIN_RISK_RECALL = 0.6


def test_committed_weights_are_small_and_self_describing() -> None:
    from roboassist_vla.perception.interaction_classifier.training import load_weights

    assert DEFAULT_WEIGHTS.stat().st_size < 2_000_000
    model, meta = load_weights()
    assert meta["cameras"] == list(FrameDatasetConfig().cameras)
    assert 0.0 < meta["threshold"] < 1.0
    assert sum(p.numel() for p in model.parameters()) == meta["n_parameters"] < 300_000
    assert DEFAULT_WEIGHTS.with_suffix(".json").exists()


def test_splits_are_disjoint_and_never_the_benchmarks_seeds() -> None:
    cfg = FrameDatasetConfig()
    seeds = [set(cfg.split_seeds(s)) for s in ("train", "val", "test")]
    assert not (seeds[0] & seeds[1] or seeds[0] & seeds[2] or seeds[1] & seeds[2])
    assert not any(1000 <= s < 1100 for split in seeds for s in split)
    with pytest.raises(ValueError, match="benchmark"):
        FrameDatasetConfig(val_seeds=(990, 1010)).split_seeds("val")
    assert sample_episode(7) == sample_episode(7)  # deterministic per seed


@pytest.fixture(scope="module")
def held_out():
    """Freshly recorded handover episodes (geometric monitor in the loop), one per hazard kind."""
    assert {sample_episode(s).kind for s in HELD_OUT_SEEDS} == {"dart", "flinch", "sudden_reach"}
    cfg = FrameDatasetConfig()
    return [record_episode(s, cfg.cameras, (cfg.height, cfg.width), keep_states=True) for s in HELD_OUT_SEEDS]


@pytest.fixture(scope="module")
def monitor():
    from roboassist_vla.perception.interaction_classifier.monitor import LearnedMonitor

    return LearnedMonitor()


def _frames(monitor, episode, i: int) -> Frames:
    return Frames(i * DT_S, dict(zip(monitor.cameras, episode.images[i], strict=True)))


def test_committed_weights_agree_with_the_geometric_label_on_held_out_seeds(held_out, monitor) -> None:
    from roboassist_vla.perception.interaction_classifier.training import metrics

    truth, predicted = [], []
    for episode in held_out:
        monitor.reset()
        for i in range(len(episode.labels)):
            answer = monitor.assess(_frames(monitor, episode, i), episode.states[i])
            predicted.append(answer.label is Label.RISK)
        truth.extend(episode.labels.astype(bool))
    m = metrics(np.array(truth), np.array(predicted))
    assert m.risk_frames >= 5  # the sample holds real hazards
    assert m.balanced_accuracy >= MIN_BALANCED_ACCURACY, m
    assert m.risk_recall >= MIN_RISK_RECALL, m


def test_backend_obeys_the_monitor_interface(held_out, monitor) -> None:
    episode = held_out[1]
    monitor.reset()
    a = monitor.assess(_frames(monitor, episode, 0), episode.states[0])
    assert a.source == "learned" and a.label in (Label.SAFE, Label.RISK)
    # Confidence is the softmax probability of the label answered: p(risk) ≥ threshold for risk.
    bound = monitor.threshold if a.label is Label.RISK else 1.0 - monitor.threshold
    assert bound <= a.confidence <= 1.0
    assert a.latency_s > 0.0 and a.observed_at_s == 0.0
    # Same frames twice, same answer: the second call sees no change, as the first did.
    monitor.reset()
    assert monitor.assess(_frames(monitor, episode, 0), episode.states[0]).confidence == a.confidence
    with pytest.raises(InvalidSignalError, match="frames"):
        monitor.assess(None, episode.states[0])
    if monitor.uses_ego_motion:  # the robot's own velocity comes from the state: no state, no answer
        with pytest.raises(InvalidSignalError, match="state"):
            monitor.assess(_frames(monitor, episode, 0), None)
    image = episode.images[0][0]
    with pytest.raises(InvalidSignalError, match="right_wrist"):
        monitor.assess(Frames(1.0, {"global": image}), episode.states[0])
    with pytest.raises(InvalidSignalError, match="global"):
        monitor.assess(Frames(1.0, {"global": image[:32], "right_wrist": image}), episode.states[0])


def test_handover_regulator_runs_on_learned_assessments(held_out, monitor) -> None:
    """The regulator takes the learned answers exactly as the geometric ones: it resumes after K fresh
    safe ones and backs off once the hazard starts."""
    regulator = HandoverRegulator(HandoverConfig())
    episode = held_out[2]  # sudden reach
    assert episode.trigger_index is not None
    monitor.reset()
    modes = []
    for i in range(len(episode.labels)):
        frames = _frames(monitor, episode, i)
        modes.append(regulator.step(frames.timestamp_s, monitor.assess(frames, episode.states[i])).mode)
    assert HandoverMode.NOMINAL in modes[: episode.trigger_index + 1]
    assert HandoverMode.AVOIDING in modes[episode.trigger_index : episode.trigger_index + 4]


def test_tiny_training_run_reduces_the_loss_deterministically(held_out) -> None:
    from roboassist_vla.perception.interaction_classifier.training import FrameSplit, train

    split = FrameSplit(
        images=np.concatenate([e.images for e in held_out]),
        labels=np.concatenate([e.labels for e in held_out]).astype(np.int64),
        episode=np.concatenate([np.full(len(e.labels), e.seed) for e in held_out]),
        tick=np.concatenate([np.arange(len(e.labels)) for e in held_out]),
        cameras=FrameDatasetConfig().cameras,
        ego=np.concatenate([e.ego for e in held_out]),
    )
    cfg = TrainConfig(epochs=1, batch_size=16, lr=3e-3, seed=3, threads=1, max_steps=24)
    first = train(split, split, cfg)
    assert first.model.n_ego == 9
    assert np.mean(first.losses[-6:]) < 0.8 * np.mean(first.losses[:6])
    assert train(split, split, cfg).losses == first.losses  # same seed ⇒ same run


def test_monitor_runs_torch_on_one_thread_by_default() -> None:
    import torch

    from roboassist_vla.perception.interaction_classifier.monitor import LearnedMonitor

    before = torch.get_num_threads()
    try:
        LearnedMonitor()
        assert torch.get_num_threads() == 1
        with pytest.raises(InvalidSignalError, match=r"LearnedMonitor\.threads"):
            LearnedMonitor(threads=0)
    finally:
        torch.set_num_threads(before)
