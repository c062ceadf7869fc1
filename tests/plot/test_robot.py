"""The Puma 560 drawn: the link line ends where FK says, the DH frames are fk_all's."""

import numpy as np
import pytest

pytest.importorskip("matplotlib")

from hypothesis import given, settings
from hypothesis.extra import numpy as hnp

import posekit as pk
from plot_helpers import lines_by_gid, non_white_fraction, triad
from posekit import plot
from strategies import angles

ROBOT = pk.puma560()
WITH_BASE_AND_TOOL = pk.puma560(
    base=pk.SE3(pk.SO3.rz(0.3), [0.5, -0.2, 0.8], frames=("world", "S0")),
    tool=pk.SE3.from_translation([0.0, 0.0, 0.12], frames=("S6", "tool")),
)


@settings(max_examples=15)
@given(q=hnp.arrays(np.float64, (6,), elements=angles))
def test_drawn_end_effector_lands_where_fk_says(q):
    for robot in (ROBOT, WITH_BASE_AND_TOOL):
        before = q.copy()
        ax = plot.draw_robot(robot, q)
        (links,) = lines_by_gid(ax, "links")
        np.testing.assert_allclose(links[-1], robot.fk(q).translation, rtol=0, atol=1e-12)
        np.testing.assert_array_equal(q, before)  # the caller's array is untouched


def test_links_run_through_the_base_and_every_dh_origin():
    q = np.deg2rad([20.0, -40.0, 60.0, 10.0, 30.0, 45.0])
    ax = plot.draw_robot(WITH_BASE_AND_TOOL, q)
    (links,) = lines_by_gid(ax, "links")
    expected = [[0.5, -0.2, 0.8]] + [X.translation for X in WITH_BASE_AND_TOOL.fk_all(q)]
    expected.append(WITH_BASE_AND_TOOL.fk(q).translation)
    np.testing.assert_allclose(links, expected, atol=1e-12)
    assert "world" in ax.get_xlabel()


def test_each_drawn_dh_frame_matches_fk_all():
    q = np.deg2rad([-30.0, 15.0, 100.0, -20.0, 50.0, 10.0])
    ax = plot.draw_robot(ROBOT, q, frames=True, length=0.05)
    origin, axes = triad(ax, "S0")
    np.testing.assert_array_equal(origin, np.zeros(3))
    np.testing.assert_array_equal(axes, 0.05 * np.eye(3))
    for i, X in enumerate(ROBOT.fk_all(q), 1):
        origin, axes = triad(ax, f"S{i}")
        np.testing.assert_allclose(origin, X.translation, atol=1e-12)
        np.testing.assert_allclose(axes, 0.05 * X.rotation.as_matrix(), atol=1e-12)


def test_degrees_read_as_degrees_and_read_only_input_is_fine():
    q_deg = np.array([0.0, 0.0, 90.0, 0.0, 0.0, 0.0])
    q_deg.flags.writeable = False
    a = lines_by_gid(plot.draw_robot(ROBOT, q_deg, degrees=True), "links")[0]
    b = lines_by_gid(plot.draw_robot(ROBOT, ROBOT.qd), "links")[0]
    np.testing.assert_allclose(a, b, atol=1e-15)


def test_bad_configurations_are_refused():
    with pytest.raises(ValueError, match=r"shape \(6,\), got \(2, 6\)"):
        plot.draw_robot(ROBOT, np.zeros((2, 6)))
    with pytest.raises(TypeError, match="DHRobot"):
        plot.draw_robot("puma", np.zeros(6))


def _titles(fig):
    return [ax.get_title() for ax in fig.axes]


def test_ik_figure_has_eight_3d_panels_titled_with_branch_and_validity():
    target = ROBOT.fk(np.deg2rad([20.0, -40.0, 60.0, 10.0, 30.0, 45.0]))
    sol = ROBOT.ik(target)
    fig = plot.plot_ik_branches(ROBOT, target)
    assert len(fig.axes) == 8 and all(ax.name == "3d" for ax in fig.axes)
    for b, (ax, title) in enumerate(zip(fig.axes, _titles(fig), strict=True)):
        assert title.startswith(f"{b}: {sol.branches[b]}\n")
        expected = "within limits" if sol.within_limits[b] else "outside limits"
        assert f"valid, {expected}" in title
        (links,) = lines_by_gid(ax, "links")  # each branch reaches the target
        np.testing.assert_allclose(links[-1], target.translation, atol=1e-9)
        np.testing.assert_allclose(links[-1], ROBOT.fk(sol.q[b]).translation, atol=1e-12)
        dashed = [line.get_linestyle() for line in ax.lines if line.get_gid() == "links"]
        assert dashed == (["-"] if sol.within_limits[b] else ["--"])
        origin, _ = triad(ax, "target")
        np.testing.assert_array_equal(origin, target.translation)
    assert "7 within limits" in fig.get_suptitle()  # the tour's target: 8 valid, 7 in limits
    assert 0.02 < non_white_fraction(fig, dpi=30)[0] < 0.9


def test_ik_figure_marks_unreachable_branches_invalid():
    far = pk.SE3.from_translation([2.0, 0.0, 0.0], frames=("S0", "S6"))
    fig = plot.plot_ik_branches(ROBOT, far)
    assert all("invalid" in t for t in _titles(fig))
    for ax in fig.axes:
        assert lines_by_gid(ax, "links") == []
        assert any(t.get_text() == "no solution" for t in ax.texts)


def test_ik_figure_names_the_singular_flags():
    fig = plot.plot_ik_branches(ROBOT, ROBOT.fk(ROBOT.qd), frames=False)  # elbow and wrist singular
    titles = _titles(fig)
    sol = ROBOT.ik(ROBOT.fk(ROBOT.qd))
    assert bool(sol.singular_elbow)
    assert all(
        "singular: " in t and "elbow" in t for t, ok in zip(titles, sol.valid, strict=True) if ok
    )
    with pytest.raises(ValueError, match="one target pose"):
        plot.plot_ik_branches(ROBOT, ROBOT.fk(np.zeros((2, 6))))


def test_ik_figure_needs_a_closed_form_solver_and_a_generic_chain_still_draws():
    two = pk.DHRobot.from_table([(0, 0.5, 0), (0, 0.3, 0)])
    with pytest.raises(TypeError, match="closed-form ik"):
        plot.plot_ik_branches(two, two.fk([0.1, 0.2]))
    ax = plot.draw_robot(two, [0.3, -0.6], frames=True)
    (links,) = lines_by_gid(ax, "links")
    np.testing.assert_allclose(links[-1], two.fk([0.3, -0.6]).translation, atol=1e-12)
    assert len(links) == 3  # base, S1, S2
