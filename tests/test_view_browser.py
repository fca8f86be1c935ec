"""The pages `maxpath view` writes, played in headless Chromium (the system's: Debian's
``chromium``, which scripts/test.sh installs where it can) with every network request blocked:
no request attempted, no console error, and the matrices and fields of view the page's own
three.js scene holds are `maxpath eval`'s, converted to glTF's space, within float32.

The screenshots go to $MAXPATH_SCREENSHOTS when it is set (docs/images holds the README's),
else to the test's temporary folder."""
from __future__ import annotations

import glob
import json
import math
import os
import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

import maxpath
from maxpath.camera import lens
from maxpath.cli import main
from maxpath.convert import Z_TO_Y_UP
from maxpath.timebase import Timebase

ROOT = os.path.dirname(os.path.dirname(__file__))
JS = os.path.join(ROOT, "tests", "js")
SAMPLES = sorted(glob.glob(os.path.join(ROOT, "samples", "*.json")))


def _chromium():
    for name in ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable"):
        path = shutil.which(name)
        if path:
            return path
    return None


CHROMIUM = _chromium()
PLAYWRIGHT = os.path.isdir(os.path.join(JS, "node_modules", "playwright-core"))
pytestmark = [
    pytest.mark.skipif(CHROMIUM is None, reason="no Chromium on this machine (Debian: apt-get install "
                       "chromium; scripts/test.sh installs it where it can)"),
    pytest.mark.skipif(not PLAYWRIGHT, reason="tests/js has no playwright-core: npm ci --prefix tests/js"),
]


def run(*args):
    return CliRunner().invoke(main, [str(a) for a in args])


def play(jobs):
    """Run the jobs in one Chromium (tests/js/view_page.mjs); every page must have worked offline."""
    with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as fh:
        json.dump(jobs, fh)
    try:
        out = subprocess.run(["node", os.path.join(JS, "view_page.mjs"), CHROMIUM, fh.name],
                             capture_output=True, text=True, timeout=300, cwd=JS, check=False)
    finally:
        os.remove(fh.name)
    assert out.returncode == 0, out.stderr[-3000:]
    results = json.loads(out.stdout)
    for r in results:
        assert r["requests"] == [], f"{r['page']}: requests attempted: {r['requests'][:5]}"
        assert r["console_errors"] == [], f"{r['page']}: console errors: {r['console_errors'][:5]}"
        assert r["page_errors"] == [], f"{r['page']}: uncaught: {r['page_errors'][:5]}"
    return results


def expected(sample):
    """`maxpath eval --format json`'s world matrices in glTF's space (4x4, row-vector form, as
    three.js's column-major elements read row by row), every camera's vertical fov in degrees,
    and the extent of the motion (metres)."""
    r = run("eval", sample, "--format", "json")
    assert r.exit_code == 0, r.output
    doc = json.loads(r.stdout)
    scene = maxpath.load_scene(sample)
    mpu = scene.units.meters_per_unit
    out, fov = {}, {}
    every = {**doc["objects"], **doc.get("nodes", {})}
    frames = None
    for name, m in every.items():
        mats = np.array(m["matrices"], dtype=float)  # (F, 4, 3) 3ds Max rows
        frames = np.array(m["frames"], dtype=float)
        camera = scene.object(name).camera if scene.has_object(name) else scene.node(name).camera
        rot = mats[:, :3] @ Z_TO_Y_UP
        if camera is None:
            rot = Z_TO_Y_UP.T @ rot
        full = np.zeros((len(mats), 4, 4))
        full[:, :3, :3] = rot
        full[:, 3, :3] = mats[:, 3] @ Z_TO_Y_UP * mpu
        full[:, 3, 3] = 1
        out[name] = full
        if camera is not None:
            fov[name] = np.degrees(lens(camera, frames, Timebase.of(scene))[1])
    pos = np.concatenate([m[:, 3, :3] for m in out.values()])
    extent = max(float(np.linalg.norm(pos.max(axis=0) - pos.min(axis=0))), 1.0)
    return frames, out, fov, extent


