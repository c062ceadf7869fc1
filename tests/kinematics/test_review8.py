"""Regressions found by the session-8 review of kinematics (each failed before its fix)."""

import numpy as np
import pytest

from posekit import SE3
from posekit.kinematics import puma560


def _base():
    # world z is the base's -y: a partial mask in world axes is not one in base axes
    return SE3.rx(np.pi / 2) @ SE3.from_translation([0.5, -0.2, 0.1])


@pytest.mark.parametrize("base", [None, "rotated"])
@pytest.mark.parametrize("batch", [False, True, 130])  # 130 targets: the compiled solver
def test_a_partial_position_mask_ignores_the_masked_out_axis_in_the_reach_test(base, batch):
    r = puma560(base=None if base is None else _base())
    # x, y of a reachable tool point, z far beyond the chain's reach: solvable in x, y
    q = np.array([0.3, -0.5, 1.0, 0.4, 0.7, -0.2])
    p = r.fk(q).translation + np.array([0.0, 0.0, 100.0])
    X = SE3.from_translation(p, frames=r.frames)
    mask = (0, 0, 0, 1, 1, 0)
    many = SE3.stack([X] * (2 if batch is True else int(batch))) if batch else X
    res = r.ik_numeric(many, mask=mask, rng=0)
    assert np.all(res.success), res.reason
    got = r.fk(res.q).translation
    assert np.allclose(got[..., :2], p[:2], atol=1e-9)
    # a target beyond reach in the masked-in axes is still refused without iterating
    far = SE3.from_translation(p + np.array([100.0, 0.0, 0.0]), frames=r.frames)
    many = SE3.stack([far] * (2 if batch is True else int(batch))) if batch else far
    res = r.ik_numeric(many, mask=mask, rng=0)
    assert np.all(res.reason == "beyond_reach")


_LOOP = """<robot name="r"><link name="root"/><link name="a"/><link name="b"/>
<joint name="j1" type="revolute"><parent link="b"/><child link="a"/></joint>
<joint name="j2" type="revolute"><parent link="a"/><child link="b"/></joint>
</robot>"""


@pytest.mark.parametrize("tip", [None, "a"])
def test_a_urdf_loop_beside_the_root_is_refused_not_walked_forever(tip):
    from posekit.errors import InputError
    from posekit.kinematics import Robot

    with pytest.raises(InputError, match="loop"):
        Robot.from_urdf(_LOOP, tip=tip)


_LATIN1 = (
    '<?xml version="1.0" encoding="ISO-8859-1"?>\n<robot name="bras \xe9">'
    '<link name="root"/><link name="a"/>'
    '<joint name="j" type="continuous"><parent link="root"/><child link="a"/></joint></robot>'
).encode("latin-1")


def test_a_urdf_in_its_declared_encoding_is_read_from_bytes_and_files(tmp_path):
    from posekit.kinematics import Robot

    path = tmp_path / "r.urdf"
    path.write_bytes(_LATIN1)
    for source in (_LATIN1, path, str(path)):
        r = Robot.from_urdf(source)
        assert r.n == 1 and r.name == "bras \xe9"


def test_a_urdf_with_undecodable_bytes_is_an_input_error(tmp_path):
    from posekit.errors import InputError
    from posekit.kinematics import Robot

    bad = _LATIN1.replace(b"ISO-8859-1", b"UTF-8")
    path = tmp_path / "bad.urdf"
    path.write_bytes(bad)
    for source in (bad, path):
        with pytest.raises(InputError, match="well-formed"):
            Robot.from_urdf(source)


def _gantry():
    from posekit.kinematics import Joint, Robot

    slide = Joint("prismatic", (1, 0, 0), name="x", qlim=(-10.0, 10.0))
    turn = Joint("revolute", (0, 0, 1), SE3.from_translation([0, 0, 0.5]), name="t")
    return Robot([slide, turn])


