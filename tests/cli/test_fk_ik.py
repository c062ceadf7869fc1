"""posekit fk / ik: the lecture's Puma 560, single poses, JSON, unreachable targets, batch files."""

import json

import numpy as np
import pytest

import posekit as pk
from cli_helpers import run, run_json
from posekit.cli.main import main

# The drawn pose θ = (0, 0, 90°, 0, 0, 0) by hand: d4 and d6 point along x0 (see test_dh.py).
DRAWN = np.array([[0, 0, 1, 0.92], [0, 1, 0, 0.15], [-1, 0, 0, 0], [0, 0, 0, 1.0]])
Q = [20.0, -40.0, 60.0, 10.0, 30.0, 45.0]


@pytest.fixture(scope="module")
def robot():
    return pk.puma560()


def test_fk_drawn_pose_reference(capsys):
    doc = run_json(capsys, "fk", "puma560", 0, 0, 90, 0, 0, 0)
    np.testing.assert_allclose(np.reshape(doc["to"]["matrix"]["values"], (4, 4)), DRAWN, atol=1e-15)
    np.testing.assert_allclose(doc["to"]["position"]["values"], [[0.92, 0.15, 0.0]], atol=1e-15)
    q = np.array(doc["to"]["quat"]["values"][0])  # R = R(y, 90°)
    np.testing.assert_allclose(q, [np.sqrt(0.5), 0, np.sqrt(0.5), 0], atol=1e-15)
    assert doc["frames"] == ["S0", "S6"] and doc["units"] == {"angles": "deg", "lengths": "m"}
    rc, out, _ = run(capsys, "fk", "puma560", 0, 0, 90, 0, 0, 0)
    assert rc == 0 and "T_6^0:" in out and "0.920000  0.150000  0.000000" in out


def test_fk_links_radians_and_several(capsys, robot):
    q = np.radians(Q)
    doc = run_json(capsys, "fk", "puma560", *q, "--radians", "--links")
    frames = robot.fk_all(q)
    for i, X in enumerate(frames, 1):
        np.testing.assert_allclose(
            np.reshape(doc["to"][f"T_{i}^0"]["values"], (4, 4)), X.as_matrix()
        )
    np.testing.assert_allclose(
        doc["to"]["T_6^0"]["values"], doc["to"]["matrix"]["values"], atol=1e-15
    )
    np.testing.assert_allclose(
        doc["to"]["ypr"]["values"][0], robot.fk(q).rotation.as_ypr(), atol=1e-15
    )  # radians out too
    two = run_json(capsys, "fk", "puma560", *Q, 0, 0, 90, 0, 0, 0, "--xyzw")
    assert two["to"]["quat"]["columns"] == ["x", "y", "z", "w"]  # rot's quat, as everywhere
    np.testing.assert_allclose(
        np.reshape(two["to"]["matrix"]["values"], (2, 4, 4)),
        robot.fk_matrix(np.array([Q, [0, 0, 90, 0, 0, 0]]), degrees=True),
        atol=1e-15,
    )


def test_ik_all_branches_from_fk(capsys, robot):
    doc = run_json(capsys, "ik", "puma560", "--fk", *Q)
    sol = robot.ik(robot.fk(Q, degrees=True))
    branches = doc["to"]["branches"]
    assert branches["columns"] == [f"q{j}" for j in range(1, 7)] and len(branches["values"]) == 8
    labels = zip(branches["shoulder"], branches["elbow"], branches["wrist"], strict=True)
    assert [" ".join(b) for b in labels] == list(sol.branches)
    np.testing.assert_allclose(branches["values"], np.degrees(sol.q), atol=1e-12)
    assert branches["within_limits"] == sol.within_limits.tolist()
    assert doc["reachable"] is True and doc["reason"] == ""
    assert any(np.allclose(q, Q, atol=1e-9) for q in branches["values"])  # the original is one
    rc, out, _ = run(capsys, "ik", "puma560", "--fk", *Q)
    table = [r for r in map(str.split, out.splitlines()) if len(r) > 1 and r[1] in ("r+", "r-")]
    assert rc == 0 and len(table) == 8 and table[3][-2] == "OUT" and table[2][-2] == "ok"