def assert_matrices(got, want, extent, what):
    got = np.asarray(got, dtype=float).reshape(-1, 4, 4)
    np.testing.assert_allclose(got[:, 3, :3], want[:, 3, :3], atol=1e-5 * extent, rtol=0,
                               err_msg=f"{what}: translation")
    scale = max(1.0, float(np.abs(want[:, :3, :3]).max()))
    np.testing.assert_allclose(got[:, :3, :3], want[:, :3, :3], atol=math.radians(1e-3) * scale, rtol=0,
                               err_msg=f"{what}: rotation")
    np.testing.assert_allclose(got[:, :, 3], want[:, :, 3], atol=1e-7, err_msg=f"{what}: last column")


@pytest.fixture(scope="module")
def pages(tmp_path_factory):
    d = tmp_path_factory.mktemp("pages")
    out = {}
    for s in SAMPLES:
        page = d / (os.path.splitext(os.path.basename(s))[0] + ".html")
        r = run("view", s, "-o", page)
        assert r.exit_code == 0, r.output
        out[s] = str(page)
    return out


def test_check_mode_holds_eval_at_every_frame_of_every_sample(pages):
    """#check: every baked frame, every moved node and camera; the samples include the version 3
    rigs (car_with_wheels, bobbing_boat, coaster_target_camera, exporter_output_rig) and cameras
    (walkthrough_camera's animated fov, the coaster's target camera)."""
    results = play([{"page": p, "check": True} for p in pages.values()])
    cameras = 0
    for sample, r in zip(pages, results, strict=True):
        check = r["check"]
        assert check["done"] is True, check
        frames, want, fov, extent = expected(sample)
        np.testing.assert_allclose(check["frames"], frames, atol=1e-9)
        fps = maxpath.load_scene(sample).time.fps
        np.testing.assert_allclose(check["times"], (frames - frames[0]) / fps, atol=1e-6)
        for name, mats in want.items():
            assert name in check["nodes"], f"{sample}: {name} not in the page's check"
            assert_matrices(check["nodes"][name], mats, extent, f"{os.path.basename(sample)} {name}")
        assert set(check["fov"]) == set(fov), sample
        for name, v in fov.items():
            np.testing.assert_allclose(check["fov"][name], v, atol=1e-3, err_msg=f"{sample} {name} fov")
            cameras += 1
    assert cameras >= 2


def test_stepping_and_looking_through_a_camera(pages, tmp_path):
    """Driven as a user does: frames set, stepped with the keyboard, then the view through the
    walkthrough camera (its animated fov) at several frames; and screenshots of what it shows."""
    shots = os.environ.get("MAXPATH_SCREENSHOTS") or str(tmp_path)
    os.makedirs(shots, exist_ok=True)
    car = pages[os.path.join(ROOT, "samples", "car_with_wheels.json")]
    walk = pages[os.path.join(ROOT, "samples", "walkthrough_camera.json")]
    coaster = pages[os.path.join(ROOT, "samples", "coaster_target_camera.json")]
    car_steps = [{"frame": 0}, {"frame": 37}, {"key": "ArrowRight"}, {"key": "ArrowRight"},
                 {"key": "ArrowLeft"},
                 {"frame": 60}, {"select": "Car"}, {"frameSelection": True},
                 {"screenshot": os.path.join(shots, "view-car.png")},
                 {"view": "top"}, {"screenshot": os.path.join(shots, "view-car-top.png")}]
    walk_steps = [{"frame": 40}, {"through": "WalkCam"}, {"frame": 150}, {"frame": 233},
                  {"key": "ArrowRight"},
                  {"screenshot": os.path.join(shots, "view-walkthrough-camera.png")}, {"through": None}]
    coaster_steps = [{"frame": 50}, {"select": "Cart"}, {"frameSelection": True},
                     {"screenshot": os.path.join(shots, "view-coaster.png")}]
    car_r, walk_r, coaster_r = play([{"page": car, "steps": car_steps}, {"page": walk, "steps": walk_steps},
                                     {"page": coaster, "steps": coaster_steps}])
    # the car: frames 0, 37, 38, 39, 38, 60; each state's matrices are eval's at that frame
    frames, want, _, extent = expected(os.path.join(ROOT, "samples", "car_with_wheels.json"))
    for state, k in zip(car_r["states"], [0, 37, 38, 39, 38, 60, 60, 60, 60], strict=True):
        assert state["index"] == k and state["frame"] == frames[k]
        assert state["label"] == f"frame {frames[k]:g}"
        for name, mats in want.items():
            assert_matrices(state["nodes"][name], mats[k:k + 1], extent, f"car frame {k} {name}")
    assert car_r["states"][0]["webgl"] is True  # the screenshots show a real WebGL drawing
    # the walkthrough camera, looked through
    frames, want, fov, extent = expected(os.path.join(ROOT, "samples", "walkthrough_camera.json"))
    for state, k in zip(walk_r["states"][1:5], [40, 150, 233, 234], strict=True):
        assert state["through"] == "WalkCam" and state["index"] == k
        cam = state["camera"]
        assert cam["fov"] == pytest.approx(fov["WalkCam"][k], abs=1e-3)
        # the projection the page renders with is that field of view's
        p = np.array(cam["projection"]).reshape(4, 4)
        assert p[1, 1] == pytest.approx(1 / math.tan(math.radians(fov["WalkCam"][k]) / 2), rel=1e-5)
        assert_matrices(cam["world"], want["WalkCam"][k:k + 1], extent, f"WalkCam frame {k}")
    assert walk_r["states"][-1]["through"] is None
    assert coaster_r["states"][-1]["selected"] == ["Cart"]
    for name in ("view-car.png", "view-car-top.png", "view-walkthrough-camera.png", "view-coaster.png"):
        assert os.path.getsize(os.path.join(shots, name)) > 20_000, name  # a drawing, not a blank page


