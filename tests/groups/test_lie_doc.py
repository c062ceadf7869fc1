"""docs/lie.md runs as a doctest, and its figure (screw vs decoupled) draws what it says."""

import numpy as np
import pytest

import posekit as pk
from doc_helpers import run_page


def test_lie_chapter_doctests_pass():
    result = run_page("lie.md")
    assert result.attempted > 30  # the whole page ran, not an empty parse
    assert result.failed == 0, f"{result.failed} of {result.attempted} lie.md examples failed"


def test_interpolation_figure_draws_both_paths_and_the_screw_axis():
    pytest.importorskip("matplotlib")
    from posekit.plot.interpolation import plot_interpolation

    X0 = pk.SE3.identity(frames=("W", "A"))
    X1 = pk.SE3.exp([0.0, 0.0, np.pi / 2, 1.0, 0.0, 0.5], frames=("W", "A"))
    before = X1.as_matrix()
    fig = plot_interpolation(X0, X1, steps=5)
    screw_ax, line_ax = fig.axes
    t = np.linspace(0, 1, 80)
    for ax, method in ((screw_ax, "screw"), (line_ax, "decoupled")):
        (path,) = [ln for ln in ax.lines if ln.get_gid() == f"path:{method}"]
        want = X0.interpolate(X1, t, method=method).translation
        np.testing.assert_allclose(np.column_stack(path.get_data_3d()), want, atol=1e-12)
    (axis,) = [ln for ln in screw_ax.lines if ln.get_gid() == "screw-axis"]
    pts = np.column_stack(axis.get_data_3d())
    np.testing.assert_allclose(pts[:, :2], [[0.0, 2 / np.pi]] * 2, atol=1e-12)  # through ω×v/|ω|²
    np.testing.assert_array_equal(X1.as_matrix(), before)
    with pytest.raises(pk.InputError, match="single poses"):
        plot_interpolation(pk.SE3.identity(2), X1)
