"""Placing a bake on a shot's timeline (--start-at, --fps) and ranges that reach past the scene
(warned) or do not land on their end (warned and documented)."""
from __future__ import annotations

import os

import numpy as np
from click.testing import CliRunner
from pxr import Usd, UsdGeom

import maxpath
from clients import three_sample
from maxpath.cli import main
from maxpath.convert import Z_TO_Y_UP

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
QUICK = os.path.join(ROOT, "samples", "quickstart.json")


def run(*args):
    return CliRunner().invoke(main, [str(a) for a in args])


def _usd_positions(path, codes):
    stage = Usd.Stage.Open(str(path))
    prim = stage.GetPrimAtPath("/World/Box001")
    xf = UsdGeom.Xformable(prim)
    return stage, np.array([np.array(xf.ComputeLocalToWorldTransform(Usd.TimeCode(float(c))))[3, :3]
                            for c in codes])


def test_start_at_and_retime_in_usd(tmp_path):
    out = tmp_path / "shot.usda"
    r = run("bake", QUICK, "-o", out, "--fps", "24", "--start-at", "1001")
    assert r.exit_code == 0, r.output
    k = np.arange(0, 81)  # 100 frames at 30 fps = 80 frames at 24 fps
    stage, got = _usd_positions(out, 1001 + k)
    assert stage.GetTimeCodesPerSecond() == 24 and stage.GetFramesPerSecond() == 24
    assert stage.GetStartTimeCode() == 1001 and stage.GetEndTimeCode() == 1081
    want = maxpath.evaluate(maxpath.load_scene(QUICK), frames=k * 30 / 24).objects["Box001"].positions
    np.testing.assert_allclose(got, want, atol=1e-9 * 200)
    out2 = tmp_path / "offset.usda"
    assert run("bake", QUICK, "-o", out2, "--start-at", "1001").exit_code == 0
    stage, got = _usd_positions(out2, [1001, 1051])
    want = maxpath.evaluate(maxpath.load_scene(QUICK), frames=[0, 50]).objects["Box001"].positions
    np.testing.assert_allclose(got, want, atol=1e-9 * 200)


def test_retime_in_gltf(tmp_path):
    out = tmp_path / "shot.glb"
    assert run("bake", QUICK, "-o", out, "--fps", "60").exit_code == 0
    times = np.arange(0, 201) / 60.0  # 200 frames at 60 fps
    got = three_sample(str(out), times.astype(np.float32).astype(float))["objects"]["Box001"]
    got = np.array(got).reshape(-1, 4, 4)
    want = maxpath.evaluate(maxpath.load_scene(QUICK), frames=np.arange(0, 201) / 2.0)
    want = want.objects["Box001"].positions
    np.testing.assert_allclose(got[:, 3, :3], (want @ Z_TO_Y_UP) * 0.0254, atol=2e-6)


def test_ranges_past_the_scene_and_off_step_ends_are_warned(tmp_path):
    r = run("bake", QUICK, "-o", tmp_path / "a.usda", "--frames", "1001:1010")
    assert r.exit_code == 0 and "reaches past the scene's range 0..100" in r.stderr
    r = run("bake", QUICK, "-o", tmp_path / "b.usda", "--frames", "0:48:1.25")
    assert r.exit_code == 0 and "48 is not on a step from 0; the last frame is 47.5" in r.stderr
    assert Usd.Stage.Open(str(tmp_path / "b.usda")).GetEndTimeCode() == 47.5
    r = run("bake", QUICK, "-o", tmp_path / "c.usda", "--frames", "0:48:1.2")
    assert r.exit_code == 0 and "warning" not in r.stderr  # 48 = 40 steps of 1.2
