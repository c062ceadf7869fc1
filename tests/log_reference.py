"""Reference helpers of the SO(3) log tests (tests/ops/test_log_accuracy.py,
tests/ops/test_log_refined.py): seeded angle sets, the 40-digit mpmath log, ulp errors."""

import mpmath as mp
import numpy as np


def axes(rng, n):
    u = rng.standard_normal((n, 3))
    return u / np.linalg.norm(u, axis=-1, keepdims=True)


def angle_sets(rng, n):
    """Seeded rotation vectors: uniform θ in [0, π], dense towards π (π − θ ≤ 1e-6 and
    ≤ 1e-14), π exactly, and small (θ log-uniform in [1e-13, 1])."""
    u = axes(rng, n)
    return {
        "uniform": u * rng.uniform(0.0, np.pi, n)[:, None],
        "near_pi": u * (np.pi - rng.uniform(0.0, 1e-3, n) ** 2)[:, None],
        "near_pi_1e-14": u * (np.pi - rng.uniform(0.0, 1e-7, n) ** 2)[:, None],
        "pi": u * np.pi,
        "small": u * np.exp(rng.uniform(-30.0, 0.0, n))[:, None],
    }


def exact_log(R):
    """The logarithm of the float matrix ``R`` in 40 digits: the same row of ``K`` (the largest
    diagonal entry), then ``2 atan2(|v|, |w|) v/|v|`` with the canonical sign, rounded."""
    with mp.workdps(40):
        m = [[mp.mpf(float(c)) for c in row] for row in R]
        d = [
            1 + m[0][0] + m[1][1] + m[2][2],
            1 + m[0][0] - m[1][1] - m[2][2],
            1 - m[0][0] + m[1][1] - m[2][2],
            1 - m[0][0] - m[1][1] + m[2][2],
        ]
        s01, s02, s03 = m[2][1] - m[1][2], m[0][2] - m[2][0], m[1][0] - m[0][1]
        s12, s13, s23 = m[0][1] + m[1][0], m[0][2] + m[2][0], m[1][2] + m[2][1]
        rows = [
            (d[0], s01, s02, s03),
            (s01, d[1], s12, s13),
            (s02, s12, d[2], s23),
            (s03, s13, s23, d[3]),
        ]
        k = max(range(4), key=lambda i: (d[i], -i))  # ties to the first
        w, x, y, z = rows[k]
        if w < 0 or (w == 0 and next(c for c in (x, y, z) if c != 0) < 0):
            w, x, y, z = -w, -x, -y, -z
        n = mp.sqrt(x * x + y * y + z * z)
        f = 2 * mp.atan2(n, w) / n
        return np.array([float(x * f), float(y * f), float(z * f)])


def ulps(got, ref):
    """Component errors in ulp of ``|ref|`` (the vector's scale)."""
    return np.abs(got - ref) / np.spacing(np.linalg.norm(ref, axis=-1, keepdims=True))


def exact_row_log(row):
    """``2 atan2(|v|, |w|) v/|v|`` of one float row ``(w, x, y, z)`` (any scale) in 40 digits,
    the canonical sign (``w > 0``, or at ``w = 0`` the first non-zero of x, y, z), rounded."""
    with mp.workdps(40):
        w, x, y, z = (mp.mpf(float(c)) for c in row)
        if w < 0 or (w == 0 and next(c for c in (x, y, z) if c != 0) < 0):
            w, x, y, z = -w, -x, -y, -z
        n = mp.sqrt(x * x + y * y + z * z)
        f = 2 * mp.atan2(n, w) / n
        return np.array([float(x * f), float(y * f), float(z * f)])


def moved_arctan2(k_max):
    """``np.arctan2`` (as it is now) with each finite non-zero result moved by ``k`` ulp, ``k``
    in ``[-k_max, k_max]`` a hash of the inputs' bits (as tests/simd_sim.py moves SVML's)."""
    real = np.arctan2
    c = np.uint64(0x9E3779B97F4A7C15)

    def arctan2(y, x, *args, **kw):
        r = np.asarray(real(y, x, *args, **kw))
        by = np.abs(np.asarray(y, dtype=np.float64)).view(np.uint64)
        bx = np.abs(np.asarray(x, dtype=np.float64)).view(np.uint64)
        with np.errstate(over="ignore"):
            h = ((by * c) ^ bx) * c
        k = (h >> np.uint64(40)).astype(np.int64) % (2 * k_max + 1) - k_max
        k = np.where(np.isfinite(r) & (r != 0), k, 0)
        return (r.view(np.int64) + k).view(np.float64)

    return arctan2
