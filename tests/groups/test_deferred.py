"""Large ``SO3.from_quat`` / ``SO3.from_rotvec`` batches build their matrices on first use
(``posekit.groups._deferred``): the same bits as the eager constructor, on both paths; the
caller's array copied, never aliased; zero quaternions refused at construction; every entry
point (methods, operators, ``len``, ``repr``, pickling, copies, threads) turns the element into
a plain ``SO3`` before it runs; ``as_matrix()`` before that keeps nothing (one batch of
matrices allocated, not two)."""

from __future__ import annotations

import copy
import operator
import pickle
import threading
import tracemalloc

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fast_helpers import on_path
from posekit import SE3, SO3, InputError
from posekit.groups._deferred import DEFER_AT
from posekit.ops import quat, so3

N = DEFER_AT * 3 + 7  # deferred, several kernel blocks and a partial one
PATHS = ["numpy", "compiled"]


def quats(rng, n=N):
    q = rng.standard_normal((n, 4)) * 10.0 ** rng.uniform(-3, 3, (n, 1))
    q[5] = [1e-200, 0.0, 3e-201, 0.0]  # squares underflow: not zero, rescaled
    q[6] = [1e200, -1e200, 0.0, 1.0]  # squares overflow: rescaled
    q[7] = [np.nan, 0.0, 0.0, 1.0]  # a NaN matrix
    q[8] = [np.inf, 0.0, 0.0, 0.0]
    return q


def rotvecs(rng, n=N):
    v = rng.standard_normal((n, 3)) * rng.choice([1e-9, 1e-4, 1.0, 3.0, 1e3], (n, 1))
    v[3] = [np.pi, 0.0, 0.0]
    v[4] = [0.0, 0.0, 0.0]
    v[5] = [np.nan, 1.0, 0.0]
    return v


def deferred(x):
    return type(x) is not SO3 and isinstance(x, SO3)


@pytest.mark.parametrize("path", PATHS)
def test_the_same_bits_as_the_eager_kernels_on_both_paths(rng, path):
    q, v = quats(rng), rotvecs(rng)
    for make, ref in (
        (lambda: SO3.from_quat(q), lambda: quat.matrix_from_any_quat(q)[0]),
        (lambda: SO3.from_rotvec(v), lambda: so3.matrix_from_rotvec(v)),
        (lambda: SO3.from_rotvec(v, degrees=True), lambda: so3.matrix_from_rotvec(np.deg2rad(v))),
        (lambda: SO3.from_xyzw(q[:, [1, 2, 3, 0]]), lambda: quat.matrix_from_any_quat(q)[0]),
    ):
        expected = on_path(path, ref)
        R = on_path(path, make)
        assert deferred(R)
        fresh = on_path(path, R.as_matrix)
        assert deferred(R)  # as_matrix() kept nothing
        stored = on_path(path, lambda R=R: R.as_matrix(copy=False))
        assert type(R) is SO3
        for got in (fresh, stored):
            np.testing.assert_array_equal(got, expected)


@pytest.mark.parametrize("n", [DEFER_AT - 1, DEFER_AT])
def test_the_threshold_and_the_eager_side_agree(rng, n):
    q = quats(rng, n)
    R = SO3.from_quat(q)
    assert deferred(R) == (n >= DEFER_AT)
    np.testing.assert_array_equal(R.as_matrix(), quat.matrix_from_any_quat(q)[0])
    assert type(SO3.from_quat(q[0])) is SO3 and type(SO3.from_rotvec(q[:3, :3])) is SO3


def test_the_callers_array_is_copied_not_aliased(rng):
    q = quats(rng)
    expected = quat.matrix_from_any_quat(q)[0]
    base = rng.standard_normal((N, 9))
    for given_q in (q.copy(), np.asfortranarray(q), q.copy()[:, :4]):
        R = SO3.from_quat(given_q)
        given_q[...] = 1.0  # the caller writes after construction
        np.testing.assert_array_equal(R.as_matrix(), expected)
    v = base[:, 2:5].copy()
    expected = so3.matrix_from_rotvec(v)
    for given_v in (base[:, 2:5], v):  # a strided view, the array itself
        R = SO3.from_rotvec(given_v)
        given_v[...] = 0.5
        np.testing.assert_array_equal(R.as_matrix(), expected)
    R = SO3.from_rotvec(expected[:, 0].tolist())  # a list: converted, owned
    assert deferred(R)


@pytest.mark.parametrize("at", [0, 1, 4096, N - 1])
def test_a_zero_quaternion_is_refused_at_construction_naming_the_first(rng, at):
    q = quats(rng, max(N, 4100))
    q[at] = [0.0, -0.0, 0.0, 0.0]
    q[-1] = 0.0
    with pytest.raises(InputError, match=f"got a zero quaternion at index {at}$"):
        SO3.from_quat(q)
    q2 = q.reshape(2, -1, 4)
    with pytest.raises(InputError, match="zero quaternion at index"):
        SO3.from_quat(q2)


