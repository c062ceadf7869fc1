"""The 0759 files, read once per session."""

import pytest

from gnss_helpers import NAV, OBS
from posekit.gnss import read_nav, read_obs


@pytest.fixture(scope="session")
def obs():
    return read_obs(OBS)


@pytest.fixture(scope="session")
def nav():
    return read_nav(NAV)
