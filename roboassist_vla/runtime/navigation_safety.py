"""L1 on the whole-body controller: every base velocity command passes α(d) before the policy.

The controller (:class:`roboassist_vla.control.WholeBodyController`) calls its ``regulate`` hook
with the nominal command and the planar base state each 50 Hz tick; this adapter measures the
signed clearance d of the pelvis (the navigation reference, projected on the floor) to Ω_op and
applies :class:`roboassist_vla.safety.NavigationRegulator`. It keeps the last decision, so the
runtime can log d, α and the command before/after. Walking while holding an object goes through
the same hook, so transport is regulated too.
"""

from __future__ import annotations

from collections.abc import Callable

from roboassist_vla.control import BaseState, VelocityCommand
from roboassist_vla.safety.clearance import ProtectedRegion
from roboassist_vla.safety.command import BaseVelocity
from roboassist_vla.safety.navigation_regulator import NavigationDecision, NavigationRegulator


class L1VelocityRegulator:
    """A :class:`~roboassist_vla.control.VelocityRegulator` enforcing v_cmd = α(d)·v_nom (0 for d <= 0).

    Args:
        region: Ω_op, or a function returning the current Ω_op (it moves with the surgeon).
        regulator: the L1 regulator (its α family and speed limit come from the safety config).
    """

    def __init__(
        self, region: ProtectedRegion | Callable[[], ProtectedRegion], regulator: NavigationRegulator
    ) -> None:
        self._region = region if callable(region) else (lambda: region)
        self.regulator = regulator
        self.last: NavigationDecision | None = None
        self.last_nominal: VelocityCommand | None = None

    def __call__(self, v_nom: VelocityCommand, state: BaseState) -> VelocityCommand:
        clearance = self._region().clearance((state.x, state.y))
        decision = self.regulator.regulate(BaseVelocity(v_nom.vx, v_nom.vy, v_nom.yaw_rate), clearance)
        self.last, self.last_nominal = decision, v_nom
        return VelocityCommand(decision.command.vx, decision.command.vy, decision.command.yaw_rate)
