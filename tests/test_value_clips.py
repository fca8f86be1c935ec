"""Long USD bakes as value clips (formats/usd/clips.py): the same motion as one layer, composed by
pxr (1e-9 relative, at the baked time codes and between them), clean for UsdValidation, read back
by diff, atomic like every output, and never replacing a folder maxpath did not write."""
from __future__ import annotations

import os

import numpy as np
import pytest
from click.testing import CliRunner
from pxr import Sdf, Usd, UsdGeom

import maxpath
from maxpath.cli import main
from maxpath.errors import OutputError
from maxpath.formats.usd import UsdOptions, chunking
from maxpath.options import BakeOptions
from test_usd_output import check_ops, validation_errors

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SAMPLES = os.path.join(ROOT, "samples")


def run(*args):
    return CliRunner().invoke(main, [str(a) for a in args])


def clipped(n):
    return BakeOptions(outputs=(UsdOptions(clip_frames=n),))


def worlds(stage, times):
    out = {}
    for prim in stage.Traverse():
        if prim.IsA(UsdGeom.Xformable):
            x = UsdGeom.Xformable(prim)
            out[str(prim.GetPath())] = np.array([np.array(x.ComputeLocalToWorldTransform(Usd.TimeCode(t)))
                                                 for t in times])
    return out


@pytest.mark.parametrize("sample", ["car_with_wheels", "walkthrough_camera", "vehicle_on_rig",
                                    "coaster_target_camera"])
@pytest.mark.parametrize("ext", ["usda", "usdc"])
def test_clips_compose_to_the_single_layer(tmp_path, sample, ext):
    scene = maxpath.load_scene(os.path.join(SAMPLES, f"{sample}.json"))
    one, clips = tmp_path / f"one.{ext}", tmp_path / f"clips.{ext}"
    maxpath.bake(scene, str(one), clipped(0))
    maxpath.bake(scene, str(clips), clipped(37))  # chunks that do not divide the range
    assert not (tmp_path / "one.clips").exists()
    folder = tmp_path / "clips.clips"
    names = sorted(os.listdir(folder))
    assert names[0] == "clip_0000.usdc" and names[-1] == "manifest.usda" and len(names) > 3
    a, b = Usd.Stage.Open(str(one)), Usd.Stage.Open(str(clips))
    t0, t1 = a.GetStartTimeCode(), a.GetEndTimeCode()
    assert (b.GetStartTimeCode(), b.GetEndTimeCode()) == (t0, t1)
    times = np.concatenate([np.arange(t0, t1 + 1e-9, 1.0), np.arange(t0, t1, 0.37)])
    wa, wb = worlds(a, times), worlds(b, times)
    assert set(wa) == set(wb)
    for path, m in wa.items():
        np.testing.assert_allclose(wb[path], m, rtol=0, atol=1e-9 * max(1.0, np.abs(m).max()), err_msg=path)
    for prim in a.Traverse():
        if prim.IsA(UsdGeom.Camera):
            fa = [UsdGeom.Camera(prim).GetFocalLengthAttr().Get(t) for t in times]
            fb = [UsdGeom.Camera(b.GetPrimAtPath(prim.GetPath())).GetFocalLengthAttr().Get(t) for t in times]
            np.testing.assert_allclose(fb, fa, rtol=1e-7)
    assert validation_errors(b) == []
    check_ops(b)
    # diff reads the clipped file as the same motion as the scene
    r = run("diff", os.path.join(SAMPLES, f"{sample}.json"), clips)
    assert r.exit_code == 0, r.output


def test_the_default_threshold_and_the_option():
    opts = BakeOptions()
    assert chunking(opts, 100, 10_000) is None                 # 10^6 samples: one layer
    assert chunking(opts, 100, 100_000) == 10_000              # 10^7: clips of 10^6 samples
    assert chunking(opts, 1, 3_000_000) == 1_000_000
    assert chunking(opts, 10_000, 1_000) == 100                # never under 100 frames a clip
    assert chunking(clipped(0), 100, 100_000) is None          # 0: one layer, whatever the size
    assert chunking(clipped(50), 1, 51) is None                # one chunk would hold it all
    assert chunking(clipped(50), 1, 52) == 50


def test_a_clipped_package_holds_its_clips(tmp_path):
    scene = maxpath.load_scene(os.path.join(SAMPLES, "car_with_wheels.json"))
    out = tmp_path / "car.usdz"
    maxpath.bake(scene, str(out), clipped(40))
    assert sorted(os.listdir(tmp_path)) == ["car.usdz"]  # nothing beside the package
    inside = Sdf.ZipFile.Open(str(out)).GetFileNames()
    assert inside[0] == "car.usdc" and "car.clips/manifest.usda" in inside
    assert sum(n.startswith("car.clips/clip_") for n in inside) == 6  # 241 frames, 40 a clip
    assert run("diff", os.path.join(SAMPLES, "car_with_wheels.json"), out).exit_code == 0


