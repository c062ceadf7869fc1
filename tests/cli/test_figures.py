"""The tour's figures are written, and `posekit tour --out DIR` lists them."""

import numpy as np
import pytest

pytest.importorskip("matplotlib")

from posekit.cli.figures import write_tour_figures
from posekit.cli.main import main

NAMES = {
    "frames.png",
    "puma560.png",
    "puma560_ik.png",
    "euler.png",
    "enu.png",
    "puma560.gif",
    "gnss_sky.png",  # the real station's, from tests/data/gnss in a source checkout
    "gnss_enu.png",
}


def test_write_tour_figures_creates_the_folder_and_non_empty_files(tmp_path):
    from PIL import Image

    out = tmp_path / "a" / "b"
    paths = write_tour_figures(out)
    assert {p.name for p in paths} == NAMES
    for p in paths:
        assert p.parent == out and p.stat().st_size > 1000
        with Image.open(p) as img:
            assert img.format == ("GIF" if p.suffix == ".gif" else "PNG")
    with Image.open(out / "puma560.gif") as img:
        assert img.n_frames == 20


def test_tour_out_returns_0_and_lists_the_files(tmp_path, capsys):
    assert main(["tour", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    for name in NAMES:
        assert f"wrote {tmp_path / name}" in out
        assert (tmp_path / name).stat().st_size > 0


def test_tour_out_without_matplotlib_says_so_before_printing_anything(
    capsys, monkeypatch, tmp_path
):
    import importlib.util

    real = importlib.util.find_spec
    monkeypatch.setattr(
        importlib.util,
        "find_spec",
        lambda name, *a: None if name == "matplotlib" else real(name, *a),
    )
    with pytest.raises(SystemExit) as exit_:
        main(["tour", "--out", str(tmp_path / "figs")])
    assert exit_.value.code == 2
    out, err = capsys.readouterr()
    assert out == "" and "pip install 'posekit[plot]'" in err
    assert not (tmp_path / "figs").exists()


# --- what a reader sees (issue 10, section 4.9): geometry on the rendered figures -----------


def _drawn_axes(ax, faded=False):
    """``{gid: (origin, tip)}`` of the triad segments drawn in ``ax`` (opaque ones only)."""
    out = {}
    for line in ax.lines:
        gid = line.get_gid() or ""
        if gid.startswith("frame:") and (faded or (line.get_alpha() or 1.0) >= 1.0):
            xs, ys, zs = line.get_data_3d()
            out[gid] = np.array([[xs[0], ys[0], zs[0]], [xs[-1], ys[-1], zs[-1]]])
    return out


def _screen_direction(ax, seg):
    from posekit.plot.axes import screen_points

    a, b = screen_points(ax, seg)
    return b - a


def _panels(make, n):
    """The ``n`` 3D panels of the figure ``make()`` builds, rendered."""
    fig = make()
    _render(fig)
    panels = [ax for ax in fig.axes if ax.name == "3d"]
    assert len(panels) == n
    return panels


def test_every_euler_panel_shows_every_axis_apart_from_the_others():
    # regression: in "R(z, ψ=30°)" the y' axis lay exactly behind z from the default view
    from posekit.cli.figures import euler_figure

    for ax in _panels(euler_figure, 4):
        dirs = [_screen_direction(ax, seg) for seg in _drawn_axes(ax).values()]
        assert len(dirs) == 3
        longest = max(np.linalg.norm(d) for d in dirs)
        for i in range(3):
            assert np.linalg.norm(dirs[i]) > 0.3 * longest, ax.get_title()  # not end-on
            for j in range(i):
                c = dirs[i] @ dirs[j] / (np.linalg.norm(dirs[i]) * np.linalg.norm(dirs[j]))
                assert c < np.cos(np.radians(12.0)), ax.get_title()  # 12° apart on screen


def _render(fig):
    """Draw ``fig`` on an Agg canvas (as plot.save does): the layout and views are final."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    return canvas.get_renderer()


def _label_boxes(fig, pad=1.0):
    """``{text: Bbox}`` in pixels of every 3D label as drawn, ``pad`` pixels added around.

    A 3D text's own window extent is not where it was drawn (mplot3d projects its anchor only
    while drawing), so the anchor is projected here and the extent's size placed at it."""
    from matplotlib.transforms import Bbox

    from posekit.plot.axes import screen_points

    renderer = _render(fig)
    boxes = {}
    for ax in fig.axes:
        for t in ax.texts:
            text = t.get_text().strip()
            if not text or not hasattr(t, "get_position_3d"):
                continue
            x, y = ax.transData.transform(screen_points(ax, t.get_position_3d())[0])
            size = t.get_window_extent(renderer)
            w, h = size.width, size.height
            y0 = y - h if t.get_va() == "top" else y
            assert t.get_ha() == "left"
            boxes[text] = Bbox([[x - pad, y0 - pad], [x + w + pad, y0 + h + pad]])
    return boxes


def test_puma_labels_do_not_overprint():
    # regression: "S6" overprinted "S4, S5" ("S4, S5S6")
    from posekit.cli.figures import puma_figure

    fig = puma_figure()
    _render(fig)
    boxes = _label_boxes(fig)
    assert {"S0, S1", "S2, S3", "S4, S5", "S6"} <= set(boxes)
    names = sorted(boxes)
    for i, a in enumerate(names):
        for b in names[:i]:
            assert not boxes[a].overlaps(boxes[b]), (a, b)


def test_no_ecef_axis_ends_on_the_enu_origin_on_screen():
    # regression: the ECEF y axis ended exactly on Munich's ENU origin (read as a radius)
    from posekit.cli.figures import enu_figure
    from posekit.plot.axes import screen_points

    fig = enu_figure()
    _render(fig)
    (ax,) = fig.axes
    segs = _drawn_axes(ax)
    enu_origin = screen_points(ax, segs["frame:ENU (Munich):x"][0])[0]
    ecef = [s for gid, s in segs.items() if gid.startswith("frame:ECEF:")]
    span = np.ptp(screen_points(ax, np.concatenate(ecef)), axis=0).max()
    for seg in ecef:
        a, b = screen_points(ax, seg)
        t = np.clip((enu_origin - a) @ (b - a) / ((b - a) @ (b - a)), 0.0, 1.0)
        assert np.linalg.norm(a + t * (b - a) - enu_origin) > 0.08 * span  # clear of the line


@pytest.mark.parametrize(
    "name", ["frames.png", "puma560.png", "puma560_ik.png", "euler.png", "enu.png"]
)
def test_every_figure_says_what_red_green_blue_are(name):
    from posekit.cli.figures import FIGURES

    fig = FIGURES[name]()
    legends = [*fig.legends, *(ax.get_legend() for ax in fig.axes if ax.get_legend())]
    texts = [t.get_text() for leg in legends for t in leg.get_texts()]
    assert texts == ["x axis", "y axis", "z axis"]
    colors = [h.get_color() for leg in legends for h in leg.get_lines()]
    assert colors == ["tab:red", "tab:green", "tab:blue"]


def test_the_ik_panels_name_their_axes_with_readable_ticks():
    # regression: no axis names, ~5 pt tick labels
    from posekit.cli.figures import puma_ik_figure

    for ax in _panels(puma_ik_figure, 8):
        assert (ax.get_xlabel(), ax.get_ylabel(), ax.get_zlabel()) == ("x [m]", "y [m]", "z [m]")
        sizes = [t.get_fontsize() for axis in (ax.xaxis, ax.yaxis, ax.zaxis)
                 for t in axis.get_ticklabels()]  # fmt: skip
        assert sizes and min(sizes) >= 7
