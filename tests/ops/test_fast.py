"""The compiled kernels (posekit[fast], numba) against the numpy path: equal to 2 ulp of each
element's magnitude on seeded random samples and on the edge cases of the accuracy suite
(0, 1e-300, 1e-12, 1e-7, π exactly, π − 1e-9, gimbal-lock matrices, q vs −q, NaN, inf); the
dispatch rules (import stays light, small batches never load numba, POSEKIT_NO_COMPILE=1).

numba is installed by ``make test`` (requirements/test.txt): these tests run, never skip.
"""

import math
import os
import subprocess
import sys

import numpy as np
import pytest

from fast_helpers import both, compiled_kernels
from posekit.ops import euler, quat, se3, so3, vec

EPS = np.finfo(np.float64).eps


compiled = compiled_kernels()


def assert_ulp(ref, got, core, n=2.0, scale=None):
    """NaN where ref has NaN, the same infinities; elsewhere |got − ref| ≤ n ulp of the
    element's magnitude: its 2-norm (Frobenius for matrices) unless ``scale`` is given."""
    ref, got = np.asarray(ref), np.asarray(got)
    assert ref.shape == got.shape
    assert np.array_equal(np.isnan(ref), np.isnan(got))
    axes = tuple(range(-core, 0))
    with np.errstate(invalid="ignore"):
        if scale is None:
            finite = np.abs(np.where(np.isfinite(ref), ref, 0.0))
            big = np.max(finite, axis=axes, keepdims=True)  # scaled: no overflow at 1e308
            unit = finite / np.where(big > 0, big, 1.0)
            scale = big * np.sqrt(np.sum(unit * unit, axis=axes, keepdims=True))
        tol = n * np.spacing(np.maximum(scale, np.finfo(np.float64).tiny))
        fin = np.isfinite(ref)
        assert np.array_equal(fin, np.isfinite(got))
        assert np.all(np.abs(got - ref)[fin] <= np.broadcast_to(tol, ref.shape)[fin])
        same_inf = ~fin & ~np.isnan(ref)
        assert np.array_equal(ref[same_inf], got[same_inf])


def _unit_axes():
    e = np.eye(3)
    return np.concatenate([e, -e, [[1, 1, 0], [0, -1, 1], [1, 1, 1]] / np.sqrt([[2], [2], [3]])])


def rotvecs(rng):
    """Random vectors and the curated angles along several axes (incl. exact π and NaN/inf)."""
    angles = [0.0, 1e-300, 1e-160, 1e-12, 1e-7, 1e-3, 1.0, np.pi - 1e-9, np.pi, 2 * np.pi, 1e200]
    curated = (_unit_axes()[:, None, :] * np.array(angles)[None, :, None]).reshape(-1, 3)
    bad = np.array([[np.nan, 0, 0], [0, np.inf, 0], [-np.inf, 1, 2], [1e155, 1e155, 0]])
    return np.concatenate([rng.uniform(-4, 4, (4000, 3)), rng.standard_normal((500, 3)) * 1e-5,
                           curated, bad])  # fmt: skip


def quats(rng):
    q = quat.normalize(rng.standard_normal((4000, 4)))
    special = [[1, 0, 0, 0], [-1, 0, 0, 0], [0, 1, 0, 0], [0, 0, -1, 0], [0.0, -0.0, 0, 1],
               [-0.0, 0, 0, -1], [1, 1e-300, 0, 0], [1e-300, 1, 0, 0], [0.5, 0.5, 0.5, 0.5],
               [np.nan, 0, 0, 0], [1, np.inf, 0, 0], [0, 0, 0, 0]]  # fmt: skip
    return np.concatenate([q, -q[:100], np.array(special, dtype=float)])


