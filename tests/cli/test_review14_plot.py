"""Review 14 (the tour): claims the tour printed as plain text are computed checks now."""

import contextlib
import io

import numpy as np
import pytest

import posekit as pk
from posekit.cli.tour import SECTIONS


def _section(title_part):
    (fn,) = [fn for title, fn in SECTIONS if title_part in title]
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        fn()
    return buf.getvalue()


@pytest.mark.parametrize(
    ("title", "claims"),
    [
        ("Yaw-pitch-roll", ["✓ at pitch +90° only yaw − roll is defined",
                            "✓ at pitch −90° only yaw + roll", "✓ posekit puts roll = 0"]),
        ("inverse kinematics", ["✓ the elbow is stretched there",
                                "✓ r+: θ5 = 0, wrist singular (flagged)"]),
        ("simulated satellites", ["✓ 4 satellites are the minimum"]),
    ],
)  # fmt: skip
def test_the_tours_claims_are_checks_that_hold(title, claims):
    """ "(at pitch +90° only yaw − roll is defined, at −90° yaw + roll; posekit puts roll = 0)",
    "(elbow stretched; r+: θ5 = 0, only θ4 + θ6 fixed)" and "(4 satellites are the minimum)"
    were printed as text, computed nowhere."""
    text = _section(title)
    for claim in claims:
        assert claim in text
    assert "✗" not in text


def test_the_minimum_satellites_claim_fails_when_three_would_do(monkeypatch):
    solve = pk.gnss.solve_position

    def lenient(sats, rho, **kw):  # a solver that took 3 satellites: the claim must fail
        sats, rho = np.asarray(sats), np.asarray(rho)
        if len(rho) == 3:
            return solve(np.concatenate([sats, sats[:1]]), np.concatenate([rho, rho[:1]]), **kw)
        return solve(sats, rho, **kw)

    monkeypatch.setattr(pk.gnss, "solve_position", lenient)
    assert "✗ 4 satellites are the minimum" in _section("simulated satellites")


def test_the_gimbal_lock_claims_fail_for_a_library_that_keeps_the_roll(monkeypatch):
    as_ypr = pk.SO3.as_ypr

    def keeps_roll(self, *args, **kw):
        out = np.array(as_ypr(self, *args, **kw))
        return out + np.array([10.0, 0.0, 10.0]) if kw.get("degrees") else out

    monkeypatch.setattr(pk.SO3, "as_ypr", keeps_roll)
    assert "✗ posekit puts roll = 0" in _section("Yaw-pitch-roll")


def test_the_figures_titles_come_from_the_data(monkeypatch):
    """The Puma figure's title wrote "θ = (0, 0, 90°, 0, 0, 0)" and the ENU figure's
    "48.137° N, 11.575° E" by hand; now they are formatted from robot.qd and the site."""
    pytest.importorskip("matplotlib")
    from posekit.cli import figures

    assert "θ = (0, 0, 90°, 0, 0, 0)" in figures.puma_figure().axes[0].get_title()
    assert "48.137° N, 11.575° E" in figures.enu_figure().axes[0].get_title()
    make = pk.puma560

    def other_pose():
        robot = make()
        robot.qd = np.deg2rad([10.0, 0.0, 90.0, 0.0, -20.5, 0.0])
        return robot

    monkeypatch.setattr(pk, "puma560", other_pose)
    monkeypatch.setattr(figures, "SITE", np.array([-33.8688, -151.2093, 58.0]))
    assert "θ = (10°, 0, 90°, 0, -20.5°, 0)" in figures.puma_figure().axes[0].get_title()
    assert "33.8688° S, 151.209° W" in figures.enu_figure().axes[0].get_title()
