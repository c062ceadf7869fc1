"""``posekit ik`` for robots without a closed form (the Panda, the iiwa, URDF chains):
numeric IK, one solution within the limits, the same on every run."""

from __future__ import annotations

import json

import numpy as np
import pytest

from cli_helpers import RP_URDF, rp_urdf, run, run_json
from posekit.kinematics import Robot, robots

Q = [10, -20, 30, -90, 0, 90, 45]  # a Panda configuration inside its limits, degrees


def test_panda_solution_reaches_the_target_and_is_the_same_every_run(capsys):
    panda = robots.panda()
    doc = run_json(capsys, "ik", "panda", "--fk", *Q)
    assert doc["solver"] == "numeric" and doc["success"] is True and doc["reason"] == ""
    assert doc["joint_units"] == ["deg"] * 7 and doc["q_ref"] is None
    (q,) = doc["to"]["solution"]["values"]
    assert doc["to"]["solution"]["columns"] == [f"q{j}" for j in range(1, 8)]
    target = np.array(doc["from"]["values"][0]).reshape(4, 4)
    np.testing.assert_allclose(target, panda.fk_matrix(np.radians(Q)), atol=1e-15)
    np.testing.assert_allclose(panda.fk_matrix(np.radians(q)), target, atol=1e-9)
    assert panda.within_limits(q, degrees=True)
    assert doc["pos_error"] <= 1e-10 and doc["rot_error"] <= 1e-10
    assert run_json(capsys, "ik", "panda", "--fk", *Q) == doc  # restarts seeded: reproducible


def test_nearest_is_the_start_a_solution_there_stays(capsys):
    doc = run_json(capsys, "ik", "panda", "--fk", *Q, "--nearest", *Q)
    np.testing.assert_allclose(doc["to"]["solution"]["values"][0], Q, atol=1e-9)
    assert doc["q_ref"] == Q and doc["restarts"] == 0
    rc, out, _ = run(capsys, "ik", "panda", "--fk", *Q, "--nearest", *Q, "--precision", "3")
    assert rc == 0 and "numeric IK: converged in" in out
    assert "solution nearest q_ref = (10, -20, 30, -90, 0, 90, 45): joint angles [deg]:" in out
    assert "10.000  -20.000  30.000  -90.000" in out


@pytest.mark.parametrize("radians", [False, True])
def test_a_urdf_chain_with_a_prismatic_joint(capsys, tmp_path, radians):
    path = rp_urdf(tmp_path)
    q = [0.5, 0.2] if radians else [30.0, 0.2]
    extra = ["--radians"] if radians else []
    doc = run_json(capsys, "ik", "--urdf", path, "--fk", *q, *extra)
    assert doc["robot"] == "rp" and doc["joint_units"] == ["rad" if radians else "deg", "m"]
    np.testing.assert_allclose(doc["to"]["solution"]["values"][0], q, rtol=1e-12, atol=1e-12)
    rc, out, _ = run(capsys, "ik", "--urdf", path, "--fk", *q, *extra)
    assert rc == 0 and f"joint values [{'rad' if radians else 'deg'}; q2 in m]:" in out


def test_an_unreachable_target_exits_1_with_the_solvers_reason(capsys):
    rc, out, err = run(capsys, "ik", "panda", "--xyz", 5, 0, 0, "--ypr", 0, 0, 0)
    assert rc == 1 and "numeric IK (beyond_reach)" in err and out == ""
    rc, out, _ = run(capsys, "ik", "panda", "--xyz", 5, 0, 0, "--ypr", 0, 0, 0, "--json")
    doc = json.loads(out)
    assert rc == 1 and doc["success"] is False and doc["reason"] == "beyond_reach"
    assert "to" not in doc and "beyond_reach" in doc["error"]


def test_batch_round_trip_with_an_unreachable_row(capsys, tmp_path):
    iiwa = robots.iiwa14()
    rng = np.random.default_rng(4)
    lo, hi = np.degrees(iiwa.qlim)
    q = rng.uniform(lo * 0.8, hi * 0.8, (12, 7))
    np.save(tmp_path / "q.npy", q)
    rc, _, _ = run(
        capsys, "fk", "iiwa14", "--input", tmp_path / "q.npy", "--output", tmp_path / "p.csv"
    )
    assert rc == 0
    with (tmp_path / "p.csv").open("a") as f:
        f.write("5,0,0,1,0,0,0\n")  # beyond reach: found = 0, NaN angles
    argv = ["ik", "iiwa14", "--input", tmp_path / "p.csv", "--output", tmp_path / "j.npy"]
    rc, _, _ = run(capsys, *argv)
    assert rc == 0
    out = np.load(tmp_path / "j.npy")
    assert out.shape == (13, 8) and out[12, 7] == 0.0 and np.isnan(out[12, :7]).all()
    found = out[:12, 7] == 1.0
    assert found.sum() >= 10  # numeric IK from zeros, restarts where needed
    X = iiwa.fk(q[found], degrees=True).as_matrix()
    np.testing.assert_allclose(iiwa.fk(out[:12][found, :7], degrees=True).as_matrix(), X, atol=1e-9)
    assert iiwa.within_limits(out[:12][found, :7], degrees=True).all()


def test_help_names_every_robot_and_the_solvers(capsys):
    from posekit.cli.main import main
    from posekit.cli.robots import ROBOTS

    with pytest.raises(SystemExit):
        main(["ik", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert f"robots: {', '.join(sorted(ROBOTS))}; --urdf FILE [--tip LINK]" in text
    assert "Other robots: numeric IK, one solution within the limits" in text
    assert isinstance(Robot.from_urdf(RP_URDF), Robot)