def matrices(rng):
    """Rotations from the quaternions above, exact half turns, gimbal lock, NaN, inf, drift."""
    R = quat.matrix_from_quat(quat.normalize(rng.standard_normal((4000, 4))))
    half = np.array([np.diag(d) for d in ([1, -1, -1], [-1, 1, -1], [-1, -1, 1])], dtype=float)
    lock = euler.matrix_from_euler(
        [[0.3, np.pi / 2, 0.2], [-1.0, -np.pi / 2, 2.0], [2.0, np.pi / 2, -3.0]], "zy'x''"
    )
    near = so3.matrix_from_rotvec(_unit_axes() * (np.pi - 1e-9))
    tiny = so3.matrix_from_rotvec(_unit_axes() * 1e-12)
    bad = np.tile(np.eye(3), (3, 1, 1))
    bad[0, 0, 0], bad[1, 2, 1], bad[2, 1, 1] = np.nan, np.inf, -np.inf
    drift = R[:50] * (1 + 1e-9)
    return np.concatenate([R, half, lock, near, tiny, np.eye(3)[None], bad, drift])


def test_matrix_from_rotvec_and_so3_exp(rng):
    """The documented bound of 3 ulp: the compiled loop takes cos(θ/2) and sin(θ/2)/θ from
    polynomials (``_scalar.half_angle_poly``, ≤ 1.6 ulp against mpmath) where numpy takes libm's
    (≤ 1.2 ulp); the matrix moves by up to twice that (measured 2.25 ulp on 4.6e3 samples).
    Outside θ² ≤ 22 and for NaN/inf both run libm: 2 ulp."""
    v = rotvecs(rng)
    assert_ulp(*both(so3.matrix_from_rotvec, v), core=2, n=3.0)
    assert_ulp(*both(so3.exp, v[:4200].reshape(-1, 7, 3)), core=2, n=3.0)  # batch shape kept
    far = v[~(np.sum(np.minimum(np.abs(v), 1e100) ** 2, axis=-1) <= 22.0)]  # incl. NaN, inf
    assert len(far) > 100
    assert_ulp(*both(so3.matrix_from_rotvec, far), core=2)


def test_rotvec_from_matrix_and_so3_log(rng):
    R = matrices(rng)
    assert_ulp(*both(so3.rotvec_from_matrix, R), core=1)
    ref, got = both(so3.log, R[:4000].reshape(40, 100, 3, 3))
    assert got.shape == (40, 100, 3)
    assert_ulp(ref, got, core=1)


def test_quat_from_matrix_and_back(rng):
    R = matrices(rng)
    assert_ulp(*both(quat.quat_from_matrix, R), core=1)
    q = quats(rng)
    assert_ulp(*both(quat.matrix_from_quat, q), core=2)


def test_canonical_sign_and_unit_vectors(rng):
    q = quats(rng)
    assert_ulp(*both(quat.canonical, q), core=1, n=0)  # a sign flip: exact
    qz = q.copy()
    qz[:50, 0] = 0.0  # half turns: the first non-zero of x, y, z decides
    qz[50:60, :2] = -0.0
    assert_ulp(*both(quat.canonical, qz), core=1, n=0)
    for k in (2, 3, 4):
        v = rng.standard_normal((3000, k)) * 10.0 ** rng.integers(-300, 300, (3000, 1))
        v[:4] = [[0.0] * k, [np.nan] + [1.0] * (k - 1), [np.inf] + [1.0] * (k - 1), [1e308] * k]
        (d_ref, n_ref), (d_got, n_got) = both(vec.unit, v)
        assert_ulp(d_ref, d_got, core=1)
        assert_ulp(n_ref, n_got, core=0)
        assert n_got[3] == pytest.approx(1e308 * math.sqrt(k)) and n_got[0] == 0.0


def test_quaternion_product_broadcasts_one_and_many(rng):
    q1, q2 = quats(rng), quats(np.random.default_rng(7))
    assert_ulp(*both(quat.multiply, q1, q2), core=1)
    assert_ulp(*both(quat.multiply, q1[:1], q2), core=1)
    assert_ulp(*both(quat.multiply, q1, q2[3]), core=1)
    ref, got = both(quat.multiply, q1[:6, None], q2[None, :5])  # general broadcasting: numpy
    assert got.shape == (6, 5, 4)
    assert_ulp(ref, got, core=1)


