"""Statistics for reporting experiment cells: Wilson score intervals, paired comparisons (exact
McNemar for success, bootstrap for latency and tokens) and simple summaries.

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


@dataclass(frozen=True, slots=True)
class McNemar:
    """A paired success comparison of methods A and B on the same seeds: the discordant counts
    (``a_only``: A succeeded where B failed; ``b_only``: the reverse), the concordant ones, and the
    exact two-sided McNemar p-value."""

    a_only: int
    b_only: int
    both: int
    neither: int
    p_value: float

    @property
    def n(self) -> int:
        return self.a_only + self.b_only + self.both + self.neither

    def __str__(self) -> str:
        pairs = f"A-only {self.a_only}, B-only {self.b_only} of {self.n} pairs"
        return f"{pairs}, exact McNemar p={self.p_value:.3g}"


def mcnemar_exact_p(a_only: int, b_only: int) -> float:
    """Exact two-sided McNemar p-value from the discordant counts.

    Under H0 (equal success rates) each of the n = a_only + b_only discordant pairs falls either way
    with probability 1/2, so p = min(1, 2 · P[Binomial(n, 1/2) ≤ min(a_only, b_only)]); 1 when n = 0.
    The exact binomial form, not the χ² approximation, because the paper's cells have n = 7 … 16.
    """
    if a_only < 0 or b_only < 0:
        raise ValueError(f"need discordant counts ≥ 0, got a_only={a_only}, b_only={b_only}")
    n = a_only + b_only
    if n == 0:
        return 1.0
    tail = sum(math.comb(n, i) for i in range(min(a_only, b_only) + 1))
    # Integer arithmetic up to the last step: 2**-n underflows nothing, math.comb is exact.
    return min(1.0, 2 * tail / 2**n)


def mcnemar_exact(a: Sequence[bool], b: Sequence[bool]) -> McNemar:
    """McNemar's exact test on paired outcomes ``a[i]``, ``b[i]`` (e.g. two methods on seed i)."""
    if len(a) != len(b):
        raise ValueError(f"need paired outcomes, got {len(a)} and {len(b)}")
    a_only = sum(1 for x, y in zip(a, b, strict=True) if x and not y)
    b_only = sum(1 for x, y in zip(a, b, strict=True) if y and not x)
    both = sum(1 for x, y in zip(a, b, strict=True) if x and y)
    return McNemar(a_only, b_only, both, len(a) - a_only - b_only - both, mcnemar_exact_p(a_only, b_only))


@dataclass(frozen=True, slots=True)
class Difference:
    """Mean paired difference mean(a − b) with a percentile-bootstrap interval over the pairs."""

    value: float
    low: float
    high: float
    n: int
    confidence: float = 0.95

    def __str__(self) -> str:
        return f"{self.value:+.3g} [{self.low:+.3g}, {self.high:+.3g}] (n={self.n})"


def paired_difference(
    a: Sequence[float],
    b: Sequence[float],
    confidence: float = 0.95,
    resamples: int = 2000,
    seed: int = 0,
) -> Difference:
    """mean(a[i] − b[i]) over pairs (e.g. one method's and a baseline's latency on seed i) with a
    percentile-bootstrap interval that resamples the pairs. Deterministic for a given ``seed``;
    NaNs when there are no pairs."""
    if len(a) != len(b):
        raise ValueError(f"need paired samples, got {len(a)} and {len(b)}")
    if not 0 < confidence < 1:
        raise ValueError(f"confidence={confidence} must be in (0, 1)")
    diffs = [x - y for x, y in zip(a, b, strict=True)]
    n = len(diffs)
    if n == 0:
        return Difference(math.nan, math.nan, math.nan, 0, confidence)
    rng = random.Random(seed)
    draws = [sum(rng.choices(diffs, k=n)) / n for _ in range(resamples)]
    alpha = (1 - confidence) / 2
    return Difference(
        sum(diffs) / n, percentile(draws, 100 * alpha), percentile(draws, 100 * (1 - alpha)), n, confidence
    )
