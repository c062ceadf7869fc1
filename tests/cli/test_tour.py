"""The guided tour runs end to end and shows the lecture's results."""

from posekit.cli.main import main


def test_tour_runs_and_prints_every_section(capsys):
    assert main(["tour"]) == 0
    out = capsys.readouterr().out
    assert "2D rotation matrix" in out
    assert "equals R(xyz fixed, 10°, 20°, 30°): True" in out
    assert "gimbal lock flagged: True" in out
    assert "FrameError" in out
    assert "q (0 + x) q⁻¹ == R x  (posekit.ops.quat.rotate_sandwich): True" in out
    assert "labelled: ('S0', 'S6')" in out
    assert "branches valid / within limits: 8 /" in out
    assert "numeric (damped Newton) success, position error [m]: True" in out
    assert "back to geodetic: [ 48.137  11.575 519.   ]" in out