def test_apply_compose_inverse(rng):
    R = matrices(rng)
    p = rng.standard_normal(R.shape[:-1]) * 10.0 ** rng.integers(-300, 300, (R.shape[0], 1))
    p[:3] = [[np.nan, 0, 0], [np.inf, 1, 1], [1e308, 1e308, 0]]
    assert_ulp(*both(so3.apply, R, p), core=1)
    assert_ulp(*both(so3.apply, R[7], p), core=1)  # one rotation, many points
    assert_ulp(*both(so3.apply, R, p[7]), core=1)
    assert_ulp(*both(so3.compose, R, R[::-1]), core=2)
    assert_ulp(*both(so3.compose, R[:1], R), core=2)
    X = se3.from_rt(R, p / 1e290)
    assert_ulp(*both(se3.compose, X, X[::-1]), core=2)
    assert_ulp(*both(se3.inverse, X), core=2)
    assert_ulp(*both(se3.apply, X, p), core=1)
    assert_ulp(*both(se3.apply_vectors, X, p), core=1)
    X = se3.from_rt(R[:4000], rng.standard_normal((4000, 3)))
    assert np.allclose(se3.compose(X, se3.inverse(X)), np.eye(4), atol=1e-14)  # T T⁻¹ = I


def test_orthonormality_and_is_rotation(rng):
    R = matrices(rng)
    assert_ulp(*both(so3.orthonormality_error, R), core=0, scale=1.0)  # entries of RᵀR
    mirror = R * np.array([1.0, 1.0, -1.0])  # det = -1: refused
    for M in (R, mirror):
        ref, got = both(so3.is_rotation, M)
        assert np.array_equal(ref, got)
    assert so3.is_rotation(R[:4000]).all() and not so3.is_rotation(mirror[:4000]).any()


def test_compiled_results_do_not_touch_inputs_and_keep_shapes(rng):
    q = quats(rng)[:4096].reshape(16, 256, 4)
    before = q.copy()
    R = quat.matrix_from_quat(q)
    assert R.shape == (16, 256, 3, 3) and np.array_equal(q, before)
    Rt = np.swapaxes(R, -1, -2)  # a non-contiguous view (SO3.inv)
    assert_ulp(*both(quat.quat_from_matrix, Rt), core=1)
    assert quat.matrix_from_quat(np.zeros((0, 4))).shape == (0, 3, 3)


def test_rotvec_formulas_agree_with_the_lecture_at_reference_angles():
    """Rodrigues written out: R = I + sin θ K + (1 − cos θ) K² (independent of both paths)."""
    for axis in _unit_axes():
        for theta in (1e-7, 0.5, 2.0, math.pi):
            K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
            ref = np.eye(3) + math.sin(theta) * K + (1 - math.cos(theta)) * K @ K
            got = so3.matrix_from_rotvec(np.tile(axis * theta, (2, 1)))
            assert np.allclose(got, ref, rtol=0, atol=4 * EPS)


def _run(code, **env):
    full = {k: v for k, v in os.environ.items() if k != "POSEKIT_NO_COMPILE"} | env
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=full)
    assert out.returncode == 0, out.stderr
    return out.stdout.strip()


LOADED = "import sys; print('numba' in sys.modules, posekit._fast._KERNELS is not None)"


def test_small_batches_never_load_numba_and_large_ones_do():
    small = "import numpy as np, posekit; posekit.SO3.from_rotvec(np.ones((100, 3))).as_quat();"
    assert _run(small + LOADED) == "False False"
    large = "import numpy as np, posekit; posekit.SO3.from_rotvec(np.ones((20000, 3))).as_quat();"
    assert _run(large + LOADED) == "True True"


def test_posekit_no_compile_forces_numpy():
    large = "import numpy as np, posekit; posekit.SO3.from_rotvec(np.ones((20000, 3))).as_quat();"
    assert _run(large + LOADED, POSEKIT_NO_COMPILE="1") == "False False"


