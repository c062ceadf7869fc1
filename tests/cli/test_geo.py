"""posekit geo: reference points, every representation, ellipsoids, units, errors, batch."""

import numpy as np
import pytest

from cli_helpers import run, run_json
from posekit import geodesy
from posekit.cli.main import main

A, INV_F = 6378137.0, 298.257223563  # WGS84 defining constants
B = A * (1 - 1 / INV_F)
MUNICH = [48.137, 11.575, 519.0]
ORIGIN = [48.0, 11.0, 500.0]


def values(doc, key):
    return np.array(doc["to"][key]["values"])


def test_reference_points_equator_and_pole(capsys):
    doc = run_json(capsys, "geo", "llh", 0, 0, 0, 90, 0, 0, 0, 90, 100, "--to", "ecef")
    np.testing.assert_allclose(
        values(doc, "ecef"), [[A, 0, 0], [0, 0, B], [0, A + 100, 0]], rtol=0, atol=1e-8
    )
    grs = run_json(capsys, "geo", "llh", 90, 0, 0, "--to", "ecef", "--ellipsoid", "GRS80")
    assert abs(values(grs, "ecef")[0, 2] - 6378137.0 * (1 - 1 / 298.257222101)) < 1e-8
    assert grs["ellipsoid"]["name"] == "grs80" and grs["ellipsoid"]["a"] == A
    moon = run_json(capsys, "geo", "llh", 0, 0, 0, "--to", "ecef", "--ellipsoid", "moon")
    np.testing.assert_allclose(values(moon, "ecef")[0], [1737400.0, 0, 0])


def test_round_trip_and_the_library(capsys):
    doc = run_json(capsys, "geo", "llh", *MUNICH, "--to", "ecef", "llh")
    p = geodesy.ecef_from_geodetic(MUNICH, degrees=True)
    np.testing.assert_allclose(values(doc, "ecef")[0], p, rtol=0, atol=1e-9)
    np.testing.assert_allclose(values(doc, "geodetic")[0], MUNICH, atol=1e-9)
    back = run_json(capsys, "geo", "ecef", *p.tolist(), "--to", "geodetic")
    np.testing.assert_allclose(values(back, "geodetic")[0], MUNICH, atol=1e-9)


def test_local_frames(capsys):
    doc = run_json(capsys, "geo", "llh", *MUNICH, "--origin", *ORIGIN, "--to", "enu", "ned", "aer")
    enu = geodesy.enu_from_geodetic(MUNICH, ORIGIN, degrees=True)
    np.testing.assert_allclose(values(doc, "enu")[0], enu, atol=1e-7)
    np.testing.assert_allclose(values(doc, "ned")[0], enu[[1, 0, 2]] * [1, 1, -1], atol=1e-7)
    np.testing.assert_allclose(
        values(doc, "aer")[0], geodesy.aer_from_geodetic(MUNICH, ORIGIN, degrees=True), atol=1e-9
    )
    up = run_json(capsys, "geo", "llh", 48, 11, 1500, "--origin", *ORIGIN, "--to", "enu", "aer")
    np.testing.assert_allclose(values(up, "enu")[0], [0, 0, 1000], atol=1e-8)  # straight up
    np.testing.assert_allclose(values(up, "aer")[0, 1:], [90, 1000], atol=1e-8)
    # and back: aer / enu / ned at the origin give the same geodetic point
    for rep in ("enu", "ned", "aer"):
        local = values(doc, rep)[0].tolist()
        again = run_json(capsys, "geo", rep, *local, "--origin", *ORIGIN, "--to", "llh")
        np.testing.assert_allclose(values(again, "geodetic")[0], MUNICH, atol=1e-8)


def test_radians(capsys):
    lat, lon = np.radians(MUNICH[:2])
    rad = run_json(capsys, "geo", "llh", lat, lon, 519, "--radians", "--to", "ecef", "llh")
    deg = run_json(capsys, "geo", "llh", *MUNICH, "--to", "ecef")
    np.testing.assert_allclose(values(rad, "ecef"), values(deg, "ecef"), atol=1e-8)
    np.testing.assert_allclose(values(rad, "geodetic")[0, :2], [lat, lon], atol=1e-15)
    assert rad["units"]["angles"] == "rad"


