"""Review 12b (the command line as a student and a script use it): defects found by the hunt,
regression tests."""

from __future__ import annotations

import numpy as np
import pytest

from cli_helpers import rp_urdf, run, run_json
from posekit.cli.main import main


def usage_error(capsys, *argv):
    """stderr of a command line that must be a usage error (exit status 2)."""
    with pytest.raises(SystemExit) as exc:
        main([str(a) for a in argv])
    assert exc.value.code == 2
    return capsys.readouterr().err


@pytest.mark.parametrize("radians", [False, True])
def test_traj_limit_note_names_a_prismatic_joint_in_metres(capsys, tmp_path, radians):
    # the RP chain's q2 is prismatic, limits 0 .. 0.5 m; --to 0.7 m was noted as
    # "q2 = 0.7 is not in [0, 0.5] rad" (the unit of a revolute joint under --radians,
    # and "rad" even without --radians)
    path = rp_urdf(tmp_path)
    q1 = "0.5" if radians else "30"
    argv = ["traj", "--urdf", path, "--from", "0", "0.1", "--to", q1, "0.7"]
    argv += ["--duration", "1", "--rate", "2", *(["--radians"] if radians else [])]
    rc, out, err = run(capsys, *argv)
    assert rc == 0
    assert "q2 = 0.7 is not in [0, 0.5] m" in err
    # the samples themselves: the quintic's end value in metres, whatever the angle unit
    last = np.array(out.splitlines()[-1].split(","), dtype=float)
    assert last[2] == pytest.approx(0.7, abs=1e-12)


# fixed by the lead: the 2π rule takes the nearest legal turn at once (kinematics/_chain_limits)
def test_ik_ur5_nearest_a_huge_reference_is_still_a_solution(capsys):
    from posekit.kinematics.robots import ur5

    q = [10, 20, 30, -40, 50, 60]
    X = ur5().fk(q, degrees=True).as_matrix()
    argv = ["ik", "ur5", "--fk", *map(str, q), "--nearest", "1e17", "20", "30", "-40", "50", "60"]
    rc, out, err = run(capsys, *argv, "--precision", "full")
    assert rc == 0, err
    answer = np.array(out.splitlines()[-1].split(), dtype=float)
    # whatever branch is nearest such a reference, it must reach the target
    np.testing.assert_allclose(ur5().fk(answer, degrees=True).as_matrix(), X, atol=1e-9)


SHIFTED = """<robot name="rp"><link name="base"/><link name="l1"/>
<joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><origin xyz="0.5 0 0"/>
  <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"""


@pytest.mark.parametrize("option", ["--urdf", "--tip"])
def test_fk_refuses_a_repeated_urdf_or_tip(capsys, tmp_path, option):
    # fk --urdf a.urdf --urdf b.urdf silently computed b's pose (ik and traj refuse a repeat)
    path = rp_urdf(tmp_path)
    other = tmp_path / "other.urdf"
    other.write_text(SHIFTED)
    if option == "--urdf":
        argv = ["fk", "--urdf", path, "--urdf", other, "0", "0.1"]
    else:
        argv = ["fk", "--urdf", path, "--tip", "l2", "--tip", "l1", "0", "0.1"]
    assert f"{option} given more than once" in usage_error(capsys, *argv)


def test_fk_with_a_robot_name_and_urdf_says_both(capsys, tmp_path):
    # fk puma560 --urdf rp.urdf 30 0.2 said "expected numbers for joint angles, got
    # 'puma560'" (the name read as the first joint); ik and traj say both were given
    path = rp_urdf(tmp_path)
    err = usage_error(capsys, "fk", "puma560", "--urdf", path, "30", "0.2")
    assert "expected a robot name or --urdf FILE, got both ('puma560')" in err
    # a first joint value after --urdf is still a joint value, a negative one too
    answer = run_json(capsys, "fk", "--urdf", path, "-30", "0.2")
    assert answer["from"]["values"] == [[-30.0, 0.2]]
    c, s = np.cos(np.radians(-30.0)), np.sin(np.radians(-30.0))
    np.testing.assert_allclose(answer["to"]["position"]["values"][0], [0.3 * c, 0.3 * s, 0.0])