def test_ik_target_forms_agree_and_singular_flags(capsys):
    by_matrix = run_json(capsys, "ik", "puma560", "--matrix", *DRAWN.ravel())
    by_ypr = run_json(capsys, "ik", "puma560", "--xyz", 0.92, 0.15, 0, "--ypr", 0, 90, 0)
    s = np.sqrt(0.5)
    by_quat = run_json(capsys, "ik", "puma560", "--xyz", 0.92, 0.15, 0, "--quat", s, 0, s, 0)
    by_xyzw = run_json(
        capsys, "ik", "puma560", "--xyz", 0.92, 0.15, 0, "--quat", 0, s, 0, s, "--xyzw"
    )
    for other in (by_ypr, by_quat, by_xyzw):
        np.testing.assert_allclose(
            other["to"]["branches"]["values"], by_matrix["to"]["branches"]["values"], atol=1e-9
        )
    assert by_matrix["singular_elbow"] is True  # the drawn pose is elbow- and wrist-singular
    assert by_matrix["to"]["branches"]["singular_wrist"][0] is True


def test_ik_nearest(capsys, robot):
    doc = run_json(capsys, "ik", "puma560", "--fk", *Q, "--nearest", 0, 0, 0, 0, 0, 0)
    np.testing.assert_allclose(doc["to"]["nearest"]["values"][0], Q, atol=1e-9)
    assert list(doc["to"]) == ["nearest"] and doc["q_ref"] == [0.0] * 6
    q, found = robot.ik(robot.fk(Q, degrees=True)).nearest([0, -70, 120, 90, 5, -40], degrees=True)
    assert found
    near = run_json(capsys, "ik", "puma560", "--fk", *Q, "--nearest", 0, -70, 120, 90, 5, -40)
    np.testing.assert_allclose(near["to"]["nearest"]["values"][0], q, atol=1e-9)
    rc, out, _ = run(capsys, "ik", "puma560", "--fk", *Q, "--nearest", *Q)
    assert rc == 0 and "nearest to q_ref" in out


@pytest.mark.parametrize(
    ("target", "reason"),
    [
        (["--xyz", 2, 0, 0, "--ypr", 0, 0, 0], "beyond_reach"),
        (["--xyz", 0, 0, 0.06, "--ypr", 0, 0, 0], "inside_shoulder_cylinder"),
    ],
)
def test_ik_unreachable_exit_1_with_the_reason(capsys, target, reason):
    rc, out, err = run(capsys, "ik", "puma560", *target)
    assert rc == 1 and out == ""
    assert err.startswith("posekit: error: target pose unreachable") and reason in err


@pytest.mark.parametrize(
    ("target", "reason"),
    [
        (["--xyz", 2, 0, 0, "--ypr", 0, 0, 0], "beyond_reach"),
        (["--xyz", 0, 0, 0.06, "--ypr", 0, 0, 0], "inside_shoulder_cylinder"),
    ],
)
def test_ik_json_unreachable_prints_the_reachability_and_exits_1(capsys, robot, target, reason):
    rc, out, err = run(capsys, "ik", "puma560", *target, "--json")
    assert rc == 1 and err.startswith("posekit: error: target pose unreachable")
    doc = json.loads(out)
    assert doc["reachable"] is False and doc["reason"] == reason
    assert "to" not in doc and doc["error"] == err.removeprefix("posekit: error: ").strip()
    xyz = np.array(target[1:4], dtype=float)
    sol = robot.ik(pk.SE3(pk.SO3.identity(), xyz))
    assert doc["distance"] > 0 and doc["distance"] == pytest.approx(float(sol.distance))


def test_ik_json_nearest_without_a_branch_in_limits_exits_1(capsys, robot):
    X = robot.fk([0.0, 0.0, -90.0, 0.0, 0.0, 0.0], degrees=True)
    m = X.as_matrix().ravel().tolist()
    rc, out, err = run(capsys, "ik", "puma560", "--matrix", *m, "--nearest", *[0] * 6, "--json")
    doc = json.loads(out)
    assert rc == 1 and doc["reachable"] is True and doc["distance"] <= 0
    assert doc["reason"] == "no_branch_within_limits" and "nearest" not in doc
    assert "no solution within the joint limits" in err


