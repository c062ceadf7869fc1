"""Wrong input to the trajectory functions (session 15, lens: every public function against
wrong input): a bool for a duration is refused, not read as one second."""

import numpy as np
import pytest

from posekit.errors import InputError
from posekit.trajectory import mstraj

VIA = np.array([[0.0, 0.0], [1.0, 1.0]])


@pytest.mark.parametrize(("dt", "tacc"), [(True, 0.2), (0.1, np.True_), ("0.1", 0.2)])
def test_mstraj_refuses_a_flag_for_dt_or_tacc(dt, tacc):
    with pytest.raises(InputError, match="dt and tacc as seconds"):
        mstraj(VIA, dt, tacc, qdmax=1.0)  # True was dt = 1 s


def test_mstraj_numbers_of_other_types_are_seconds():
    ref = mstraj(VIA, 0.1, 0.2, qdmax=1.0)
    got = mstraj(VIA, np.float32(0.1).item(), np.float64(0.2), qdmax=np.array([1, 1]))
    np.testing.assert_allclose(got.q, ref.q, atol=1e-12)
    assert got.q.dtype == np.float64