@pytest.mark.parametrize("q_start", [None, [0.0, 0.0], [-4.0, 0.0]])
def test_ik_path_never_shifts_a_prismatic_joint_by_2_pi(q_start):
    r = _gantry()
    q = np.array([[5.0, 0.1], [5.1, 0.2], [5.2, 0.3], [1.0, 0.4]])  # a 4.2 m move at the end
    X = r.fk(q)
    res = r.ik_path(X, q_start=q_start)
    assert np.all(res.success)
    assert np.allclose(res.q[:, 0], q[:, 0], atol=1e-9)  # metres: not shifted, not unwrapped
    assert np.allclose(r.fk(res.q).as_matrix(), X.as_matrix(), atol=1e-9)
    assert list(res.jumps) == [3]  # the 4.2 m step is a jump (wrapped by 2 pi it was not)


def test_ik_path_degrees_converts_only_the_revolute_joints_of_q_start():
    r = _gantry()
    q = np.array([[5.0, 0.1], [5.1, 0.2]])
    res = r.ik_path(r.fk(q), q_start=[5.0, np.degrees(0.1) + 360.0], degrees=True)
    assert np.allclose(res.q, q + [0.0, 2 * np.pi], atol=1e-9)  # revolute: nearest q_start


def test_ik_numeric_q_ref_batch_broadcasts_or_is_refused_before_solving():
    from posekit.errors import InputError

    r = puma560()
    q = r.random_q(0, 3)
    X = r.fk(q)
    with pytest.raises(InputError, match=r"q_ref .*\(2, 6\)"):
        r.ik_numeric(X, q_ref=np.zeros((2, 6)), rng=0)
    with pytest.raises(InputError, match=r"q_ref .*\(2, 6\)"):
        r.ik_numeric(X[0], q0=np.zeros((3, 6)), q_ref=np.zeros((2, 6)), rng=0)
    # a q_ref batch over the targets' batch: one solution per (reference, target)
    res = r.ik_numeric(X, q_ref=np.broadcast_to(q[None], (2, 3, 6)), rng=0)
    assert res.q.shape == (2, 3, 6) and np.all(res.success)
    assert np.allclose(r.fk_matrix(res.q), np.broadcast_to(X.as_matrix(), (2, 3, 4, 4)), atol=1e-9)
    one = r.ik_numeric(X[0], q_ref=np.zeros((2, 6)), rng=0)
    assert one.q.shape == (2, 6) and np.all(one.success)


def test_wrap_with_a_ref_batch_that_does_not_broadcast_names_both_shapes():
    from posekit.errors import InputError

    r = puma560()
    with pytest.raises(InputError, match=r"\(3,\) for q and \(2,\) for ref"):
        r.wrap(np.zeros((3, 6)), ref=np.zeros((2, 6)))
    q = np.full((3, 6), 7.0)
    assert r.wrap(q, ref=np.zeros((2, 1, 6))).shape == (2, 3, 6)


def test_panda_with_a_labelled_tool_takes_its_name_as_every_named_robot_does():
    from posekit.kinematics.robots import iiwa14, panda, ur5

    T = SE3.from_translation([0.0, 0.0, 0.1], frames=("flange", "gripper"))
    for make in (panda, ur5, iiwa14):
        assert make(tool=T).frames[1] == "gripper"
    p, bare = panda(tool=T), panda()
    assert p.fk(p.qr).frames == (p.frames[0], "gripper")
    assert np.allclose(p.fk_matrix(p.qr), bare.fk_matrix(bare.qr) @ T.as_matrix(), atol=1e-15)
    assert bare.frames == ("S0", "tool")


@pytest.mark.parametrize("qlim", [(1.0,), (1.0, 2.0, 3.0), 5.0, ("low", "high")])
def test_joint_and_dh_limits_that_are_not_a_pair_of_numbers_are_refused_clearly(qlim):
    from posekit.errors import InputError
    from posekit.kinematics import DHLink, Joint

    with pytest.raises(InputError, match=r"qlim as \(low, high\)"):
        Joint("revolute", qlim=qlim, name="j")
    with pytest.raises(InputError, match=r"qlim as \(low, high\)"):
        DHLink(0.0, 0.0, 0.0, qlim=qlim)
    assert DHLink(0.0, 0.0, 0.0, qlim=[-90, 90], degrees=True).qlim == (-np.pi / 2, np.pi / 2)
    assert Joint("prismatic", qlim=np.array([0, 1]), name="j").limits == (0.0, 1.0)