#: a Puma traj from the lecture's drawn pose, 1 s at 2 Hz (3 samples)
TRAJ = ["traj", "puma560", "--from", "0", "0", "90", "0", "0", "0", "--to", "20", "-40", "60"]
TRAJ += ["10", "30", "45", "--duration", "1", "--rate", "2"]


@pytest.mark.parametrize("name", ["path.zarr", "path.json", "path"])
def test_traj_refuses_an_output_name_that_is_neither_csv_nor_npy(capsys, tmp_path, name):
    # traj --output path.zarr (or .json, or no suffix) wrote CSV text under that name, where
    # the batch commands and gnss refuse a suffix that does not say the format
    dest = tmp_path / name
    err = usage_error(capsys, *TRAJ, "--output", dest)
    assert f"--output {dest}: expected .csv or .txt (CSV text) or .npy" in err
    assert not dest.exists()


@pytest.mark.parametrize("name", ["path.CSV", "path.txt", "path.NPY"])
def test_traj_still_writes_csv_txt_and_npy_in_any_case(capsys, tmp_path, name):
    dest = tmp_path / name
    rc, _, err = run(capsys, *TRAJ, "--output", dest)
    assert rc == 0, err
    npy = name.lower().endswith(".npy")
    data = np.load(dest) if npy else np.loadtxt(dest, delimiter=",", skiprows=1)
    assert data.shape == (3, 19)
    np.testing.assert_allclose(data[-1, 1:7], [20, -40, 60, 10, 30, 45], atol=1e-9)


def test_ik_numeric_batch_without_nearest_answers_as_the_single_command(capsys, tmp_path):
    # without --nearest the single command starts at zeros (q_ref None: no pull in the null
    # space) and answered q1 = 20.52 for this Panda pose; the batch of the same pose also
    # pulled toward zeros in the null space and answered q1 = 16.60, another of the arm's
    # infinitely many solutions (both converge without restarts, so the row's index does
    # not matter)
    q = ["10", "20", "30", "-40", "50", "60", "70"]
    single = run_json(capsys, "ik", "panda", "--fk", *q)
    assert single["restarts"] == 0
    expected = np.array(single["to"]["solution"]["values"][0])
    src, dest = tmp_path / "q.csv", tmp_path / "poses.csv"
    src.write_text("q1,q2,q3,q4,q5,q6,q7\n" + ",".join(q) + "\n" + ",".join(q) + "\n")
    assert run(capsys, "fk", "panda", "--input", src, "--output", dest)[0] == 0
    rc, out, err = run(capsys, "ik", "panda", "--input", dest)
    assert rc == 0, err
    rows = np.loadtxt(out.splitlines()[1:], delimiter=",")
    np.testing.assert_allclose(rows[:, :7], [expected, expected], atol=1e-6)
    np.testing.assert_array_equal(rows[:, 7], [1.0, 1.0])


@pytest.mark.parametrize(
    ("mode", "rate", "most"),
    [([], "1e7", "1e7"), (["--cartesian", "screw"], "1e6", "1e6")],
)
def test_traj_refuses_more_samples_than_it_can_hold(capsys, mode, rate, most):
    # traj accepted up to 1e8 samples, but computes the whole trajectory in memory: ~0.5 kB
    # a sample in joint space (50 GB at 1e8) and ~3 kB with --cartesian (300 GB, and some
    # 90 s of IK per 1e6 samples): the process was killed for memory, or ran for hours.
    # The bound is now 1e7 samples in joint space, 1e6 on a Cartesian path (its 2 Hz of
    # duration x rate + 1 = 1 above the bound, refused before anything is computed)
    argv = ["traj", "puma560", "--from", "0", "0", "90", "0", "0", "0", "--to", "20", "-40"]
    argv += ["60", "10", "30", "45", "--duration", "1", "--rate", rate, *mode]
    err = usage_error(capsys, *argv)
    assert f"expected 2 .. {most} samples" in err
    assert f"got {int(float(rate)) + 1}" in err
