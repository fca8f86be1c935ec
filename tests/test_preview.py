"""maxpath preview draws the paths, the trajectory with axes, and the percent curve."""
from __future__ import annotations

import glob
import os
import sys

import numpy as np
import pytest
from click.testing import CliRunner

import maxpath
from maxpath.cli import main

ROOT = os.path.dirname(os.path.dirname(__file__))
SAMPLES = os.path.join(ROOT, "samples")


def colour_pixels(png, hex_colour, tol=0.08):
    import matplotlib.image as mpimg
    img = mpimg.imread(png)[..., :3]
    target = np.array([int(hex_colour[i:i + 2], 16) / 255 for i in (1, 3, 5)])
    return int((np.abs(img - target).max(axis=2) < tol).sum())


@pytest.mark.parametrize("sample", sorted(glob.glob(os.path.join(ROOT, "samples", "*.json"))),
                         ids=os.path.basename)
def test_preview_of_every_sample_shows_the_trajectory_and_axes(sample, tmp_path):
    out = tmp_path / "p.png"
    r = CliRunner().invoke(main, ["preview", sample, "-o", str(out)])
    assert r.exit_code == 0, r.output
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert colour_pixels(out, "#9467bd") > 300  # the first object's trajectory
    assert colour_pixels(out, "#d62728") > 50   # its X axes
    assert [p.name for p in tmp_path.iterdir()] == ["p.png"]


def test_svg_and_object_filter(tmp_path):
    out = tmp_path / "p.svg"
    sample = os.path.join(ROOT, "samples", "relative_offset.json")
    r = CliRunner().invoke(main, ["preview", sample, "-o", str(out), "--object", "Wagon_Right"])
    assert r.exit_code == 0, r.output
    text = out.read_text()
    assert "<svg" in text and "Wagon_Right" in text and "Wagon_Left" not in text


def test_missing_matplotlib_is_a_clear_message(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "matplotlib", None)
    r = CliRunner().invoke(main, ["preview", os.path.join(ROOT, "samples", "quickstart.json"),
                                  "-o", str(tmp_path / "p.png")])
    assert r.exit_code == 2
    assert "pip install -e '.[preview]'" in r.stderr  # the command that works from a clone
    r = CliRunner().invoke(main, ["preview", os.path.join(ROOT, "samples", "quickstart.json"),
                                  "-o", str(tmp_path / "p.jpg")])
    assert r.exit_code == 2 and ".png or .svg" in r.stderr


def test_a_camera_shows_its_view_direction(tmp_path):
    out = tmp_path / "w.svg"
    sample = os.path.join(ROOT, "samples", "walkthrough_camera.json")
    r = CliRunner().invoke(main, ["preview", sample, "-o", str(out)])
    assert r.exit_code == 0, r.output
    text = out.read_text()
    assert "camera view direction amber" in text and "#e6a800" in text.lower()


def test_frame_labels_never_overlap(tmp_path):
    """Labels placed by the preview keep clear of each other as the renderer draws them."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from maxpath.preview import _place_labels
    fig, ax = plt.subplots(figsize=(4, 3), dpi=110)
    t = np.linspace(0, 2 * np.pi, 400)
    pts = np.stack([np.cos(t), np.sin(t)], axis=1)
    ax.plot(pts[:, 0], pts[:, 1])
    ax.set_xlim(-1.5, 1.5)
    ax.set_ylim(-1.5, 1.5)
    fig.tight_layout()
    labels = [(pts[0], "start (0)", "k", (5, -10)), (pts[-1], "end (399)", "k", (5, 5))]
    labels += [(p, str(k), "k", (3, 3)) for k, p in enumerate(pts) if k % 3 == 0]
    shown = _place_labels(fig, ax, labels)
    assert "start (0)" in shown and "end (399)" in shown and 10 < len(shown) < len(labels)
    fig.canvas.draw()
    boxes = [a.get_window_extent() for a in ax.texts]
    assert len(boxes) == len(shown)
    for n, a in enumerate(boxes):
        for b in boxes[n + 1:]:
            assert not a.overlaps(b), (a, b)
    plt.close(fig)


def test_the_title_and_the_legend_give_one_spacing(tmp_path, monkeypatch):
    import matplotlib.pyplot as plt
    seen = {}
    real_close = plt.close

    def keep(fig):
        seen["fig"] = fig
    monkeypatch.setattr(plt, "close", keep)
    scene = maxpath.load_scene(os.path.join(SAMPLES, "aircraft_circuit.json"))
    from maxpath.preview import render_preview
    render_preview(scene, str(tmp_path / "p.png"), axes_every=20)
    fig = seen["fig"]
    assert "axes every 20 frames" in fig._suptitle.get_text()
    # the views' legend: in its own row (the axes without a title, below the views)
    (legend,) = [[t.get_text() for t in ax.get_legend().get_texts()] for ax in fig.axes
                 if ax.get_legend() is not None and not ax.axison]
    assert any(t.endswith(": every 20 frames") for t in legend), legend
    assert not [t for t in legend if "every" in t and not t.endswith("every 20 frames")]
    real_close(fig)


@pytest.mark.parametrize("sample", ["car_with_wheels.json", "roller_coaster_loop.json",
                                    "aircraft_circuit.json"])
def test_legend_covers_no_track_and_views_keep_true_proportions(sample):
    """The legend has a row of its own (it overlaps neither view); each view has one scale on
    both axes (a unit across is as long as a unit up), and its limits hold every track."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from maxpath.preview import preview_figure
    scene = maxpath.load_scene(os.path.join(SAMPLES, sample))
    fig = preview_figure(scene)
    try:
        fig.canvas.draw()
        renderer = fig.canvas.get_renderer()
        top, side = [ax for ax in fig.axes if ax.get_title().startswith(("Top", "Side"))]
        (legend,) = [ax.get_legend() for ax in fig.axes
                     if ax.get_legend() is not None and ax not in (top, side)
                     and ax.get_legend().get_texts()[0].get_text().startswith("path")]
        box = legend.get_window_extent(renderer)
        for ax in (top, side):
            assert ax.get_legend() is None
            assert not box.overlaps(ax.get_window_extent(renderer)), ax.get_title()
            (x0, y0), (x1, y1) = ax.transData.transform([(0, 0), (1, 1)])
            assert abs(x1 - x0) == pytest.approx(abs(y1 - y0), rel=1e-6), ax.get_title()
        ev = maxpath.evaluate(scene)
        for m in list(ev.objects.values()) + list(ev.nodes.values()):
            for ax, (i, j) in ((top, (0, 1)), (side, (0, 2))):
                lo, hi = ax.get_xlim(), ax.get_ylim()
                assert lo[0] <= m.positions[:, i].min() and m.positions[:, i].max() <= lo[1]
                assert hi[0] <= m.positions[:, j].min() and m.positions[:, j].max() <= hi[1]
    finally:
        plt.close(fig)
