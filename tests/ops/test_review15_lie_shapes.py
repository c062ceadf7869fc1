"""Review 15 (the Lie calculus): the array kernels of ``posekit.ops.*_lie`` check their shapes.

Found: only ``se3_lie.exp``/``log`` (and the SO(3) exp/log of ``ops.so3``) said what shape they
expected. The others read the components they needed and ignored the rest, or failed inside:
``so3_lie.jac_left`` of ``(2, 4)`` rows returned two Jacobians of the first three numbers,
``se2_lie.exp`` of ``(2, 4)`` twists and ``se2_lie.log`` of 4×4 matrices returned finite
nonsense, ``so2_lie.exp`` of ``(2, 2)`` used the first column; ``so3_lie.jac_left`` of a
``(4,)`` vector raised "too many values to unpack", ``se3_lie.adjoint`` of a 3×3 matrix "not
enough values to unpack", ``se3_lie.vee`` of 3×3 matrices an IndexError.
"""

import numpy as np
import pytest

from posekit.errors import InputError
from posekit.ops import se2_lie, se3_lie, so2_lie, so3_lie

JACS = ["jac_left", "jac_right", "jac_left_inv", "jac_right_inv"]

# (module, functions taking tangent vectors, functions taking matrices, k, n)
GROUPS = [
    (so2_lie, ["hat", "exp", "ad", *JACS], ["vee", "log", "adjoint"], 1, 2),
    (se2_lie, ["hat", "exp", "ad", *JACS], ["vee", "log", "adjoint"], 3, 3),
    (so3_lie, ["hat", "exp", "ad", *JACS], ["vee", "log", "adjoint"], 3, 3),
    (se3_lie, ["hat", "exp", "ad", *JACS], ["vee", "log", "adjoint"], 6, 4),
]
CASES = [(mod, name, "vec", k, n) for mod, vecs, _, k, n in GROUPS for name in vecs] + [
    (mod, name, "mat", k, n) for mod, _, mats, k, n in GROUPS for name in mats
]


def _ids(case):
    return f"{case[0].__name__.rsplit('.', 1)[1]}.{case[1]}"


@pytest.mark.parametrize("case", CASES, ids=[_ids(c) for c in CASES])
def test_a_wrong_trailing_shape_is_an_input_error_that_names_the_shape(case):
    mod, name, kind, k, n = case
    fn = getattr(mod, name)
    if kind == "vec":
        bad = [np.zeros(k + 1), np.zeros((2, k + 1)), np.zeros((2, 3, k + 1)), np.zeros(())]
        if k > 1:
            bad.append(np.zeros((2, k - 1)))
        good = np.zeros((2, k))
    else:
        bad = [np.eye(n + 1), np.zeros((2, n + 1, n + 1)), np.zeros((2, n, n - 1)), np.zeros(n)]
        good = np.tile(np.eye(n), (2, 1, 1))
    for b in bad:
        with pytest.raises(InputError, match=r"of shape \(\.\.\., .*got shape"):
            fn(b)
    out = fn(good)  # the right shape still works, one element and batch
    assert out.shape[0] == 2
    assert fn(good[0]).shape == out.shape[1:]


def test_the_silently_wrong_cases_of_before():
    rows = np.array([[0.1, 0.2, 0.3, 9.0], [0.0, 0.0, 0.0, 5.0]])
    with pytest.raises(InputError, match=r"\(\.\.\., 3\), got shape \(2, 4\)"):
        so3_lie.jac_left(rows)  # was two Jacobians of (0.1, 0.2, 0.3) and of 0
    with pytest.raises(InputError, match=r"\(\.\.\., 3\), got shape \(2, 4\)"):
        se2_lie.exp(rows)
    with pytest.raises(InputError, match=r"\(\.\.\., 3, 3\), got shape \(4, 4\)"):
        se2_lie.log(np.eye(4))  # was (0, 0, 0): a 4×4 read as an SE(2) matrix
    with pytest.raises(InputError, match=r"\(\.\.\., 1\), got shape \(2, 2\)"):
        so2_lie.exp(np.array([[0.1, 0.2], [0.3, 0.4]]))
    with pytest.raises(InputError, match=r"\(\.\.\., 3\), got shape \(4,\)"):
        so3_lie.hat(np.arange(4.0))


def test_se3_log_and_adjoint_take_the_top_rows_too():
    X = se3_lie.exp(np.array([0.3, -0.2, 0.1, 1.0, 2.0, 3.0]))
    np.testing.assert_array_equal(se3_lie.log(X[:3]), se3_lie.log(X))
    np.testing.assert_array_equal(se3_lie.adjoint(X[:3]), se3_lie.adjoint(X))
    np.testing.assert_allclose(se3_lie.adjoint(X[None, :3])[0], se3_lie.adjoint(X), atol=1e-15)
