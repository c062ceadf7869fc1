"""Hypothesis strategies shared by the tests."""

import numpy as np
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

finite = st.floats(-1e3, 1e3, allow_nan=False, allow_infinity=False)
angles = st.floats(-2 * np.pi, 2 * np.pi, allow_nan=False)
vec3 = hnp.arrays(np.float64, (3,), elements=finite)
unit_quat = (
    hnp.arrays(np.float64, (4,), elements=st.floats(-1, 1))
    .filter(lambda q: np.linalg.norm(q) > 1e-3)
    .map(lambda q: q / np.linalg.norm(q))
)
batch_shapes = hnp.array_shapes(min_dims=0, max_dims=3, min_side=1, max_side=4)
