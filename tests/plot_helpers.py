"""Read back what posekit.plot drew: segments by gid, and rendered pixels."""

import io

import numpy as np


def lines_by_gid(ax, gid):
    """The (k, 3) vertices of every line in ``ax`` with this gid."""
    return [np.column_stack(line.get_data_3d()) for line in ax.lines if line.get_gid() == gid]


def triad(ax, name):
    """Origin (3,) and the three drawn axis vectors (3, 3) as columns of frame ``name``."""
    segs = [lines_by_gid(ax, f"frame:{name}:{a}") for a in "xyz"]
    assert all(len(s) == 1 for s in segs), f"expected one triad named {name!r}"
    origin = segs[0][0][0]
    for s in segs:
        np.testing.assert_array_equal(s[0][0], origin)
    return origin, np.stack([s[0][1] - s[0][0] for s in segs], axis=1)


def non_white_fraction(fig, dpi=40):
    """Fraction of pixels that are not white in the rendered PNG."""
    from PIL import Image

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    img = np.asarray(Image.open(io.BytesIO(buf.getvalue())).convert("L"))
    return float(np.mean(img < 250)), img.shape
