"""``posekit traj``: the trajectory functions' numbers, in CSV and .npy, and usage errors."""

import io

import numpy as np
import pytest

from cli_helpers import rp_urdf, run
from posekit.kinematics import puma560
from posekit.trajectory import jtraj, trapezoidal

FROM = ["--from", 0, 0, 90, 0, 0, 0]
TO = ["--to", 20, -40, 60, 10, 30, 45]


def csv(text):
    return np.loadtxt(io.StringIO(text), delimiter=",", skiprows=1, ndmin=2)


def test_joint_quintic_csv_is_jtraj_in_degrees(capsys):
    rc, out, _ = run(capsys, "traj", "puma560", *FROM, *TO, "--duration", 2, "--rate", 100)
    assert rc == 0
    header = out.splitlines()[0].split(",")
    assert header[:2] == ["t", "q1"] and header[7] == "qd1" and header[-1] == "qdd6"
    data = csv(out)
    assert data.shape == (201, 19)
    t = np.linspace(0, 2, 201)
    ref = jtraj(np.radians(FROM[1:]), np.radians(TO[1:]), t)
    np.testing.assert_allclose(data[:, 0], t, atol=0)
    np.testing.assert_allclose(data[:, 1:7], np.degrees(ref.q), atol=1e-12)
    np.testing.assert_allclose(data[:, 7:13], np.degrees(ref.qd), atol=1e-12)
    np.testing.assert_allclose(data[:, 13:], np.degrees(ref.qdd), atol=1e-12)


def test_trapezoidal_npy_output(capsys, tmp_path):
    dest = tmp_path / "q.npy"
    rc, out, err = run(capsys, "traj", "puma560", *FROM, *TO, "--duration", 1, "--rate", 50,
                       "--profile", "trapezoidal", "--radians", "--output", dest)  # fmt: skip
    assert rc == 0 and out == "" and "51 rows" in err
    data = np.load(dest)
    ref = trapezoidal(FROM[1:], TO[1:], np.linspace(0, 1, 51))
    np.testing.assert_allclose(data[:, 1:7], ref.q, atol=1e-12)


def test_cartesian_rows_are_poses_and_their_ik(capsys):
    q_a, q_b = ["--from", 0, -40, 60, 10, 30, 45], ["--to", 20, -60, 100, -30, 60, -45]
    rc, out, _ = run(capsys, "traj", "puma560", *q_a, *q_b, "--duration", 1, "--rate", 20,
                     "--cartesian", "decoupled")  # fmt: skip
    assert rc == 0
    data = csv(out)
    assert data.shape == (21, 14)
    r = puma560()
    X = r.fk(np.radians(data[:, 8:]))
    np.testing.assert_allclose(X.translation, data[:, 1:4], atol=1e-12)
    np.testing.assert_allclose(
        np.abs(np.sum(X.rotation.as_quat() * data[:, 4:8], axis=1)), 1, atol=1e-12
    )
    np.testing.assert_allclose(data[0, 8:], q_a[1:], atol=1e-9)


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--duration", 0], "--duration > 0"),
        (["--duration", 1, "--rate", -5], "--rate > 0"),
        (["--duration", 1, "--profile", "cubic"], "invalid choice"),
        # review 11: a product past float range crashed in round() (OverflowError)
        (["--duration", "1e200", "--rate", "1e200"], "expected 2 .. 1e7 samples, got inf"),
        (["--duration", "1e5", "--rate", "1e5"], "expected 2 .. 1e7 samples, got 10000000001"),
    ],
)
def test_usage_errors(capsys, extra, message):
    with pytest.raises(SystemExit) as exc:
        run(capsys, "traj", "puma560", *FROM, *TO, *extra)
    assert exc.value.code == 2
    assert message in capsys.readouterr().err


def test_traj_is_listed_in_the_top_level_help_and_in_docs_cli(capsys):
    from pathlib import Path

    from posekit.cli.main import main

    with pytest.raises(SystemExit):
        main(["--help"])
    out = capsys.readouterr().out
    assert "traj       A trajectory" in out  # the command list
    example = next(x for x in out.splitlines() if x.strip().startswith("posekit traj "))
    rc, out, _ = run(capsys, *example.split()[1:])  # the example runs
    assert rc == 0 and out.startswith("t,q1,")
    page = (Path(__file__).resolve().parents[2] / "docs" / "cli.md").read_text()
    assert "## `posekit traj`" in page and "`traj`" in page.split("##")[0]


