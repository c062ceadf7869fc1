"""Review 12 (revfast): the geodesy kernels' outcome does not hang on the compiled extra.

Both paths run in one process (tests/fast_helpers.py): the numpy blocks, then the compiled
loop with the points it leaves to numpy.
"""

from __future__ import annotations

import numpy as np
import pytest

from fast_helpers import compiled_kernels, on_path
from posekit.errors import LatitudeError
from posekit.geodesy import (
    aer_from_geodetic,
    ecef_from_geodetic,
    enu_from_geodetic,
    ned_from_geodetic,
)

compiled = compiled_kernels("ecef_from_geodetic", "local_from_geodetic")


def _batch(shape: tuple[int, ...]) -> np.ndarray:
    rng = np.random.default_rng(12)
    n = int(np.prod(shape))
    g = np.column_stack(
        [rng.uniform(-90, 90, n), rng.uniform(-180, 180, n), rng.uniform(-1e3, 1e4, n)]
    )
    return g.reshape(shape + (3,))


@pytest.mark.parametrize("path", ["numpy", "compiled"])
@pytest.mark.parametrize(
    "convert", [enu_from_geodetic, ned_from_geodetic, aer_from_geodetic, ecef_from_geodetic]
)
@pytest.mark.parametrize("shape, at", [((40000,), (20000,)), ((200, 200), (100, 7))])
def test_a_refused_latitude_is_named_at_its_batch_index(path, convert, shape, at):
    """A latitude beyond 90° deep in a batch of one origin: the error names that point's index
    in the caller's batch (before: ENU/NED/AER named its index in the numpy block, 3616 of
    (20000,), or in the compiled loop's left-out points, 0), and the first such point."""
    g = _batch(shape)
    g[at] = (91.0, 0.0, 0.0)
    later = (shape[0] - 1,) + at[1:]
    g[later] = (95.0, 0.0, 0.0)
    args = (g,) if convert is ecef_from_geodetic else (g, [10.0, 20.0, 0.0])
    with pytest.raises(LatitudeError) as info:
        on_path(path, lambda: convert(*args, degrees=True))
    where = at[0] if len(at) == 1 else at
    assert f"got 91.0 (degrees) at index {where};" in str(info.value)
    assert info.value.index == at
    assert info.value.value == 91.0


def test_degrees_of_any_truthy_type_reuses_the_compiled_loop():
    """``np.True_`` (and, before session 16, ``degrees=1``, ``0`` or ``None``, read by their
    truth value): the compiled forward loop was specialised anew for each type (a 2-5 s
    compile and a new cache entry each); it is handed a bool now, so its signatures stay
    those of bool. Since session 16 a flag is True/False or a numpy.bool_: the numbers are
    refused (posekit._options.flag; tests/test_review16_flags.py)."""
    from posekit import InputError
    from posekit._fast import _geodesy

    g = _batch((3000,))
    ref = ecef_from_geodetic(g, degrees=True)
    np.testing.assert_array_equal(ecef_from_geodetic(g, degrees=np.True_), ref)
    enu_ref = enu_from_geodetic(g, [10.0, 20.0, 0.0], degrees=True)
    got = enu_from_geodetic(g, [10.0, 20.0, 0.0], degrees=np.True_)
    np.testing.assert_array_equal(got, enu_ref)
    ecef_from_geodetic(np.radians(g), degrees=np.False_)
    for deg in (1, 1.0, 0, None):
        with pytest.raises(InputError, match="expected degrees=True or False"):
            ecef_from_geodetic(g, degrees=deg)
    kinds = {str(sig[4]) for sig in _geodesy._forward.signatures}  # (g, a, e2, e2m, degrees, ...)
    kinds |= {str(sig[1]) for sig in _geodesy._forward_reduce.signatures}  # (g, degrees, ...)
    assert kinds == {"bool"}
