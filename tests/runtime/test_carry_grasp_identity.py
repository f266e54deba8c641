"""The station's turn for the instrument's carrying grasp compares grasp styles by value.

Experiment harnesses (and tests) replace a class's style with an equal or tweaked copy
(``dataclasses.replace``); compared by identity, such a copy made :func:`grasp_heading` stop turning the
base for the lateral pinch, so the grasp expert silently fell back to the flat claw at most turns.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

import roboassist_vla.runtime.work_stations as ws
from roboassist_vla.grasping.styles import GRASP_STYLES


@pytest.mark.parametrize("object_yaw", np.linspace(-math.pi, math.pi, 13)[:-1].tolist())
def test_an_equal_copy_of_the_styles_turns_the_base_the_same(object_yaw: float, monkeypatch) -> None:
    facing = 0.4
    before = ws.grasp_heading("surgical_instrument", object_yaw, facing)
    primary = GRASP_STYLES["surgical_instrument"]
    copy = replace(primary, alternate=replace(primary.alternate))
    monkeypatch.setitem(GRASP_STYLES, "surgical_instrument", copy)
    monkeypatch.setitem(ws.CARRY_GRASP, "surgical_instrument", copy.alternate)
    assert ws.grasp_heading("surgical_instrument", object_yaw, facing) == before
