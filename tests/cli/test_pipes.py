"""One command's batch output is another's input: header aliases, prefixed names, fk -> rot."""

import numpy as np
import pytest

import posekit as pk
from posekit.cli.batch import DataError, convert
from posekit.cli.main import main


def run(capsys, *argv):
    rc = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    assert rc == 0, err
    return out


def table(path):
    """(header, rows) of a CSV file."""
    head, *lines = path.read_text().splitlines()
    return head.split(","), np.array([line.split(",") for line in lines], dtype=float)


@pytest.fixture
def joints(tmp_path):
    rng = np.random.default_rng(11)
    q = rng.uniform(-90, 90, (20, 6))
    path = tmp_path / "joints.csv"
    path.write_text(
        "q1,q2,q3,q4,q5,q6\n" + "".join(",".join(map(repr, r)) + "\n" for r in q.tolist())
    )
    return q, path


@pytest.mark.parametrize("xyzw", [[], ["--xyzw"]])
def test_fk_poses_feed_rot_quat(capsys, tmp_path, joints, xyzw):
    q, src = joints
    poses, ypr = tmp_path / "poses.csv", tmp_path / "ypr.csv"
    run(capsys, "fk", "puma560", "--input", src, "--output", poses, *xyzw)
    run(capsys, "rot", "quat", "--input", poses, "--output", ypr, "--to", "ypr", *xyzw)
    head, got = table(ypr)
    assert head == ["yaw", "pitch", "roll"]
    expected = pk.puma560().fk(q, degrees=True).rotation.as_ypr(degrees=True)
    np.testing.assert_allclose(got, expected, atol=1e-9)


def test_fk_poses_feed_rot_through_stdin(capsys, tmp_path, joints, monkeypatch):
    import io

    q, src = joints
    poses = run(capsys, "fk", "puma560", "--input", src)  # CSV on stdout
    monkeypatch.setattr("sys.stdin", io.StringIO(poses))
    out = run(capsys, "rot", "quat", "--input", "-", "--to", "matrix")
    rows = np.array([r.split(",") for r in out.splitlines()[1:]], dtype=float)
    R = pk.puma560().fk(q, degrees=True).rotation.as_matrix()
    np.testing.assert_allclose(rows.reshape(-1, 3, 3), R, atol=1e-12)


def test_geo_prefixed_columns_feed_geo_and_round_trip(capsys, tmp_path):
    rng = np.random.default_rng(5)
    llh = np.column_stack(
        [rng.uniform(47, 49, 30), rng.uniform(10, 12, 30), rng.uniform(0, 2000, 30)]
    )
    src, local, back = tmp_path / "llh.csv", tmp_path / "local.csv", tmp_path / "back.csv"
    src.write_text("lat,lon,h\n" + "".join(",".join(map(repr, r)) + "\n" for r in llh.tolist()))
    origin = ["--origin", 48, 11, 500]
    run(capsys, "geo", "llh", "--input", src, "--output", local, "--to", "enu", "ned", *origin)
    head, _ = table(local)
    assert head == ["enu.e", "enu.n", "enu.u", "ned.n", "ned.e", "ned.d"]
    for rep in ("enu", "ned"):
        run(capsys, "geo", rep, "--input", local, "--output", back, "--to", "llh", *origin)
        assert table(back)[0] == ["lat", "lon", "h"]
        np.testing.assert_allclose(table(back)[1], llh, rtol=0, atol=1e-7)


@pytest.mark.parametrize("spec", ["euler:zxz:intrinsic", "euler:zx'z''", "euler:xyz:extrinsic"])
def test_euler_input_reads_angle1_to_angle3(capsys, tmp_path, spec):
    src = tmp_path / "angles.csv"
    src.write_text("angle1,angle2,angle3\n10,20,30\n")
    out = run(capsys, "rot", spec, "--input", src, "--to", "quat")
    seq, _, conv = spec.removeprefix("euler:").partition(":")
    expected = pk.SO3.from_euler([10.0, 20.0, 30.0], seq, convention=conv or None, degrees=True)
    np.testing.assert_allclose(
        np.array(out.splitlines()[1].split(","), dtype=float), expected.as_quat(), atol=1e-15
    )


def test_rot_outputs_with_clashing_names_feed_rot_again(capsys, tmp_path):
    src, mixed, back = tmp_path / "q.csv", tmp_path / "mixed.csv", tmp_path / "back.csv"
    R = pk.SO3.random(8, rng=np.random.default_rng(2))
    np.savetxt(src, R.as_quat(), delimiter=",", header="w,x,y,z", comments="")
    run(
        capsys,
        "rot",
        "quat",
        "--input",
        src,
        "--output",
        mixed,
        "--to",
        "quat",
        "euler:xyz:extrinsic",
        "euler:zyx:extrinsic",
    )
    head = table(mixed)[0]
    assert head[:5] == ["w", "x", "y", "z", "euler:xyz:extrinsic.angle1"]  # only clashes prefixed
    assert head[-1] == "euler:zyx:extrinsic.angle3"
    run(capsys, "rot", "euler:xyz:extrinsic", "--input", mixed, "--output", back, "--to", "quat")
    assert pk.SO3.from_quat(table(back)[1]).allclose(R, atol=1e-12)
    run(capsys, "rot", "quat", "--input", mixed, "--output", back, "--to", "matrix")
    np.testing.assert_allclose(table(back)[1].reshape(-1, 3, 3), R.as_matrix(), atol=1e-15)


