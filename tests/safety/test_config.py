"""Config validation: bad values fail at construction with a one-line message naming the field."""

from __future__ import annotations

import math

import pytest

from roboassist_vla.safety import (
    HandoverConfig,
    NavigationConfig,
    SafetyConfig,
    SupervisorConfig,
    VLMMonitorConfig,
)
from roboassist_vla.safety.exceptions import InvalidConfigError
from roboassist_vla.safety.separation_config import SpeedSeparationConfig

BAD = [
    (NavigationConfig, "scaling", "cubic"),
    (NavigationConfig, "d_stop_m", -0.1),
    (NavigationConfig, "d_slow_m", 0.01),  # below d_stop_m
    (NavigationConfig, "human_speed_mps", math.nan),
    (NavigationConfig, "robot_decel_mps2", 0.0),
    (NavigationConfig, "max_speed_mps", math.inf),
    (SupervisorConfig, "hand_force_limit_n", -140.0),
    (SupervisorConfig, "arm_force_transient_n", 100.0),  # below arm_force_limit_n
    (SupervisorConfig, "force_persistence_ticks", 0),
    (SupervisorConfig, "force_persistence_ticks", 1.5),
    (SupervisorConfig, "joint_velocity_persistence_ticks", True),
    (SupervisorConfig, "joint_velocity_limit_fraction", 0.0),
    (SupervisorConfig, "oscillation_window_ticks", 3),  # < min_sign_changes + 1
    (SupervisorConfig, "oscillation_amplitude_rad_s", math.nan),
    (HandoverConfig, "resume_after_safe", 0),
    (HandoverConfig, "max_assessment_age_s", -1.0),
    (SpeedSeparationConfig, "reaction_time_s", -0.1),
    (SpeedSeparationConfig, "sudden_hand_speed_mps", 0.0),
    (SpeedSeparationConfig, "presenting_max_tilt_rad", math.nan),
    (VLMMonitorConfig, "base_url", "ftp://x"),
    (VLMMonitorConfig, "timeout_s", 0.0),
    (VLMMonitorConfig, "min_safe_confidence", 1.5),
    (VLMMonitorConfig, "model", ""),
    (VLMMonitorConfig, "simulated_latency_s", -0.1),
    (VLMMonitorConfig, "simulated_latency_s", math.inf),
]


@pytest.mark.parametrize(("cls", "field", "value"), BAD, ids=[f"{c.__name__}.{f}={v!r}" for c, f, v in BAD])
def test_bad_field_is_named(cls: type, field: str, value: object) -> None:
    with pytest.raises(InvalidConfigError) as info:
        cls(**{field: value})
    message = str(info.value)
    assert info.value.field == field
    assert message.startswith(f"{cls.__name__}.{field} = ")
    assert "\n" not in message


def test_defaults_are_valid_and_nested() -> None:
    cfg = SafetyConfig()
    assert cfg.supervisor.hand_force_limit_n == 140.0  # ISO/TS 15066 Table A.2, hands and fingers
    assert cfg.supervisor.arm_force_transient_n == 2 * cfg.supervisor.arm_force_limit_n
    assert cfg.navigation.d_slow_m > cfg.navigation.d_stop_m


def test_fields_are_draccus_flags() -> None:
    draccus = pytest.importorskip("draccus")
    cfg = draccus.parse(
        SafetyConfig, args=["--navigation.scaling=ssm", "--supervisor.force_persistence_ticks=3"]
    )
    assert cfg.navigation.scaling == "ssm" and cfg.supervisor.force_persistence_ticks == 3
    with pytest.raises(Exception, match="hand_force_limit_n"):
        draccus.parse(SafetyConfig, args=["--supervisor.hand_force_limit_n=-1"])