def test_a_pipeline_reads_check_with_dump_dom(pages, tmp_path):
    """docs/view.md's command, as it is: `chromium --headless --dump-dom PAGE#check`."""
    import html
    import re
    page = pages[os.path.join(ROOT, "samples", "walkthrough_camera.json")]
    out = subprocess.run([CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
                          "--disable-background-networking", "--disable-component-update", "--disable-sync",
                          f"--user-data-dir={tmp_path / 'profile'}", "--dump-dom", f"file://{page}#check"],
                         capture_output=True, text=True, timeout=120, check=False)
    assert out.returncode == 0, out.stderr[-2000:]
    m = re.search(r'<pre id="maxpath-check">(.*?)</pre>', out.stdout, re.S)
    assert m, out.stdout[-500:]
    check = json.loads(html.unescape(m.group(1)))
    assert check["done"] is True and len(check["frames"]) == 301 and list(check["fov"]) == ["WalkCam"]


def test_diff_html_shows_the_worst_frame_the_cli_reports(tmp_path):
    """Two motions that differ (a knot moved): the report's worst frame is the one `diff` reports
    for the largest difference against its tolerance; one click sets the view there."""
    tree = json.loads(Path(os.path.join(ROOT, "samples", "quickstart.json")).read_text())
    knot = tree["shapes"][0]["splines"][0]["knots"][1]
    for key in ("point", "in", "out"):
        knot[key][1] += 4.0
    b_scene = tmp_path / "moved.json"
    b_scene.write_text(json.dumps(tree))
    b = tmp_path / "moved.glb"
    assert run("bake", b_scene, "-o", b).exit_code == 0
    a = os.path.join(ROOT, "samples", "quickstart.json")
    report = tmp_path / "report.html"
    r = run("diff", a, b, "--html", report, "--json")
    assert r.exit_code == 1, r.output
    cli = json.loads(r.stdout)
    candidates = [(o["max_position_error"] / cli["pos_tol"], o["worst_position_frame"], o["name"])
                  for o in cli["objects"]] + \
                 [(o["max_rotation_error_deg"] / cli["rot_tol_deg"], o["worst_rotation_frame"], o["name"])
                  for o in cli["objects"]]
    _, frame, name = max(candidates)
    assert 0 < frame < 100
    shots = os.environ.get("MAXPATH_SCREENSHOTS") or str(tmp_path)
    os.makedirs(shots, exist_ok=True)
    (res,) = play([{"page": str(report), "steps": [{"frame": 0}, {"worst": True},
                                                   {"screenshot": os.path.join(shots, "view-diff.png")}]}])
    start, worst = res["states"]
    assert start["frame"] == 0
    assert worst["frame"] == frame and worst["selected"] == [name, name]  # A's and B's
    # the verdict and the table as diff prints them
    text = report.read_text("utf-8")
    assert "DIFFERENT" in text and "tolerances: position 0.001 units" in text
