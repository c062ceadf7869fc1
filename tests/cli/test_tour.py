"""The guided tour runs end to end, in the lecture's order, and its computed checks hold."""

import contextlib
import io
import re
import time

import numpy as np
import pytest

import posekit as pk
from posekit.cli import tour as tour_module
from posekit.cli.main import main
from posekit.kinematics import BRANCHES
from posekit.ops.euler import SEQUENCES

# the lecture's chapters, in its order (a word or two of each section title)
CHAPTERS = [
    "Coordinate systems, points and bodies",
    "2D rotation matrix",
    "3D rotation matrices: the group SO(3)",
    "Elementary rotations R(x,α), R(y,β), R(z,γ)",
    "Translation and homogeneous coordinates",
    "SE(2), SE(3)",
    "The 12 Euler systems",
    "Yaw-pitch-roll zy'x''",
    "coordinate change vs rotation",
    "DH table and forward kinematics",
    "inverse kinematics, all eight solutions",
    "eigenvector of the eigenvalue",
    "Quaternions",
    "a GPS point in ECEF and in local ENU / NED",
    "GPS: a receiver's fix from simulated satellites",
]


@pytest.fixture(scope="module")
def run():
    buf = io.StringIO()
    start = time.perf_counter()
    with contextlib.redirect_stdout(buf):
        status = main(["tour"])
    return status, buf.getvalue(), time.perf_counter() - start


@pytest.fixture(scope="module")
def out(run):
    return run[1]


def section_text(out: str, title_part: str) -> str:
    """The printed text of the one section whose title contains ``title_part``."""
    parts = re.split(r"\n(?=\d+\. )", out)
    hits = [p for p in parts if title_part in p.splitlines()[0]]
    assert len(hits) == 1, title_part
    return hits[0]


def table_rows(text: str) -> list[list[str]]:
    """Rows of the aligned table under a ``----`` rule, split on runs of 2+ spaces."""
    lines = text.splitlines()
    rule = next(i for i, line in enumerate(lines) if line.strip().startswith("----"))
    rows = []
    for line in lines[rule + 1 :]:
        if not line.startswith("    ") or line.strip().startswith(("✓", "✗")):
            break
        rows.append(re.split(r"\s{2,}", line.strip()))
    return rows


def test_tour_succeeds_quickly(run):
    status, _, seconds = run
    assert status == 0
    # A guard against a hang, not a speed claim (benchmarks measure speed): the tour takes
    # ~0.3 s on the 2-core VM, but a first process after a kernel change compiles numba's
    # cache, and a loaded CI machine may be 50x slower than that.
    assert seconds < 120


def test_sections_follow_the_lecture(out):
    titles = re.findall(r"^(\d+)\. (.*)$", out, flags=re.M)
    assert [int(n) for n, _ in titles] == list(range(1, len(CHAPTERS) + 1))
    for (_, title), part in zip(titles, CHAPTERS, strict=True):
        assert part in title


def test_every_check_holds(out):
    assert "✗" not in out
    assert out.count("✓") >= 50


def test_check_marks_a_failure(capsys):
    tour_module.check("  a claim", False, "detail")
    tour_module.close("equal", [1.0, 2.0], [1.0, 2.1])
    assert capsys.readouterr().out == (
        "    ✗ a claim   (detail)\n  ✗ equal   (max difference 1.0e-01)\n"
    )


def test_the_12_euler_systems_reproduce_the_rotation(out):
    rows = table_rows(section_text(out, "The 12 Euler systems"))
    assert [r[0] for r in rows] == [f"{a}{b}'{c}''" for a, b, c in SEQUENCES]
    assert [r[1] for r in rows] == ["Cardan (Tait–Bryan)"] * 6 + ["proper Euler"] * 6
    assert all(float(r[3]) < 1e-14 for r in rows)
    # the printed angles rebuild the tour's rotation (to the printed 0.1°)
    R = pk.SO3.random(rng=5)
    for r in rows:
        angles = np.array(r[2].strip("()").split(", "), dtype=float)
        assert pk.SO3.from_euler(angles, r[0], degrees=True).allclose(R, atol=2e-3)


def test_the_pumas_eight_branches(out):
    text = section_text(out, "inverse kinematics")
    rows = table_rows(text)
    assert [int(r[0]) for r in rows] == list(range(8))
    assert [r[1] for r in rows] == list(BRANCHES)
    assert all(r[3] == "True" for r in rows)  # every branch valid for this target
    assert all(float(r[6]) < 1e-12 for r in rows)
    assert "(20.0, -40.0, 60.0, 10.0, 30.0, 45.0)" in [r[2] for r in rows]
    robot = pk.puma560()
    for r in rows:  # each printed branch reaches the target (to the printed 0.1°)
        q = np.array(r[2].strip("()").split(", "), dtype=float)
        target = robot.fk([20.0, -40.0, 60.0, 10.0, 30.0, 45.0], degrees=True)
        assert robot.fk(q, degrees=True).allclose(target, atol=5e-3)
    assert "distinct solutions: 4" in text
    assert "no solution (Es existiert keine Lösung)" in text and "beyond_reach" in text
    assert "the origin of S4   (exact)" in text or "the origin of S4   (max difference" in text
    assert re.search(r"success, steps, position / rotation error:\s+True, \d+,", text)


def test_puma_dh_table_and_drawn_pose(out):
    text = section_text(out, "DH table and forward kinematics")
    assert "0.43      0.15" in text and "-266 .. 266" in text
    assert "labelled: ('S0', 'S6')" in text
    assert "position p_t of S6 in S0 [m]: [0.92 0.15 0.  ]" in text


def test_geodesy_and_gps(out):
    geo = section_text(out, "ENU / NED")
    assert "back to (φ, λ, h): [ 48.137  11.575 519.   ]" in geo
    assert "298.257223563" in geo
    gps = section_text(out, "simulated satellites")
    error = float(re.search(r"position error ([0-9.e+-]+) m", gps).group(1))
    assert error < 1e-6
    solved, true = re.search(r"solved, true .*: ([0-9.]+), ([0-9.]+)", gps).groups()
    assert abs(float(solved) - float(true)) < 1e-3


def test_frames_and_the_vorsicht_example(out):
    text = section_text(out, "coordinate change vs rotation")
    assert "('world', 'gripper')" in text
    assert "Did you mean X_world_base @ X_base_gripper" in " ".join(text.split())
    assert text.count("Points([0.866025, 0.5     ], frame='A')") == 2
