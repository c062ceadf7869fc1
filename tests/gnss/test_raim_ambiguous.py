"""RAIM that cannot tell which satellite is the blunder gives no fix (session 13).

With 6 satellites above the mask each exclusion leaves 1 degree of freedom, and a blunder can
hide in the position: in the synthetic noisy set (tests/gnss_helpers.py) epoch 175 carries
200 m on one satellite, and excluding that satellite or another one both pass (χ²/dof 0.52
and 0.47), 336 m apart; the smallest χ² (RTKLIB's rule) kept the wrong one: success, 336 m off.
"""

import dataclasses

import numpy as np
import pytest

from gnss_helpers import REFERENCE, _synthetic
from posekit.gnss import spp


@pytest.fixture(scope="module")
def noisy(nav):
    return _synthetic(nav, 300, 1.0)


def test_two_equally_good_exclusions_far_apart_fail_the_epoch(noisy, nav):
    fix = spp(noisy, nav, raim=True)
    assert fix.reason[175] == "residual_test" and not fix.excluded[175].any()
    assert np.isnan(fix.position[175]).all()
    err = np.linalg.norm(fix.position - REFERENCE, axis=-1)
    assert np.nanmax(err) < 10.0  # no other fix of the 300 is far off (1 m of noise)
    blunders = np.arange(0, 300, 25)  # the 12 blundered epochs: all but 175 are resolved
    assert fix.success[blunders].sum() == 11


def test_a_clear_winner_is_kept(noisy, nav):
    """Epoch 175 with the blunder's satellite removed by hand: 5 good satellites, a fix."""
    data = {k: v.copy() for k, v in noisy.data.items()}
    data["C1"][175, 175 % 10] = np.nan
    fix = spp(dataclasses.replace(noisy, data=data), nav, raim=True)
    assert fix.success[175] and np.linalg.norm(fix.position[175] - REFERENCE) < 10.0
