"""The quaternion product's compiled loop (issue #16): one row a step in one vector register
(``posekit._fast._lanes``, the formula's lanes form), and the resolved overload of the common
``(n, 4) x (n, 4)`` call, against the numpy path bit for bit
(the same operations in the same order), the Hamilton product written out in numpy, and
numpy-quaternion's compiled ufunc; every branch (equal rows, a single quaternion on either
side, general broadcasting), every vector tail (n mod 4), NaN/inf/±0/huge/subnormal entries,
layouts the resolved overload must not take (Fortran, strided, read-only, unaligned), and shape
errors.
"""

import numpy as np
import pytest
import quaternion as npq  # numpy-quaternion, a peer (requirements/bench.txt)
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from fast_helpers import both, compiled_kernels
from posekit import InputError
from posekit._fast import _quat
from posekit.ops import quat

compiled = compiled_kernels("quat_multiply", "quat_multiply_rows", "quat_multiply_serial")

SPECIAL = [np.nan, np.inf, -np.inf, 0.0, -0.0, 1e308, -1e-308, 5e-324, 1e154, 1.0]


def hamilton(q1, q2):
    """The product written out in numpy (lecture: ``(s₁ s₂ − v₁·v₂, s₁ v₂ + s₂ v₁ + v₁ × v₂)``)."""
    q1, q2 = np.broadcast_arrays(np.asarray(q1, float), np.asarray(q2, float))
    s1, v1, s2, v2 = q1[..., 0], q1[..., 1:], q2[..., 0], q2[..., 1:]
    with np.errstate(invalid="ignore", over="ignore"):
        s = s1 * s2 - np.sum(v1 * v2, axis=-1)
        v = s1[..., None] * v2 + s2[..., None] * v1 + np.cross(v1, v2)
    return np.concatenate([s[..., None], v], axis=-1)


def samples(rng, n):
    """Unit quaternions, random magnitudes and the special values mixed in."""
    q = rng.standard_normal((n, 4)) * 10.0 ** rng.integers(-5, 5, (n, 1))
    k = min(n, 40)
    q[:k] = rng.choice(SPECIAL, (k, 4))
    return q


@pytest.mark.parametrize("n", [1, 2, 3, 4, 5, 7, 8, 9, 1000, 4097])
def test_compiled_equals_numpy_bit_for_bit_at_every_tail(rng, n):
    q1, q2 = samples(rng, n), samples(rng, n)
    ref, got = both(quat.multiply, q1, q2)
    np.testing.assert_array_equal(got, ref)  # NaN where NaN; the same bits elsewhere
    second = quat.multiply(q1, q2)  # again: the same resolved overload
    np.testing.assert_array_equal(second, ref)
    assert _quat.serial_loop() is not _quat._quat_multiply  # the overload, not the dispatcher


def _bits(x):
    """The bits of ``x``, every NaN as one value (a NaN's sign bit carries no meaning)."""
    b = np.ascontiguousarray(x).view(np.int64).copy()
    b[np.isnan(x)] = -1
    return b


@pytest.mark.parametrize("n", [1, 3, 4, 1000])
def test_the_vector_register_form_gives_the_scalar_formulas_bits(rng, n):
    """Each lane of the register form sums ``((w ± x) ± y) ± z`` as ``_scalar.quat_multiply``
    does, and ``s - t`` is ``s + (-t)`` exactly: the same bits, signed zeros included (which
    ``assert_array_equal`` would not tell apart), on both one-row broadcasts too."""
    from posekit.ops._scalar import quat_multiply as formula

    q1, q2 = samples(rng, n), samples(rng, n)
    zeros = np.array([[0.0, -0.0, 0.0, -0.0], [-0.0, -0.0, -0.0, -0.0], [0.0, 0.0, 0.0, 0.0]])
    q1[: min(n, 3)], q2[: min(n, 3)] = zeros[: min(n, 3)], zeros[::-1][: min(n, 3)]
    with np.errstate(all="ignore"):
        for a, b in ((q1, q2), (q1[:1], q2), (q1, q2[:1])):
            ref = np.array(
                [formula(*x, *y) for x, y in zip(*np.broadcast_arrays(a, b), strict=True)]
            )
            out = np.empty(ref.shape)
            _quat._quat_multiply(a, b, out)
            np.testing.assert_array_equal(_bits(out), _bits(ref))
        inplace = q1.copy()  # out may be an operand: both are read before it is written
        _quat._quat_multiply(inplace, q2, inplace)
        np.testing.assert_array_equal(_bits(inplace), _bits(quat.multiply(q1, q2)))


def test_against_the_written_out_product_and_numpy_quaternion(rng):
    q1, q2 = quat.normalize(rng.standard_normal((2, 5000, 4)))
    got = quat.multiply(q1, q2)
    np.testing.assert_allclose(got, hamilton(q1, q2), rtol=0, atol=4e-16)
    peer = npq.as_float_array(npq.as_quat_array(q1) * npq.as_quat_array(q2))
    np.testing.assert_array_equal(got, peer)  # the same formula, the same order of operations


