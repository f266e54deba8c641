"""The "A beats B" lines of the reports: paired by seed, tested, and worded by the test's outcome.

Success: exact McNemar on the seeds both methods ran. Latency, tokens, times: the paired mean
difference and ratio of means with 95% percentile-bootstrap intervals over the seeds where both have
a value. A line says "beats" only when the test says so (p < ``ALPHA``, or an interval that excludes
no difference); otherwise it says that the difference is not significant at these n.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

from roboassist_vla.eval.statistics import mcnemar_exact, paired_difference, paired_ratio

ALPHA = 0.05


def success_line(
    a: str, b: str, a_ok: Mapping[int, bool], b_ok: Mapping[int, bool], what: str = "success"
) -> str:
    """Markdown bullet comparing ``what`` (a success, seed → bool) of ``a`` and ``b`` on common seeds."""
    seeds = sorted(set(a_ok) & set(b_ok))
    test = mcnemar_exact([a_ok[s] for s in seeds], [b_ok[s] for s in seeds])
    ka, kb = test.a_only + test.both, test.b_only + test.both
    if test.p_value < ALPHA and test.a_only != test.b_only:
        verdict = f"**{a} beats {b}**" if test.a_only > test.b_only else f"**{b} beats {a}**"
    else:
        verdict = f"no significant difference between {a} and {b} at n={len(seeds)}"
    return (
        f"- {what}, {a} vs {b} on the same {len(seeds)} seeds: {ka} vs {kb}; {a} only {test.a_only}, "
        f"{b} only {test.b_only}; exact McNemar p = {test.p_value:.3g} → {verdict}"
    )


def lower_is_better_line(
    metric: str, unit: str, a: str, b: str, a_val: Mapping[int, float], b_val: Mapping[int, float]
) -> str:
    """Markdown bullet comparing a lower-is-better metric (seed → value) of ``a`` and ``b``."""
    seeds = sorted(set(a_val) & set(b_val))
    xa, xb = [a_val[s] for s in seeds], [b_val[s] for s in seeds]
    diff, ratio = paired_difference(xa, xb), paired_ratio(xa, xb)
    if not seeds or math.isnan(diff.value):
        return f"- {metric}, {a} vs {b}: no seed where both have a value"
    if diff.high < 0:
        verdict = f"**{a} lower than {b}**"
    elif diff.low > 0:
        verdict = f"**{b} lower than {a}**"
    else:
        verdict = f"no significant difference at n={len(seeds)}"
    return (
        f"- {metric}, {a} − {b} on the same {len(seeds)} seeds: {diff.value:+.4g} {unit} "
        f"[{diff.low:+.4g}, {diff.high:+.4g}], ratio of means {ratio.value:.2f}× [{ratio.low:.2f}, "
        f"{ratio.high:.2f}] (paired 95% bootstrap) → {verdict}"
    )