def test_a_new_bake_replaces_its_own_clips_and_never_a_users_folder(tmp_path):
    scene = maxpath.load_scene(os.path.join(SAMPLES, "quickstart.json"))
    out = tmp_path / "q.usda"
    maxpath.bake(scene, str(out), clipped(10))
    assert len(os.listdir(tmp_path / "q.clips")) == 11  # 101 frames: 10 clips and the manifest
    maxpath.bake(scene, str(out), clipped(50))  # fewer clips: the old ones are gone
    assert sorted(os.listdir(tmp_path / "q.clips")) == ["clip_0000.usdc", "clip_0001.usdc", "manifest.usda"]
    assert [n for n in os.listdir(tmp_path) if n.startswith(".")] == []
    mine = tmp_path / "mine.usda"
    (tmp_path / "mine.clips").mkdir()
    (tmp_path / "mine.clips" / "notes.txt").write_text("mine")
    with pytest.raises(OutputError, match="is not a clips folder maxpath wrote"):
        maxpath.bake(scene, str(mine), clipped(10))
    assert os.listdir(tmp_path / "mine.clips") == ["notes.txt"] and not mine.exists()


def test_an_interrupted_clipped_bake_leaves_everything_as_it_was(tmp_path, monkeypatch):
    scene = maxpath.load_scene(os.path.join(SAMPLES, "quickstart.json"))
    out = tmp_path / "q.usdc"
    maxpath.bake(scene, str(out), clipped(10))
    before = {p: p.read_bytes() for p in tmp_path.rglob("*") if p.is_file()}
    import maxpath.formats.usd.clips as clips
    real, calls = clips.write_clip, []

    def fail_on_third(*a, **k):
        calls.append(1)
        if len(calls) == 3:
            raise KeyboardInterrupt
        return real(*a, **k)
    monkeypatch.setattr(clips, "write_clip", fail_on_third)
    with pytest.raises(KeyboardInterrupt):
        maxpath.bake(scene, str(out), clipped(20))
    assert {p: p.read_bytes() for p in tmp_path.rglob("*") if p.is_file()} == before


def test_chunks_that_disagree_are_written_as_one_layer(tmp_path, monkeypatch):
    import maxpath.formats.usd.clips as clips
    monkeypatch.setattr(clips._Structure, "same", lambda self, data: False)
    scene = maxpath.load_scene(os.path.join(SAMPLES, "car_with_wheels.json"))
    out = tmp_path / "car.usda"
    maxpath.bake(scene, str(out), clipped(40))
    assert sorted(os.listdir(tmp_path)) == ["car.usda"]
    assert run("diff", os.path.join(SAMPLES, "car_with_wheels.json"), out).exit_code == 0


def test_clip_frames_is_refused_where_it_does_not_apply(tmp_path):
    quick = os.path.join(SAMPLES, "quickstart.json")
    assert run("bake", quick, "-o", tmp_path / "base.usda").exit_code == 0
    r = run("bake", quick, "--over", tmp_path / "base.usda", "-o", tmp_path / "o.usda", "--clip-frames", 10)
    assert r.exit_code == 2 and "--clip-frames" in r.stderr
    r = run("bake", quick, "-o", tmp_path / "o.glb", "--clip-frames", 10)
    assert r.exit_code == 2 and "--clip-frames" in r.stderr
    r = run("bake", quick, "-o", tmp_path / "o.usda", "--clip-frames", -1)
    assert r.exit_code == 2


def test_chunks_made_in_the_worker_process_equal_those_made_here(tmp_path):
    """The forked worker evaluates the chunks on one thread (a fork has no thread pool: the
    parent's would wait forever), after this process has used its pool. In a subprocess with a
    timeout, so that a hang fails the test instead of the suite."""
    import subprocess
    import sys
    script = (
        "import sys, maxpath\n"
        "from maxpath.options import BakeOptions\n"
        "from maxpath.formats.usd import UsdOptions\n"
        "sc = maxpath.load_scene(sys.argv[1])\n"
        "maxpath.evaluate(sc)  # the thread pool exists now\n"
        "o = BakeOptions(outputs=(UsdOptions(clip_frames=37),))\n"
        "maxpath.bake(sc, sys.argv[2], o, worker=True)\n"
        "maxpath.bake(sc, sys.argv[3], o, worker=False)\n")
    a, b = tmp_path / "worker.usda", tmp_path / "here.usda"
    p = subprocess.run([sys.executable, "-c", script, os.path.join(SAMPLES, "car_with_wheels.json"), a, b],
                       capture_output=True, text=True, timeout=120, check=False)
    assert p.returncode == 0, p.stderr
    sa, sb = Usd.Stage.Open(str(a)), Usd.Stage.Open(str(b))
    times = np.arange(0, 241, 0.5)
    wa, wb = worlds(sa, times), worlds(sb, times)
    for path, m in wb.items():
        np.testing.assert_array_equal(wa[path], m, err_msg=path)
