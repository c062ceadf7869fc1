"""Review 12 (revlie): the Lie kernels at non-finite input -- whole-NaN elements, no warnings.

docs/conventions.md: "NaN in gives NaN out, without warnings: a NaN or inf anywhere ... makes
that whole element NaN"; SO(3)/SE(3) exp and Jacobians do so (pinned beside the 2-D groups).
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from posekit.ops import se2_lie, se3_lie, so2_lie, so3_lie

_JACS = ("jac_left", "jac_right", "jac_left_inv", "jac_right_inv")
_BAD = (np.inf, -np.inf, np.nan)


def _quiet(f, *args):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        return f(*args)


@pytest.mark.parametrize("name", ("exp", *_JACS))
@pytest.mark.parametrize("where", (0, 1, 2))
@pytest.mark.parametrize("bad", _BAD)
def test_se2_non_finite_twist_gives_whole_nan_quietly(name, where, bad):
    # SE(2) exp and Jacobians of an infinite angle warned (np.sin(inf)) and the Jacobians left
    # finite or infinite entries beside NaN ones (an infinite v gave an inf, not a NaN, entry)
    xi = np.array([0.7, 1.0, 2.0])
    xi[where] = bad
    batch = np.stack([xi, [0.3, -1.0, 0.5], [1e300, 1.0, 2.0]])
    out = _quiet(getattr(se2_lie, name), batch)
    assert np.isnan(out[0]).all()
    want = [getattr(se2_lie, name)(row) for row in batch[1:]]
    assert np.array_equal(out[1:], np.stack(want))  # the rest of the batch is unaffected
    assert np.isfinite(out[1:]).all()
    assert np.isnan(_quiet(getattr(se2_lie, name), xi)).all()  # one element, too


@pytest.mark.parametrize("name", _JACS)
@pytest.mark.parametrize("bad", _BAD)
def test_so2_jacobians_of_a_non_finite_angle_are_nan(name, bad):
    # the SO(2) Jacobians of an infinite angle were 1 where exp, ad and the SO(3) / SE(3)
    # Jacobians give NaN (an infinite angle is no point of the group)
    out = _quiet(getattr(so2_lie, name), np.array([[bad], [0.4]]))
    assert np.isnan(out[0]).all() and np.array_equal(out[1], [[1.0]])
    assert np.isnan(_quiet(so2_lie.exp, np.array([bad]))).all()


@pytest.mark.parametrize("name", _JACS)
@pytest.mark.parametrize("bad", _BAD)
def test_so3_se3_jacobians_of_non_finite_input_stay_whole_nan(name, bad):
    w = np.array([0.1, bad, 0.3])
    assert np.isnan(_quiet(getattr(so3_lie, name), w)).all()
    assert np.isnan(_quiet(getattr(so3_lie, name), w[None]))[0].all()
    for k in (1, 4):
        xi = np.array([0.1, 0.2, 0.3, 1.0, 2.0, 3.0])
        xi[k] = bad
        assert np.isnan(_quiet(getattr(se3_lie, name), xi)).all()
        assert np.isnan(_quiet(getattr(se3_lie, name), xi[None])).all()


def _with(shape, index, value):
    M = np.tile(np.eye(shape), (1, 1))
    M[index] = value
    return M


_LOGS = {  # (log, matrix size, the entries to spoil)
    "so3": (so3_lie.log, 3, ((0, 0), (1, 2), (2, 1))),
    "se3": (se3_lie.log, 4, ((0, 0), (1, 2), (2, 2))),
    "se2": (se2_lie.log, 3, ((0, 0), (0, 1), (1, 1))),
    "so2": (so2_lie.log, 2, ((0, 0), (0, 1), (1, 1))),
}


@pytest.mark.parametrize("group", list(_LOGS))
@pytest.mark.parametrize("bad", _BAD)
def test_log_of_a_non_finite_rotation_is_whole_nan(group, bad):
    # an inf on the diagonal of the rotation gave log = 0 (the identity: a silently wrong finite
    # answer) and an inf off it half-NaN vectors, on every path; docs/conventions.md: "a NaN or
    # inf anywhere in a rotation (or a homogeneous matrix) makes that whole element NaN"
    log, n, entries = _LOGS[group]
    for index in entries:
        M = _with(n, index, bad)
        batch = np.stack([M, np.eye(n), M])
        assert np.isnan(_quiet(log, M)).all(), index
        out = _quiet(log, batch)
        assert np.isnan(out[0]).all() and np.isnan(out[2]).all(), index
        assert np.array_equal(out[1], np.zeros(out.shape[-1]))
    big = np.stack([np.eye(n)] * 300)  # long enough for the compiled kernels (2048 floats)
    big[7] = _with(n, entries[0], bad)
    out = _quiet(log, big)
    assert np.isnan(out[7]).all() and not np.isnan(np.delete(out, 7, axis=0)).any()
