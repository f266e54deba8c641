"""Shared fixtures of the runtime tests."""

import pytest

from roboassist_vla.runtime import safety_scenarios


@pytest.fixture(scope="module")
def env():
    """The fixed-base handover env of the safety scenarios, one per test module."""
    env = safety_scenarios.make_env()
    yield env
    env.close()
