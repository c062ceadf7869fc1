"""Shared test settings: deterministic hypothesis runs, small enough for a 2-core VM."""

import numpy as np
import pytest
from hypothesis import HealthCheck, settings

settings.register_profile(
    "posekit",
    max_examples=60,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.load_profile("posekit")


@pytest.fixture
def rng():
    return np.random.default_rng(20261213)