def test_rows_summing_to_zero_are_not_zero(rng):
    """The zero test looks at rows whose sum is 0 (one BLAS product), then exactly."""
    q = quats(rng)
    q[::3] = [1.0, -1.0, 0.0, 0.0]
    q[1::3] = [0.5, 0.25, -0.75, 0.0]
    q[10] = [1e-320, -1e-320, 0.0, 0.0]  # subnormal, not zero
    R = SO3.from_quat(q)
    np.testing.assert_array_equal(R.as_matrix(), quat.matrix_from_any_quat(q)[0])
    q[N - 2] = 0.0
    with pytest.raises(InputError, match=f"at index {N - 2}$"):
        SO3.from_quat(q)


def test_every_entry_point_makes_it_a_plain_so3_first(rng):
    q = quats(rng)
    q[7:9] = [1.0, 0.0, 0.0, 0.0]  # finite, for the comparisons below
    M = quat.matrix_from_any_quat(q)[0]
    p = rng.standard_normal(3)
    ops = {
        "@": lambda R: R @ R,
        "@ point": lambda R: R @ p,
        "r@": lambda R: SO3.identity() @ R,
        "inv": lambda R: R.inv(),
        "[]": lambda R: R[2:9],
        "iter": lambda R: next(iter(R)),
        "len": len,
        "repr": repr,
        "str": str,
        "==": lambda R: operator.eq(R, SO3.from_matrix(M)),  # the type slot, not the method
        "shape": lambda R: R.shape,
        "as_quat": lambda R: R.as_quat(),
        "with_frames": lambda R: R.with_frames("A", "B"),
        "SE3": lambda R: SE3(R, [1.0, 2.0, 3.0]),
        "pickle": lambda R: pickle.loads(pickle.dumps(R)),
        "copy": copy.copy,
        "deepcopy": copy.deepcopy,
        "__class__": lambda R: R.__class__,
        "log": lambda R: R.log(),
    }
    for name, op in ops.items():
        R = SO3.from_quat(q)
        out = op(R)
        assert type(R) is SO3, name
        if isinstance(out, SO3 | SE3):
            assert type(out) in (SO3, SE3), name
    R = SO3.from_quat(q)
    assert R.__class__ is SO3 and isinstance(R, SO3)
    assert pickle.loads(pickle.dumps(SO3.from_quat(q))).allclose(SO3.from_matrix(M), 0.0)


def test_the_class_pickles_by_reference(rng):
    """Dask ships kernels with cloudpickle: a class named SO3 but not ``posekit...SO3`` went by
    value, and a worker's copy could not become the worker's SO3 ("object layout differs")."""
    import cloudpickle

    R = SO3.from_quat(quats(rng))
    cls = type(R)
    assert cls is not SO3 and cls.__name__ == "_DeferredSO3"
    for dumps in (pickle.dumps, cloudpickle.dumps):
        assert pickle.loads(dumps(cls)) is cls
        back = pickle.loads(dumps((cls, SO3.from_quat(quats(rng)))))
        assert back[0] is cls and type(back[1]) is SO3


def test_labels_and_missing_attributes(rng):
    R = SO3.from_rotvec(rotvecs(rng), frames=("A", "B"))
    assert deferred(R) and R.frames == ("A", "B")
    with pytest.raises(AttributeError, match="'SO3' object has no attribute 'nope'"):
        R.nope  # noqa: B018
    with pytest.raises(TypeError, match="two non-empty strings"):  # as the eager path says
        SO3.from_quat(quats(rng), frames=("A", 3))


def test_a_users_subclass_is_built_eagerly(rng):
    class MyRotation(SO3):
        __slots__ = ()

    R = MyRotation.from_quat(quats(rng))
    assert type(R) is MyRotation
    assert type(R @ R) is MyRotation


def test_threads_building_one_element_at_once_agree(rng):
    q = quats(rng, 20_000)
    expected = quat.matrix_from_any_quat(q)[0]
    for _ in range(5):
        R = SO3.from_quat(q)
        out: list[np.ndarray] = []
        go = threading.Barrier(4)

        def use(R=R, out=out, go=go):
            go.wait()
            out.append(R.inv().inv().as_matrix())

        threads = [threading.Thread(target=use) for _ in range(4)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        assert type(R) is SO3 and len(out) == 4
        for m in out:
            np.testing.assert_array_equal(m, expected)


def test_as_matrix_allocates_one_batch_of_matrices(rng):
    q = quats(rng, 50_000)
    SO3.from_quat(q[:5000]).as_matrix()  # kernels loaded
    matrices = q.shape[0] * 9 * 8
    tracemalloc.start()
    try:
        out = SO3.from_quat(q).as_matrix()
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert out.shape == (q.shape[0], 3, 3) and out.flags.writeable and out.flags.c_contiguous
    source = q.nbytes  # the element's own copy of the quaternions
    assert peak < matrices + source + matrices // 4  # was two batches of matrices


@settings(max_examples=25, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    n=st.integers(DEFER_AT, 3 * DEFER_AT),
    scale=st.integers(-150, 150),
)
def test_property_deferred_equals_the_kernels(seed, n, scale):
    rng = np.random.default_rng(seed)
    q = rng.standard_normal((n, 4)) * 10.0**scale
    v = rng.standard_normal((n, 3)) * 10.0 ** (scale / 50)
    R, S = SO3.from_quat(q), SO3.from_rotvec(v)
    np.testing.assert_array_equal(
        (R @ S).as_matrix(), so3.compose(quat.matrix_from_any_quat(q)[0], so3.matrix_from_rotvec(v))
    )
