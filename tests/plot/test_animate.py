"""A joint trajectory written as a GIF with one frame per sample; MP4 only with ffmpeg."""

import numpy as np
import pytest

pytest.importorskip("matplotlib")
Image = pytest.importorskip("PIL.Image")

import posekit as pk  # noqa: E402
from posekit import plot  # noqa: E402

ROBOT = pk.puma560()


def test_gif_has_one_frame_per_sample(tmp_path):
    q = np.linspace(ROBOT.qz, ROBOT.qd, 5)
    before = q.copy()
    path = plot.animate_trajectory(
        ROBOT, q, tmp_path / "deep" / "puma.gif", dpi=30, figsize=(2.0, 2.0)
    )
    assert path.exists() and path.stat().st_size > 0
    with Image.open(path) as img:
        assert img.format == "GIF"
        assert img.n_frames == 5
        assert img.size == (60, 60)
    np.testing.assert_array_equal(q, before)


def test_degrees_and_a_single_sample(tmp_path):
    path = plot.animate_trajectory(
        ROBOT, [[0, 0, 90, 0, 0, 0]], tmp_path / "one.gif", degrees=True, dpi=20, frames=False
    )
    with Image.open(path) as img:
        assert img.n_frames == 1


def test_mp4_without_ffmpeg_says_so(tmp_path, monkeypatch):
    from matplotlib import animation

    monkeypatch.setattr(animation.writers, "is_available", lambda name: False)
    with pytest.raises(RuntimeError, match="ffmpeg"):
        plot.animate_trajectory(ROBOT, np.zeros((2, 6)), tmp_path / "a.mp4")
    assert not (tmp_path / "a.mp4").exists()


def test_bad_trajectories_and_paths_are_refused(tmp_path):
    with pytest.raises(ValueError, match=r"\(N, 6\)"):
        plot.animate_trajectory(ROBOT, np.zeros(6), tmp_path / "a.gif")
    with pytest.raises(ValueError, match=r"\(N, 6\)"):
        plot.animate_trajectory(ROBOT, np.zeros((0, 6)), tmp_path / "a.gif")
    q = np.zeros((3, 6))
    q[2, 1] = np.nan
    with pytest.raises(ValueError, match="row 2"):
        plot.animate_trajectory(ROBOT, q, tmp_path / "a.gif")
    with pytest.raises(ValueError, match=r"\.gif or \.mp4, got 'a\.avi'"):
        plot.animate_trajectory(ROBOT, np.zeros((2, 6)), tmp_path / "a.avi")


@pytest.mark.parametrize("fps", [0, -1, float("nan"), "10"])
def test_fps_must_be_positive(tmp_path, fps):
    with pytest.raises(ValueError, match="fps > 0"):
        plot.animate_trajectory(ROBOT, np.zeros((2, 6)), tmp_path / "a.gif", fps=fps)
    assert list(tmp_path.iterdir()) == []


def test_a_failed_animation_leaves_no_file(tmp_path, monkeypatch):
    from matplotlib import animation

    grab = animation.PillowWriter.grab_frame

    def broken(self, **kwargs):  # one frame, then the job fails
        if self._frames:
            raise OSError("disk full")
        grab(self, **kwargs)

    monkeypatch.setattr(animation.PillowWriter, "grab_frame", broken)
    with pytest.raises(OSError, match="disk full"):
        plot.animate_trajectory(ROBOT, np.zeros((3, 6)), tmp_path / "a.gif", dpi=20)
    assert list(tmp_path.iterdir()) == []


def test_a_urdf_chain_with_a_prismatic_joint_is_animated(tmp_path, monkeypatch):
    # animate_trajectory took DH tables only ("expected a DHRobot"), where draw_robot takes
    # any chain; the prismatic joint stays in metres with degrees=True
    import matplotlib.animation as animation

    from cli_helpers import RP_URDF

    robot = pk.Robot.from_urdf(RP_URDF)
    q = np.array([[0.0, 0.0], [30.0, 0.25], [57.0, 0.5]])
    seen = []
    real = animation.PillowWriter.grab_frame

    def grab(self, **kw):  # the drawn links of each frame, read back from the figure
        (links,) = [ln for ln in self.fig.axes[0].lines if ln.get_gid() == "links"]
        seen.append(np.array(links.get_data_3d()).T)
        return real(self, **kw)

    monkeypatch.setattr(animation.PillowWriter, "grab_frame", grab)
    path = plot.animate_trajectory(robot, q, tmp_path / "rp.gif", degrees=True, dpi=20)
    with Image.open(path) as img:
        assert img.n_frames == 3
    for row, pts in zip(q, seen, strict=True):
        a, d = np.radians(row[0]), row[1]
        np.testing.assert_allclose(
            pts[-1], [(0.1 + d) * np.cos(a), (0.1 + d) * np.sin(a), 0.0], atol=1e-15
        )
    with pytest.raises(TypeError, match="expected a Robot"):
        plot.animate_trajectory("puma", np.zeros((2, 6)), tmp_path / "x.gif")
