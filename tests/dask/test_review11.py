"""Review 11: the local-frame conversions' origin, checked where it enters."""

import numpy as np
import pytest

import posekit.dask as pkd
from posekit import geodesy

CALLS = [pkd.enu_from_ecef, pkd.ecef_from_enu, pkd.ned_from_ecef, pkd.ecef_from_ned]


@pytest.mark.parametrize("call", CALLS)
def test_an_origin_that_is_not_numbers_is_named(call):
    """ "abc" was numpy's bare ValueError (could not convert string to float)."""
    with pytest.raises(TypeError, match="expected llh0 as real numbers"):
        call(np.ones((2, 3)), "abc")
    with pytest.raises(ValueError, match=r"expected llh0 of shape \(\.\.\., 3\), got \(2,\)"):
        call(np.ones((2, 3)), [48.0, 11.0])


@pytest.mark.parametrize("call", CALLS)
def test_an_origin_per_row_is_named_as_such(call):
    """An origin per row was refused as "expected func to keep the leading axis (one row in,
    one row out)", which names neither the origin nor what to do."""
    with pytest.raises(ValueError, match=r"one origin llh0 of shape \(3,\).*got \(2, 3\).*map"):
        call(np.ones((2, 3)) * 7e6, [[1.0, 0.0, 0.0], [2.0, 0.0, 0.0]], degrees=True)
    with pytest.raises(ValueError, match=r"one origin llh0 of shape \(3,\).*got \(1, 1, 3\)"):
        call(np.ones((2, 3)) * 7e6, [[[1.0, 0.0, 0.0]]], degrees=True)


def test_one_origin_still_converts_every_row():
    """As (3,) or (1, 3); bit for bit the numpy call on the same blocks (docs/scale.md)."""
    import dask

    p = np.array([[7e6, 0.0, 0.0], [0.0, 7e6, 1e5]])
    origin = [48.0, 11.0, 500.0]
    with dask.config.set(scheduler="synchronous"):
        rows = pkd.enu_from_ecef(p, origin, degrees=True, chunk_rows=1).compute()
        whole = pkd.enu_from_ecef(p, [origin], degrees=True).compute()
    one_by_one = [geodesy.enu_from_ecef(p[i : i + 1], origin, degrees=True) for i in range(2)]
    np.testing.assert_array_equal(rows, np.concatenate(one_by_one))
    np.testing.assert_array_equal(whole, geodesy.enu_from_ecef(p, [origin], degrees=True))