def test_random_q_takes_numpy_integer_sizes_and_names_a_bad_one():
    r = puma560()
    assert r.random_q(0, np.int64(3)).shape == (3, 6)
    assert np.array_equal(r.random_q(0, np.int64(3)), r.random_q(0, 3))
    assert r.random_q(0, (np.int64(2), 3)).shape == (2, 3, 6)
    with pytest.raises(TypeError, match="batch shape"):
        r.random_q(0, 3.0)


def test_ik_path_takes_a_list_of_poses_and_names_bad_input():
    from posekit.errors import InputError

    r = puma560()
    q = np.radians([[0, -40, 60, 10, 30, 45], [2, -42, 62, 9, 31, 44]])
    poses = [r.fk(qq) for qq in q]
    res = r.ik_path(poses, q[0])
    assert np.all(res.success) and np.allclose(res.q, q, atol=1e-9)
    with pytest.raises((InputError, TypeError), match="path of poses"):
        r.ik_path("abc")
    with pytest.raises(InputError, match="path of poses"):
        r.ik_path([[1.0, 2.0], [3.0]])


@pytest.mark.parametrize("change", ["modified", "five_rows", "prismatic", "alpha"])
def test_ur_refuses_a_table_its_closed_form_does_not_solve(change):
    from posekit.errors import InputError
    from posekit.kinematics import DHLink
    from posekit.kinematics.robots import ur5
    from posekit.kinematics.ur import UR

    links, kw = list(ur5().links), {}
    if change == "modified":
        kw["convention"] = "modified"  # FK modified, closed form standard: wrong q, valid True
    elif change == "five_rows":
        links = links[:5]
    elif change == "prismatic":
        links[1] = DHLink(links[1].alpha, links[1].a, links[1].d, joint="prismatic")
    else:
        links[0] = DHLink(0.0, 0.0, links[0].d)
    with pytest.raises(InputError, match="UR-type standard DH table"):
        UR(links, **kw)
    assert UR(ur5().links).n == 6


@pytest.mark.parametrize("n", [None, 2, 200])  # one pose, a numpy batch, the compiled loop
def test_ur_nearest_at_a_singular_wrist_reproduces_the_pose(n):
    from posekit.kinematics.robots import ur5

    r = ur5()
    q = np.array([0.3, -1.0, 1.2, -0.7, 0.0, 0.4])  # theta5 = 0: the wrist is singular
    X = r.fk_matrix(q)
    res = r.ik(X if n is None else np.broadcast_to(X, (n, 4, 4)))
    assert np.any(res.singular_wrist)
    for ref in (q, q + [0.0, 0.0, 0.0, 0.5, 0.0, 0.0], q + [0.0, 0.0, 0.0, 0.0, 0.0, 0.5]):
        qn, found = res.nearest(ref)
        assert np.all(found)
        # moving theta4 with theta6 is no self-motion of the UR wrist: it moved the tool 4 cm
        assert np.allclose(r.fk_matrix(qn), X, atol=1e-12)
    # with q_ref the closed form itself picks theta6 nearest the reference
    qn, found = r.ik(X, q_ref=q).nearest(q)
    assert found and np.allclose(r.fk_matrix(qn), X, atol=1e-12)


def test_puma_nearest_still_follows_its_wrist_self_motion():
    r = puma560()
    q = np.array([0.3, -1.0, 1.2, -0.7, 0.0, 0.4])
    X = r.fk_matrix(q)
    qn, found = r.ik(X).nearest(q + [0.0, 0.0, 0.0, 0.5, 0.0, 0.0])
    assert found and np.isclose(qn[3], -0.2) and np.isclose(qn[3] + qn[5], q[3] + q[5])
    assert np.allclose(r.fk_matrix(qn), X, atol=1e-12)
