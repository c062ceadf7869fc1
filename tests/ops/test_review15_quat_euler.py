"""Review 15, Euler conventions (``posekit.ops.euler``).

(1) A parsed :class:`EulerSequence` passed with a ``convention`` ignored it: ``from_euler(a,
    parse_sequence("zy'x''"), convention="extrinsic")`` built the intrinsic rotation, and a
    misspelt ``convention="Intrinsic"`` passed unnoticed. Now a contradicting or invalid
    convention is an ``EulerSequenceError`` (``problem="bad_convention"``); None or the
    sequence's own convention is accepted as before. (Failed before the fix.)
(2) Guards (they held before): the 24 conventions against scipy and transforms3d on seeded
    samples, through gimbal lock, on both the one-element and the batch path.
"""

import warnings

import numpy as np
import pytest
import transforms3d.euler as t3e
from scipy.spatial.transform import Rotation

from posekit import SO3
from posekit.errors import EulerSequenceError
from posekit.ops import euler

CONVENTIONS = [(s, c) for s in euler.SEQUENCES for c in ("intrinsic", "extrinsic")]


@pytest.mark.parametrize("given", ["zyx", "xzx"])
@pytest.mark.parametrize("extrinsic", [False, True])
def test_parsed_sequence_refuses_another_convention(given, extrinsic):
    sq = euler.parse_sequence(given, "extrinsic" if extrinsic else "intrinsic")
    own, other = ("extrinsic", "intrinsic") if extrinsic else ("intrinsic", "extrinsic")
    assert euler.parse_sequence(sq, own) is sq and euler.parse_sequence(sq) is sq
    a = np.array([0.3, 0.4, -1.1])
    for bad in (other, "Intrinsic", "fixed"):
        with pytest.raises(EulerSequenceError, match="contradicts") as info:
            SO3.from_euler(a, sq, convention=bad)
        assert info.value.problem == "bad_convention" and info.value.convention == bad
        with pytest.raises(EulerSequenceError, match="contradicts"):
            SO3.rx(0.2).as_euler(sq, convention=bad)
        with pytest.raises(EulerSequenceError, match="contradicts"):
            euler.gimbal_lock_mask(np.eye(3), sq, convention=bad)
    with pytest.raises(TypeError, match="convention must be"):
        euler.parse_sequence(sq, 1)  # type: ignore[arg-type]
    R = euler.matrix_from_euler(a, given, convention=own)
    np.testing.assert_array_equal(euler.matrix_from_euler(a, sq, convention=own), R)


def _scipy_seq(seq: str, convention: str) -> str:
    return seq.upper() if convention == "intrinsic" else seq


@pytest.mark.parametrize(("seq", "convention"), CONVENTIONS)
def test_against_scipy_and_transforms3d(rng, seq, convention):
    proper = seq[0] == seq[2]
    a = rng.uniform(-np.pi, np.pi, (300, 3))
    a[:, 1] = rng.uniform(0, np.pi, 300) if proper else rng.uniform(-np.pi / 2, np.pi / 2, 300)
    lock = (0.0, np.pi) if proper else (np.pi / 2, -np.pi / 2)
    a[:20, 1] = np.resize(lock, 20)  # exactly at gimbal lock
    R = euler.matrix_from_euler(a, seq, convention=convention)
    sp = _scipy_seq(seq, convention)
    np.testing.assert_allclose(R, Rotation.from_euler(sp, a).as_matrix(), atol=2e-15)
    axes = ("r" if convention == "intrinsic" else "s") + seq
    t3 = np.array([t3e.euler2mat(*x, axes=axes) for x in a[:40]])
    np.testing.assert_allclose(R[:40], t3, atol=2e-15)
    back = euler.euler_from_matrix(R, seq, convention=convention)
    np.testing.assert_allclose(
        euler.matrix_from_euler(back, seq, convention=convention), R, rtol=0, atol=2e-15
    )
    with warnings.catch_warnings():  # scipy warns at gimbal lock; posekit does not
        warnings.simplefilter("ignore", UserWarning)
        ref = Rotation.from_matrix(R).as_euler(sp)
    # the same rule at lock (third angle 0): the same angles, up to the (-π, π] wrap
    d = np.abs(np.remainder(back - ref + np.pi, 2 * np.pi) - np.pi)
    assert d[20:].max() < 1e-6 and d[:20].max() < 1e-9
    assert (back[:20, 2] == 0).all()
    one = np.array([euler.euler_from_matrix(r, seq, convention=convention) for r in R[:30]])
    np.testing.assert_allclose(one, back[:30], rtol=0, atol=1e-15)