def test_ik_no_branch_within_limits(capsys, robot):
    X = robot.fk([0.0, 0.0, -90.0, 0.0, 0.0, 0.0], degrees=True)  # q3 = -90° < -45°, arm folded
    sol = robot.ik(X)
    assert sol.reachable and not sol.within_limits.any()
    rc, out, _ = run(capsys, "ik", "puma560", "--matrix", *X.as_matrix().ravel().tolist())
    assert rc == 0 and "no branch within the joint limits" in out
    rc, _, err = run(
        capsys, "ik", "puma560", "--matrix", *X.as_matrix().ravel().tolist(), "--nearest", *[0] * 6
    )
    assert rc == 1 and "no solution within the joint limits" in err


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["fk", "puma560", 1, 2, 3], "expected joint angles q1..q6 as 6 numbers"),
        (["fk", "ur3", 0, 0, 0, 0, 0, 0], "unknown robot 'ur3'; known robots: iiwa14, panda, puma"),
        (["ik", "puma560"], "expected one target pose"),
        (["ik", "puma560", "--fk", *[0] * 6, "--xyz", 1, 0, 0], "expected one target pose"),
        (["ik", "puma560", "--xyz", 1, 0, 0], "--xyz needs the rotation"),
        (
            ["ik", "puma560", "--xyz", 1, 0, 0, "--ypr", 0, 0, 0, "--quat", 1, 0, 0, 0],
            "give one of --ypr or --quat",
        ),
        (["ik", "puma560", "--fk", *[0] * 6, "--ypr", 0, 0, 0], "--ypr goes with --xyz"),
        (["ik", "puma560", "--fk", 0, 0], "expected --fk joint angles as 6 numbers"),
        (["ik", "puma560", "--matrix", *[0] * 12], "expected --matrix as 16 numbers"),
        (["ik", "puma560", "--fk", *[0] * 6, "--nearest", 0], "expected --nearest joint"),
    ],
)
def test_usage_errors_exit_2(capsys, argv, message):
    with pytest.raises(SystemExit) as exc:
        main([str(a) for a in argv])
    assert exc.value.code == 2 and message in capsys.readouterr().err


def test_ik_bad_matrix_exit_1(capsys):
    M = np.eye(4)
    M[0, 0] = 2.0
    rc, _, err = run(capsys, "ik", "puma560", "--matrix", *M.ravel())
    assert rc == 1 and "expected a rotation matrix" in err


def test_batch_fk_then_ik_round_trip(capsys, tmp_path, robot):
    rng = np.random.default_rng(3)
    lo, hi = np.degrees(robot.qlim)
    q = rng.uniform(lo * 0.9, hi * 0.9, (40, 6))
    np.save(tmp_path / "q.npy", q)
    rc, _, _ = run(
        capsys, "fk", "puma560", "--input", tmp_path / "q.npy", "--output", tmp_path / "p.csv"
    )
    assert rc == 0
    text = (tmp_path / "p.csv").read_text().splitlines()
    assert text[0] == "x,y,z,qw,qx,qy,qz"
    poses = np.array([r.split(",") for r in text[1:]], dtype=float)
    X = robot.fk(q, degrees=True)
    np.testing.assert_allclose(poses[:, :3], X.translation, atol=1e-15)
    np.testing.assert_allclose(poses[:, 3:], X.rotation.as_quat(), atol=1e-15)
    with (tmp_path / "p.csv").open("a") as f:
        f.write("3,0,0,1,0,0,0\n")  # unreachable: found = 0, NaN angles
    rc, _, _ = run(
        capsys, "ik", "puma560", "--input", tmp_path / "p.csv", "--output", tmp_path / "j.npy"
    )
    assert rc == 0
    out = np.load(tmp_path / "j.npy")
    assert out.shape == (41, 7)
    assert np.all(out[:40, 6] == 1.0) and out[40, 6] == 0.0 and np.isnan(out[40, :6]).all()
    np.testing.assert_allclose(
        robot.fk(out[:40, :6], degrees=True).as_matrix(), X.as_matrix(), atol=1e-9
    )
    ref = robot.ik(X).nearest(np.zeros(6))[0]
    np.testing.assert_allclose(out[:40, :6], np.degrees(ref), atol=1e-9)


