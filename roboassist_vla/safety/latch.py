"""The L3 emergency latch (paper, eq. emergency_latch):

    ℓ_t = e_t ∨ (ℓ_{t−1} ∧ ¬r_t^ext)

e_t the anomaly flag of this tick, r_t^ext the explicit external recovery signal, ℓ_0 = 0.
Consequences, each tested: an anomaly always latches; a latched state persists until a tick with
recovery; recovery while the anomaly is still present does not unlatch.
"""

from __future__ import annotations


def latch_next(previous: bool, anomaly: bool, recovery: bool) -> bool:
    """ℓ_t from ℓ_{t−1}, e_t and r_t^ext."""
    return bool(anomaly) or (bool(previous) and not bool(recovery))


class Latch:
    """Stateful form of :func:`latch_next`, starting unlatched."""

    def __init__(self) -> None:
        self._value = False

    @property
    def value(self) -> bool:
        return self._value

    def update(self, anomaly: bool, recovery: bool) -> bool:
        self._value = latch_next(self._value, anomaly, recovery)
        return self._value