@pytest.mark.parametrize("n", [1, 3, 6, 1001])
def test_a_single_quaternion_on_either_side_and_general_broadcasting(rng, n):
    q1, q2 = samples(rng, n), samples(rng, n)
    for a, b in [(q1[:1], q2), (q1, q2[:1]), (q1[0], q2), (q1, q2[0]), (q1.reshape(n, 1, 4), q2)]:
        ref, got = both(quat.multiply, a, b)
        np.testing.assert_array_equal(got, ref)
    u1, u2 = quat.normalize(q1), quat.normalize(rng.standard_normal((n, 4)))
    for a, b in [(u1[:1], u2), (u1, u2[:1]), (u1[0], u2), (u1, u2[0]), (u1.reshape(n, 1, 4), u2)]:
        np.testing.assert_allclose(quat.multiply(a, b), hamilton(a, b), rtol=0, atol=4e-16)


def test_layouts_the_resolved_overload_does_not_take(rng):
    q1, q2 = samples(rng, 1001), samples(rng, 1001)
    ref = both(quat.multiply, q1, q2)[0]
    readonly = q1.copy()
    readonly.flags.writeable = False
    raw = np.zeros(1001 * 4 * 8 + 4, dtype=np.uint8)  # float64 at an odd byte offset
    unaligned = np.frombuffer(raw.data, dtype=np.float64, count=1001 * 4, offset=4).reshape(-1, 4)
    unaligned[...] = q1
    assert not unaligned.flags.aligned
    big_endian = q1.astype(">f8")
    strided = np.repeat(q1, 2, axis=0)[::2]
    for a in (np.asfortranarray(q1), strided, readonly, unaligned, big_endian, q1.tolist()):
        np.testing.assert_array_equal(quat.multiply(a, q2), ref)
        np.testing.assert_array_equal(quat.multiply(q2, a), both(quat.multiply, q2, q1)[0])


def test_inputs_are_never_modified_and_the_output_is_fresh(rng):
    q1, q2 = samples(rng, 100), samples(rng, 100)
    c1, c2 = q1.copy(), q2.copy()
    out = quat.multiply(q1, q2)
    np.testing.assert_array_equal(q1, c1)
    np.testing.assert_array_equal(q2, c2)
    assert not np.shares_memory(out, q1) and not np.shares_memory(out, q2)
    assert out.flags.c_contiguous and out.flags.writeable and out.shape == (100, 4)


@pytest.mark.parametrize(
    ("a", "b"),
    [
        ((5, 3), (5, 3)),
        ((5, 4), (5, 3)),
        ((3,), (4,)),
        ((4,), (2, 5)),
        ((), (4,)),
        ((5, 4, 1), (5, 4, 1)),
    ],
)
def test_a_last_axis_other_than_4_is_refused_by_name(a, b):
    with pytest.raises(InputError, match=r"expected quaternions of shape \(\.\.\., 4\)"):
        quat.multiply(np.ones(a), np.ones(b))


def test_the_single_product_is_the_batch_formula(rng):
    q1, q2 = samples(rng, 50), samples(rng, 50)
    batch = quat.multiply(q1, q2)
    with np.errstate(invalid="ignore", over="ignore"):
        one = np.array([quat.multiply(a, b) for a, b in zip(q1, q2, strict=True)])
    np.testing.assert_array_equal(one, batch)


@given(
    arrays(np.float64, st.tuples(st.integers(1, 12), st.just(4))),
    arrays(np.float64, st.tuples(st.just(1), st.just(4))),
)
def test_property_any_floats_compiled_equals_numpy(q1, q0):
    q2 = q1[::-1].copy()
    for a, b in [(q1, q2), (q0, q1), (q1, q0)]:
        ref, got = both(quat.multiply, a, b)
        np.testing.assert_array_equal(got, ref)


def test_the_vector_register_form_on_a_cpu_without_avx():
    """CI may run on another CPU: compiled for plain x86-64 / SSE2 (``NUMBA_CPU_NAME=generic``,
    a fresh compile in a fresh process) the register form keeps the formula's bits."""
    import os
    import platform
    import subprocess
    import sys

    if platform.machine() not in ("x86_64", "AMD64"):
        pytest.skip("the generic CPU name is x86-64's")  # pragma: no cover - CI is x86-64
    code = (
        "import numpy as np\n"
        "from posekit._fast import _quat\n"
        "from posekit.ops._scalar import quat_multiply as f\n"
        "rng = np.random.default_rng(1)\n"
        "a, b = rng.normal(size=(2, 1001, 4))\n"
        "a[0], b[0] = [0.0, -0.0, 0.0, -0.0], [-0.0, -0.0, 0.0, 0.0]\n"
        "out = np.empty_like(a)\n"
        "_quat._quat_multiply(a, b, out)\n"
        "ref = np.array([f(*x, *y) for x, y in zip(a, b)])\n"
        "assert np.array_equal(out.view(np.int64), ref.view(np.int64))\n"
        "print('ok', _quat._quat_multiply.stats.cache_hits or 'compiled')\n"
    )
    env = {**os.environ, "NUMBA_CPU_NAME": "generic"}
    done = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert done.returncode == 0 and done.stdout.startswith("ok"), done.stderr[-2000:]