def test_ik_batch_works_in_small_blocks_to_bound_memory(capsys, tmp_path, robot, monkeypatch):
    import posekit.cli.ik as ik_cli

    n = ik_cli.IK_CHUNK_ROWS + 5
    q = np.tile(np.radians(Q), (n, 1))
    X = robot.fk(q)
    np.save(tmp_path / "poses.npy", np.concatenate([X.translation, X.rotation.as_quat()], axis=-1))
    sizes = []
    make = ik_cli.make_kernel

    def recording(*args, **kwargs):
        kernel = make(*args, **kwargs)
        return lambda a: (sizes.append(len(a)), kernel(a))[1]

    monkeypatch.setattr(ik_cli, "make_kernel", recording)
    rc, _, err = run(capsys, "ik", "puma560", "--input", tmp_path / "poses.npy",
                     "--output", tmp_path / "q.npy", "--nearest", *Q)  # fmt: skip
    assert rc == 0, err
    assert sizes == [ik_cli.IK_CHUNK_ROWS, 5] and ik_cli.IK_CHUNK_ROWS < 65_536
    np.testing.assert_allclose(np.load(tmp_path / "q.npy")[:, :6], np.tile(Q, (n, 1)), atol=1e-9)


@pytest.mark.parametrize(
    "argv",
    [
        ["--fk", *Q, "puma560"],
        ["--nearest", *Q, "puma560", "--fk", *Q],
        ["--precision", "3", "--fk", *Q, "puma560"],
    ],
)
def test_ik_robot_name_after_a_list_option(capsys, argv):
    rc, out, err = run(capsys, "ik", *argv)
    assert rc == 0, err
    tail = [a for a in argv if a != "puma560"]
    assert out == run(capsys, "ik", "puma560", *tail)[1]


@pytest.mark.parametrize("option", ["--fk", "--nearest", "--matrix", "--xyz", "--ypr"])
def test_ik_repeated_target_option_is_a_usage_error(capsys, option):
    values = {"--matrix": [*"1000010000100001"], "--xyz": ["0.9", "0.1", "0"]}.get(option, Q[:3])
    if option in ("--fk", "--nearest"):
        values = list(Q)
    with pytest.raises(SystemExit) as exc:
        main(["ik", "puma560", option, *map(str, values), option, *map(str, values)])
    assert exc.value.code == 2
    assert f"{option} given more than once" in capsys.readouterr().err


def test_fk_names_joints_outside_the_limits(capsys, robot):
    # fk computes any configuration, but says which joints a real arm could not reach
    rc, out, _ = run(capsys, "fk", "puma560", 0, 0, 90, 0, 0, 0, 10, 0, 300, 0, 0, 400)
    assert rc == 0
    lo, hi = np.rad2deg(robot.qlim[:, 2])
    assert f"outside the joint limits: row 2: q3 = 300 (limits {lo:g} .. {hi:g})" in out
    assert "q6 = 400" in out and "row 1:" not in out
    doc = run_json(capsys, "fk", "puma560", 0, 0, 300, 0, 0, 0)
    assert doc["from"]["within_limits"] == [False]
    assert run_json(capsys, "fk", "puma560", 0, 0, 90, 0, 0, 0)["from"]["within_limits"] == [True]


def test_fk_flags_gimbal_lock_of_its_ypr_and_prints_one_grid_per_configuration(capsys):
    rc, out, _ = run(capsys, "fk", "puma560", 0, 0, 90, 0, 0, 0, 0, 0, 0, 0, 0, 0)
    assert rc == 0
    assert "gimbal lock in ypr (row 1): the third angle is set to 0" in out  # pitch 90° at qd
    assert "T_6^0 [1]:" in out and "T_6^0 [2]:" in out and "m11" not in out
    doc = run_json(capsys, "fk", "puma560", 0, 0, 90, 0, 0, 0)
    assert doc["to"]["ypr"]["gimbal_lock"] == [True]
