"""Statistics for reporting experiment cells: Wilson score intervals and simple summaries.

Pure Python (no numpy), so the planner benchmark and fast tests can use it.
"""

from __future__ import annotations

import math
import random
from collections.abc import Sequence
from dataclasses import dataclass
from statistics import NormalDist


@dataclass(frozen=True, slots=True)
class Proportion:
    """k successes of n trials with a two-sided Wilson score interval at ``confidence``."""

    successes: int
    trials: int
    low: float
    high: float
    confidence: float = 0.95

    @property
    def rate(self) -> float:
        return self.successes / self.trials if self.trials else float("nan")

    def __str__(self) -> str:
        return f"{100 * self.rate:.1f}% [{100 * self.low:.1f}, {100 * self.high:.1f}] (n={self.trials})"


def wilson_interval(successes: int, trials: int, confidence: float = 0.95) -> Proportion:
    """Wilson score interval for a binomial proportion.

    With p̂ = k/n and z the two-sided normal quantile,

        center = (p̂ + z²/2n) / (1 + z²/n),   half = z/(1 + z²/n) · sqrt(p̂(1−p̂)/n + z²/4n²).

    Unlike the normal (Wald) interval it stays inside [0, 1] and is informative at k = 0 or k = n,
    which matters for the small per-cell trial counts of the paper (n = 7 … 16).
    """
    if trials < 0 or not 0 <= successes <= trials:
        raise ValueError(f"need 0 ≤ successes ≤ trials, got successes={successes}, trials={trials}")
    if not 0 < confidence < 1:
        raise ValueError(f"confidence={confidence} must be in (0, 1)")
    if trials == 0:
        return Proportion(0, 0, 0.0, 1.0, confidence)
    z = NormalDist().inv_cdf(0.5 + confidence / 2)
    p = successes / trials
    denom = 1 + z * z / trials
    center = (p + z * z / (2 * trials)) / denom
    half = z / denom * math.sqrt(p * (1 - p) / trials + z * z / (4 * trials * trials))
    # At k = 0 (k = n) the bound is exactly 0 (1); computing it leaves float round-off of either sign.
    low = 0.0 if successes == 0 else max(0.0, center - half)
    high = 1.0 if successes == trials else min(1.0, center + half)
    return Proportion(successes, trials, low, high, confidence)


@dataclass(frozen=True, slots=True)
class Summary:
    n: int
    mean: float
    sd: float
    p95: float


def summarize(values: Sequence[float]) -> Summary:
    """Mean, sample SD and 95th percentile (linear interpolation); NaNs for an empty sequence."""
    n = len(values)
    if n == 0:
        return Summary(0, math.nan, math.nan, math.nan)
    mean = sum(values) / n
    sd = math.sqrt(sum((v - mean) ** 2 for v in values) / (n - 1)) if n > 1 else 0.0
    return Summary(n, mean, sd, percentile(values, 95.0))


def percentile(values: Sequence[float], q: float) -> float:
    """The q-th percentile with linear interpolation between order statistics (numpy's default)."""
    if not values:
        return math.nan
    xs = sorted(values)
    pos = (len(xs) - 1) * q / 100.0
    lo = math.floor(pos)
    hi = min(lo + 1, len(xs) - 1)
    return xs[lo] + (xs[hi] - xs[lo]) * (pos - lo)


@dataclass(frozen=True, slots=True)
class Ratio:
    """Ratio of means Σnum / Σden with a percentile-bootstrap interval over paired samples."""

    value: float
    low: float
    high: float
    n: int
    confidence: float = 0.95

    def __str__(self) -> str:
        return f"{self.value:.2f}x [{self.low:.2f}, {self.high:.2f}]"


def paired_ratio(
    num: Sequence[float],
    den: Sequence[float],
    confidence: float = 0.95,
    resamples: int = 2000,
    seed: int = 0,
) -> Ratio:
    """mean(num) / mean(den) over pairs (num[i], den[i]) — e.g. one method's and a baseline's value
    on the same seeded episode — with a percentile-bootstrap interval that resamples the pairs.

    Deterministic for a given ``seed``; NaNs when there are no pairs or the denominator sums to 0.
    """
    if len(num) != len(den):
        raise ValueError(f"need paired samples, got {len(num)} and {len(den)}")
    if not 0 < confidence < 1:
        raise ValueError(f"confidence={confidence} must be in (0, 1)")
    n = len(num)
    total = sum(den)
    if n == 0 or total == 0:
        return Ratio(math.nan, math.nan, math.nan, n, confidence)
    value = sum(num) / total
    rng = random.Random(seed)
    population = range(n)
    num_at, den_at = list(num).__getitem__, list(den).__getitem__
    draws = []
    for _ in range(resamples):
        idx = rng.choices(population, k=n)
        d = sum(map(den_at, idx))
        if d:
            draws.append(sum(map(num_at, idx)) / d)
    alpha = (1 - confidence) / 2
    return Ratio(value, percentile(draws, 100 * alpha), percentile(draws, 100 * (1 - alpha)), n, confidence)