def test_text_output(capsys):
    rc, out, _ = run(capsys, "geo", "llh", 0, 0, 0, 90, 0, 0, "--to", "ecef")
    lines = out.splitlines()
    assert rc == 0 and lines[0] == "ellipsoid WGS84" and lines[1] == "ecef [m]:"
    assert lines[2].split() == ["x", "y", "z"]
    assert float(lines[4].split()[2]) == pytest.approx(B, abs=1e-6)


@pytest.mark.parametrize(
    ("argv", "code", "message"),
    [
        (["llh", 91, 0, 0], 1, "expected latitudes in [-90°, 90°], got 91.0"),
        (["llh", 48, 11, 0, "--to", "enu"], 2, "need --origin LAT LON H"),
        (["llh", 48, 11], 2, "expected geodetic (lat, lon, h) as 3 numbers"),
        (["xyz", 1, 2, 3], 2, "unknown representation 'xyz'"),
        (["llh", 0, 0, 0, "--ellipsoid", "pluto"], 2, "invalid choice: 'pluto'"),
    ],
)
def test_errors(capsys, argv, code, message):
    try:
        rc = main(["geo", *map(str, argv)])
    except SystemExit as exc:
        rc = exc.code
    assert rc == code and message in capsys.readouterr().err


def test_batch_csv_to_npy(capsys, tmp_path):
    rng = np.random.default_rng(5)
    llh = np.column_stack(
        [rng.uniform(-89, 89, 30), rng.uniform(-180, 180, 30), rng.uniform(-100, 9000, 30)]
    )
    src = tmp_path / "track.csv"
    src.write_text("h,lat,lon\n" + "".join(f"{h!r},{a!r},{o!r}\n" for a, o, h in llh.tolist()))
    rc, _, _ = run(
        capsys, "geo", "llh", "--input", src, "--output", tmp_path / "out.npy",
        "--to", "ecef", "enu", "ned", "--origin", *ORIGIN,
    )  # fmt: skip
    assert rc == 0
    out = np.load(tmp_path / "out.npy")
    np.testing.assert_allclose(out[:, :3], geodesy.ecef_from_geodetic(llh, degrees=True), atol=1e-8)
    np.testing.assert_allclose(
        out[:, 3:6], geodesy.enu_from_geodetic(llh, ORIGIN, degrees=True), atol=1e-7
    )
    np.testing.assert_allclose(
        out[:, 6:], geodesy.ned_from_geodetic(llh, ORIGIN, degrees=True), atol=1e-7
    )
    rc, csv, _ = run(
        capsys, "geo", "llh", "--input", src, "--to", "enu", "ned", "--origin", 0, 0, 0
    )
    assert csv.splitlines()[0] == "enu.e,enu.n,enu.u,ned.n,ned.e,ned.d"


def test_the_origin_is_echoed_as_parsed_numbers(capsys):
    rc, out, err = run(
        capsys, "geo", "llh", 0, 0, 0, "--to", "enu", "--origin", "-0", "-.5", "-1e-3"
    )
    assert rc == 0, err
    assert out.splitlines()[0] == "ellipsoid WGS84, origin (0, -0.5, -0.001)"


def test_huge_numbers_print_with_an_exponent_not_hundreds_of_digits(capsys):
    rc, out, err = run(capsys, "geo", "ecef", "1e308", "1e308", "1e308", "--to", "ecef")
    assert rc == 0, err
    assert out.splitlines()[-1].split() == ["1.000000e+308"] * 3
    from posekit.cli.output import fmt

    assert fmt(1e15, "2") == "1.00e+15" and fmt(-1e15 + 1, "1") == "-999999999999999.0"


def test_a_bad_origin_latitude_is_named_as_the_origin(capsys):
    rc, _, err = run(capsys, "geo", "llh", 0, 0, 0, "--to", "enu", "--origin", 95, 2, 3)
    assert rc == 1
    assert "the --origin latitude in [-90, 90] (degrees), got 95" in err
    rc, _, err = run(capsys, "geo", "llh", 95, 0, 0, "--to", "ecef")
    assert rc == 1 and "got 95.0 (degrees)" in err and "NaN" not in err  # CLI: no NaN advice
