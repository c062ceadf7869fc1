"""Bad input gets a clear error or NaN — never a crash, a warning, a silently wrong finite answer,
or a modified input array (properties over hypothesis-generated arrays)."""

import warnings

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from posekit import SE2, SE3, SO2, SO3

wild = st.floats(allow_nan=True, allow_infinity=True, width=64)


def _arrays(trailing):
    shapes = hnp.array_shapes(min_dims=0, max_dims=2, max_side=3).map(lambda s: s + trailing)
    return hnp.arrays(np.float64, shapes, elements=wild)


CONSTRUCTORS = [
    (SO3.from_quat, (4,)),
    (SO3.from_xyzw, (4,)),
    (SO3.from_rotvec, (3,)),
    (SO3.from_matrix, (3, 3)),
    (lambda a: SO3.from_euler(a, "zy'x''"), (3,)),
    (lambda a: SO3.from_euler(a, "zxz", convention="extrinsic"), (3,)),
    (SE3.from_matrix, (4, 4)),
    (SE3.from_translation, (3,)),
    (SO2.from_matrix, (2, 2)),
    (SE2.from_matrix, (3, 3)),
    (lambda a: SO3.rx(a[..., 0]), (1,)),
    (lambda a: SO3.from_axis_angle(a[..., :3], a[..., 3]), (4,)),
    (lambda a: SO3.from_ypr(a[..., 0], a[..., 1], a[..., 2]), (3,)),
    (lambda a: SO2.from_angle(a[..., 0]), (1,)),
    (lambda a: SE2.from_xytheta(a[..., 0], a[..., 1], a[..., 2]), (3,)),
    (lambda a: SE3(SO3.identity(), a), (3,)),
]

VALID = {
    (3, 3): SO3.random(rng=1).as_matrix(),
    (4, 4): SE3.random(rng=2).as_matrix(),
    (2, 2): SO2.from_angle(0.4).as_matrix(),
}


@pytest.mark.parametrize(
    ("make", "trailing"),
    [(SO3.from_matrix, (3, 3)), (SE3.from_matrix, (4, 4)), (SO2.from_matrix, (2, 2))],
)
@given(
    row=st.integers(0, 3),
    col=st.integers(0, 3),
    bad=st.sampled_from([np.nan, np.inf, -np.inf]),
    batch=st.booleans(),
)
def test_one_non_finite_entry_spoils_the_whole_element(make, trailing, row, col, bad, batch):
    n = trailing[0]
    m = VALID[trailing].copy()
    m[row % n, col % n] = bad
    a = np.stack([VALID[trailing], m]) if batch else m
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        out = make(a).as_matrix()
    spoiled = out[1] if batch else out
    assert np.isnan(spoiled).all()
    if batch:
        np.testing.assert_allclose(out[0], VALID[trailing], atol=1e-15)


@pytest.mark.parametrize(("make", "trailing"), CONSTRUCTORS)
@given(data=st.data())
def test_constructors_error_or_nan_never_wrong(make, trailing, data):
    a = data.draw(_arrays(trailing))
    keep = a.copy()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        try:
            obj = make(a)
        except ValueError as exc:
            assert "expected" in str(exc)
            np.testing.assert_array_equal(a, keep)
            return
        m = obj.as_matrix()
    np.testing.assert_array_equal(a, keep)
    n = m.shape[-1]
    k = 2 if isinstance(obj, SO2 | SE2) else 3
    R = m[..., :k, :k]
    finite_out = np.isfinite(m).all(axis=(-2, -1))
    finite_in = np.isfinite(a).reshape(a.shape[: a.ndim - len(trailing)] + (-1,)).all(axis=-1)
    # a non-finite input never gives a finite answer ...
    assert not (finite_out & ~finite_in).any()
    # ... and every finite answer is a valid group element
    good = R[finite_out]
    if good.size:
        err = np.abs(np.swapaxes(good, -1, -2) @ good - np.eye(k)).max()
        assert err < 1e-12
        assert n in (2, 3, 4)


@given(_arrays((3,)))
def test_apply_propagates_nan_and_keeps_input(p):
    keep = p.copy()
    X = SE3.random(rng=1)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        out = X.apply(p)
    np.testing.assert_array_equal(p, keep)
    finite_in = np.isfinite(p).all(axis=-1)
    assert np.isfinite(out[finite_in]).all()


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda: SO3.from_quat(np.zeros((2, 4))), "zero quaternion"),
        (lambda: SO3.from_quat(np.zeros(3)), r"shape \(\.\.\., 4\), got \(3,\)"),
        (lambda: SO3.from_matrix(np.zeros((3, 4))), r"shape \(\.\.\., 3, 3\), got \(3, 4\)"),
        (lambda: SO3.from_euler([0, 0, 0], "zyy", convention="intrinsic"), "xyz"),
        (lambda: SO3.from_euler([0, 0, 0], "zyx"), "convention"),
        (lambda: SO3.from_euler([0, 0, 0], "ZYX", convention="extrinsic"), "scipy"),
        (lambda: SE3.from_matrix(np.eye(4) * 2), "bottom row"),
        (lambda: SO3.from_matrix([[1, 2, 3], [4, 5]]), "expected rotation matrices"),
        (lambda: SE3(np.eye(3), [1, 2]), r"translations of shape \(\.\.\., 3\), got \(2,\)"),
    ],
)
def test_clear_messages(call, message):
    with pytest.raises(ValueError, match=message):
        call()


def test_non_numeric_is_a_type_error():
    with pytest.raises(TypeError, match="real numbers"):
        SO3.from_rotvec(np.array(["1", "2", "3"]))
    with pytest.raises(TypeError, match="real numbers"):
        SE3.identity().apply(np.array([1j, 0, 0]))


def test_every_refusal_is_an_input_error():
    # the library's refusals share one type, so callers (and the CLI) can tell them from bugs
    import posekit as pk

    refusals = [
        lambda: pk.SO3.from_quat([0.0, 0.0, 0.0, 0.0]),
        lambda: pk.SO3.from_matrix(2 * np.eye(3)),
        lambda: pk.SO3.from_euler([0.1, 0.2, 0.3], "xyz"),
        lambda: pk.SE3.from_translation([1.0, 2.0]),
        lambda: pk.geodesy.ecef_from_geodetic([95.0, 0.0, 0.0], degrees=True),
        lambda: pk.puma560().fk([0.0] * 5),
        lambda: pk.SE3.identity(frames=("A", "B")) @ pk.SE3.identity(frames=("C", "D")),
    ]
    for refuse in refusals:
        with pytest.raises(pk.InputError):
            refuse()
    assert issubclass(pk.InputError, ValueError) and issubclass(pk.FrameError, pk.InputError)