@pytest.mark.parametrize(("value", "on"), [("1", False), ("yes", False), ("TRUE", False),
                                            ("0", True), ("false", True), (" Off ", True), ("", True)])  # fmt: skip
def test_posekit_no_compile_reads_yes_and_no(value, on):
    # "false" switched the compiled kernels off (only "" and "0" left them on)
    code = "import posekit._fast as f; print(f._STATE['enabled'])"
    assert _run(code, POSEKIT_NO_COMPILE=value) == str(on)


def test_unit4_is_scaled_unit_on_four_floats(rng):
    """The quaternion loop's normalisation (``unit4``) repeats ``scaled_unit`` operation for
    operation: both compiled loops give the same bits, zero, NaN, inf and extremes included."""
    from posekit._fast import _quat

    v = rng.standard_normal((3000, 4)) * 10.0 ** rng.integers(-300, 300, (3000, 1))
    special = [[0.0] * 4, [np.nan, 1, 1, 1], [np.inf, 1, 1, 1], [1e308] * 4, [-0.0, 0, 0, 1e-320],
               [1e-160, -1e-160, 0, 0], [np.inf, np.nan, 0, 0]]  # fmt: skip
    v = np.concatenate([v, special])
    d1, n1, d2, n2 = np.empty(v.shape), np.empty(len(v)), np.empty(v.shape), np.empty(len(v))
    _quat._unit(v, d1, n1)
    _quat._unit4(v, d2, n2)
    assert np.array_equal(d1, d2, equal_nan=True) and np.array_equal(n1, n2, equal_nan=True)


def test_group_products_use_the_compiled_compose_and_keep_the_drift_bound(rng):
    from posekit import SE3, SO3
    from posekit.groups._base import DRIFT_LIMIT, FRESH_DRIFT, PRODUCT_DRIFT

    R = matrices(rng)[:4000]
    a, b = SO3._unchecked(R), SO3._unchecked(R[::-1].copy())
    ref, got = both(lambda: (a @ b).as_matrix())
    assert_ulp(ref, got, core=2)
    X = SE3._unchecked(se3.from_rt(R, rng.standard_normal((4000, 3))))
    ref, got = both(lambda: (X @ X.inv()).as_matrix())
    assert_ulp(ref, got, core=2)
    assert np.allclose(got, np.eye(4), atol=1e-14)
    # drift bookkeeping: each product adds PRODUCT_DRIFT; past DRIFT_LIMIT one correction
    c = a
    for _ in range(DRIFT_LIMIT // PRODUCT_DRIFT + 2):
        c = c @ b
        assert c._drift <= DRIFT_LIMIT
    assert c._drift < DRIFT_LIMIT and so3.orthonormality_error(c.as_matrix()).max() < 1e-14
    assert c._drift >= FRESH_DRIFT


def test_active_kernels_follow_load_disable_and_enable():
    """``_fast.ACTIVE`` (the hot calls' one-lookup view of the kernels) is empty before the
    first load, under POSEKIT_NO_COMPILE=1 even after an explicit load, and after disable();
    full after enable(). The quaternion product takes the compiled loop only while it is."""
    code = (
        "import numpy as np, posekit._fast as f; from posekit.ops import quat\n"
        "from posekit._fast import _quat\n"
        "q = np.random.default_rng(1).standard_normal((3000, 4)); seen = [len(f.ACTIVE)]\n"
        "f.load(); seen.append('quat_multiply_serial' in f.ACTIVE)\n"
        "f.disable(); seen.append(len(f.ACTIVE)); ref = quat.multiply(q, q)\n"
        "f.enable(); seen.append('quat_multiply_serial' in f.ACTIVE)\n"
        "seen.append(bool(np.array_equal(quat.multiply(q, q), ref))); print(*seen)"
    )
    on = "0 True 0 True True"
    assert _run(code) == on
    assert _run(code, POSEKIT_NO_COMPILE="1") == "0 False 0 True True"
