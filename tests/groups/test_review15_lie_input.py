"""Review 15 (the Lie calculus): SO2's tangent taken as one number.

Found: ``SO2.exp(10**400)`` (and ``jac_left``, ``hat``, ``plus`` of it) raised a bare
``OverflowError: int too large to convert to float`` from the one-number fast path, where an
array of the same int (``SO3.exp([10**400, 0, 0])``) gives posekit's InputError.
"""

import numpy as np
import pytest

from posekit import SO2, SO3
from posekit.errors import InputError


@pytest.mark.parametrize(
    "call",
    [SO2.exp, SO2.jac_left, SO2.jac_right_inv, SO2.hat, lambda x: SO2.identity().plus(x)],
)
def test_an_int_beyond_float64_is_an_input_error_as_for_arrays(call):
    with pytest.raises(InputError, match="beyond the float64 range"):
        call(10**400)
    with pytest.raises(InputError, match="beyond the float64 range"):
        call(-(10**400))
    with pytest.raises(InputError, match="beyond the float64 range"):
        SO3.exp([10**400, 0, 0])  # the array path, as before


def test_ints_within_range_still_take_the_one_number_path():
    assert SO2.exp(3).allclose(SO2.from_angle(3.0), atol=0)
    big = 10**20  # not exact in float64: rounds as float() does
    np.testing.assert_array_equal(SO2.exp(big).as_matrix(), SO2.exp(float(big)).as_matrix())
    assert SO2.exp(np.int64(2)).allclose(SO2.from_angle(2.0), atol=0)


def test_twist_repr_of_huge_coordinates_shows_them_without_a_warning():
    """``np.round(x, 6)`` scales by 1e6: past ~1.8e302 it overflowed (a RuntimeWarning) and the
    repr showed ``inf`` for a finite 1.5e308."""
    import warnings

    from posekit import Twist

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        text = repr(Twist([1.5e308, -1e303, 0.25, 0.0, 0.0, 1.0], "B"))
    assert "1.5" in text and "e+308" in text and "inf" not in text and "frame='B'" in text
    assert repr(Twist([0.0, 0.0, 1.0, 0.0, -1.0, 0.0], "A")) == (
        "Twist([ 0.,  0.,  1.,  0., -1.,  0.], frame='A')"
    )


def test_group_repr_of_a_huge_translation_shows_it_without_a_warning():
    """The group repr rounded with np.round(m, 6), which overflowed past ~1.8e302 (a
    RuntimeWarning and inf for a finite translation); it shares Twist's rule now
    (posekit._array.rounded)."""
    import warnings

    from posekit import SE3

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        text = repr(SE3.from_translation([1.5e308, 0.0, 0.0]))
    assert "inf" not in text and "1.5e+308" in text