def test_the_cartesian_path_may_end_on_another_branch_with_the_same_pose(capsys):
    q_a, q_b = ["--from", 0, -40, 60, 10, 30, 45], ["--to", 20, -60, 100, -30, 60, -45]
    rc, out, err = run(capsys, "traj", "puma560", *q_a, *q_b, "--duration", 1, "--rate", 20,
                       "--cartesian", "decoupled")  # fmt: skip
    assert rc == 0 and "jump" not in err
    q_end = np.radians(csv(out)[-1, 8:])
    r = puma560()
    np.testing.assert_allclose(r.fk_matrix(q_end), r.fk_matrix(np.radians(q_b[1:])), atol=1e-12)
    assert np.abs(q_end[2] - np.radians(q_b[3])) > 0.1  # the elbow twin (a2 = d4: θ3 ↔ π − θ3)


def test_the_no_solution_note_names_every_failed_sample_not_from_the_first_on(capsys):
    """Review 11: the screw path of docs/cli.md fails at samples 11..16 only (beyond reach)
    and is solved again from 17; the note said "from sample 11", as if every later row held
    NaN. It now counts the failed samples and names their runs."""
    rc, out, err = run(capsys, "traj", "puma560", "--from", 0, -40, 60, 10, 30, 45,
                       "--to", 20, -60, 100, -30, 60, -45, "--duration", 1, "--rate", 20,
                       "--cartesian", "screw")  # fmt: skip
    assert rc == 0
    q = csv(out)[:, 8:]
    failed = np.flatnonzero(np.isnan(q).any(axis=1))
    np.testing.assert_array_equal(failed, np.arange(11, 17))  # the case: a gap, then solved
    assert "no IK solution within the limits at 6 of 21 samples: 11..16 (beyond_reach)" in err
    assert "from sample" not in err


@pytest.mark.parametrize("extra", [[], ["--cartesian", "decoupled"]], ids=["joint", "cartesian"])
def test_a_start_outside_the_joint_limits_is_noted(capsys, extra):
    """Review 11: the Panda's joint 4 lies in [-176, -4] deg; from all zeros the Cartesian
    path's first row came out as some other (in-limits) configuration, and the joint path
    ran outside the limits, with no word on stderr. Now a note names the joint."""
    rc, out, err = run(capsys, "traj", "panda", "--from", 0, 0, 0, 0, 0, 0, 0,
                       "--to", 10, -30, 10, -110, 10, 100, 30, "--duration", 1, "--rate", 4,
                       *extra)  # fmt: skip
    assert rc == 0 and csv(out).shape[0] == 5
    assert "--from is outside the joint limits: q4 = 0 is not in [-176" in err
    assert "--to is outside" not in err


@pytest.mark.parametrize("radians", [False, True])
def test_a_urdf_chain_keeps_its_prismatic_joint_in_metres(capsys, tmp_path, radians):
    path = rp_urdf(tmp_path)
    q_to = [0.5, 0.3] if radians else [30.0, 0.3]
    extra = ["--radians"] if radians else []
    rc, out, _ = run(capsys, "traj", "--urdf", path, "--from", 0, 0, "--to", *q_to,
                     "--duration", 1, "--rate", 10, *extra)  # fmt: skip
    assert rc == 0
    assert out.splitlines()[0] == "t,q1,q2,qd1,qd2,qdd1,qdd2"
    data = csv(out)
    t = np.linspace(0, 1, 11)
    k = np.array([1.0 if radians else np.pi / 180, 1.0])  # input units -> radians, metres
    ref = jtraj(np.zeros(2), np.array(q_to) * k, t)
    np.testing.assert_allclose(data[:, 1:3], ref.q / k, rtol=1e-14, atol=1e-15)
    np.testing.assert_allclose(data[:, 3:5], ref.qd / k, rtol=1e-14, atol=1e-15)
    np.testing.assert_allclose(data[-1, 1:3], q_to, rtol=1e-15)  # 0.3 m stays 0.3 m


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["traj", "puma560", "--urdf", "{urdf}", *FROM[:3], "--to", 1, 1, "--duration", 1],
         "a robot name or --urdf FILE, got both"),
        (["traj", "puma560", "--tip", "l2", *FROM, *TO, "--duration", 1], "give --urdf FILE too"),
        (["fk", "puma560", "--tip", "l2", 0, 0, 0, 0, 0, 0], "give --urdf FILE too"),
    ],
)  # fmt: skip
def test_urdf_usage_errors(capsys, tmp_path, argv, message):
    path = rp_urdf(tmp_path)
    with pytest.raises(SystemExit) as exc:
        run(capsys, *[str(path) if a == "{urdf}" else a for a in argv])
    assert exc.value.code == 2
    assert message in capsys.readouterr().err