def _double(a):
    return 2 * a


def test_convert_reads_one_complete_name_set_and_messages_name_the_canonical(tmp_path):
    src, out = tmp_path / "in.csv", tmp_path / "out.csv"
    src.write_text("x,qx,qw,v\n1,2,3,4\n")  # only the q set is complete
    convert(src, out, _double, ["x", "w"], ["a", "b"], aliases=[("qx", "qw")])
    assert out.read_text() == "a,b\n4.0,6.0\n"
    src.write_text("qx,v\n1,2\n")
    with pytest.raises(DataError, match="lacks the column\\(s\\) 'x,w'; expected 'x,w'"):
        convert(src, out, _double, ["x", "w"], ["a", "b"], aliases=[("qx", "qw")])
    src.write_text("qx,qx,qw\n1,2,3\n")
    with pytest.raises(DataError, match="header names 'qx' more than once"):
        convert(src, out, _double, ["x", "w"], ["a", "b"], aliases=[("qx", "qw")])
    src.write_text("x,w,qx,qw\n1,2,3,4\n")
    with pytest.raises(DataError, match="as 'x,w' and as 'qx,qw'"):
        convert(src, out, _double, ["x", "w"], ["a", "b"], aliases=[("qx", "qw")])


@pytest.mark.parametrize(
    ("header", "row"),
    [
        ("lat,lon,h,latitude", "48,11,500,7"),  # an extra column named like a long form
        ("h,lon,lat,alt_ref", "500,11,48,1"),
        ("latitude,longitude,height", "48,11,500"),
        ("lat,lon,alt", "48,11,500"),
        ("geodetic.lat,geodetic.lon,geodetic.h,latitude", "48,11,500,7"),
    ],
)
def test_geo_header_reads_one_name_set(capsys, tmp_path, header, row):
    src = tmp_path / "g.csv"
    src.write_text(f"{header}\n{row}\n")
    out = run(capsys, "geo", "llh", "--input", src, "--to", "ecef")
    expected = pk.geodesy.ecef_from_geodetic([48, 11, 500], degrees=True)
    np.testing.assert_allclose(np.array(out.splitlines()[1].split(","), float), expected)


@pytest.mark.parametrize(
    ("command", "header", "row", "sets"),
    [
        (["geo", "llh"], "lat,lon,h,alt", "48,11,500,452.3", "'lat,lon,h' and as 'lat,lon,alt'"),
        (
            ["geo", "llh"],
            "geodetic.lat,geodetic.lon,geodetic.h,latitude,longitude,height",
            "48,11,500,1,2,3",
            "as 'geodetic.lat,geodetic.lon,geodetic.h' and as 'latitude,longitude,height'",
        ),
        (["rot", "quat"], "w,x,y,z,qw,qx,qy,qz", "1,0,0,0,1,0,0,0", "'w,x,y,z' and as 'qw,"),
    ],
)
def test_two_complete_name_sets_are_refused(capsys, tmp_path, command, header, row, sets):
    src = tmp_path / "g.csv"
    src.write_text(f"{header}\n{row}\n")
    rc = main([*command, "--input", str(src)])
    _, err = capsys.readouterr()
    assert rc == 1
    assert "names the columns twice" in err and sets in err


def test_rot_quat_header_with_a_stray_qw_reads_w(capsys, tmp_path):
    src = tmp_path / "q.csv"
    src.write_text("w,x,y,z,qw\n0,0,0,1,1\n")  # qw alone is no complete set: w is read
    out = run(capsys, "rot", "quat", "--input", src, "--to", "quat")
    assert out.splitlines()[1] == "0.0,0.0,0.0,1.0"


def test_a_pose_file_is_not_read_as_fixed_axis_euler_angles(capsys, tmp_path):
    # regression: fixed-axis Euler columns were x,y,z, so fk's position (metres) was silently
    # read as angles (degrees) from `fk ... | rot euler:xyz:extrinsic --input -`
    joints, poses = tmp_path / "j.csv", tmp_path / "p.csv"
    joints.write_text("q1,q2,q3,q4,q5,q6\n0,0,90,0,0,0\n")
    run(capsys, "fk", "puma560", "--input", joints, "--output", poses)
    assert main(["rot", "euler:xyz:extrinsic", "--input", str(poses), "--to", "quat"]) == 1
    assert "lacks the column(s) 'angle1,angle2,angle3'" in capsys.readouterr().err
