"""USD output read back with pxr: every transform, the metadata, the validators (output.md)."""
from __future__ import annotations

import glob
import math
import os

import numpy as np
import pytest
from pxr import Gf, Usd, UsdGeom, UsdValidation

import maxpath
from helpers import circle_tree, line_tree, scene_from_tree
from maxpath.convert import Z_TO_Y_UP
from maxpath.formats.usd import UsdOptions
from maxpath.options import BakeOptions, FrameOptions
from maxpath.pipeline import bake

ROOT = os.path.dirname(os.path.dirname(__file__))
SAMPLES = sorted(glob.glob(os.path.join(ROOT, "samples", "*.json")) +
                 glob.glob(os.path.join(ROOT, "samples", "*.xml")))


def usd_world(stage, prim_path, times):
    prim = stage.GetPrimAtPath(prim_path)
    assert prim, prim_path
    out = []
    for t in times:
        m = UsdGeom.XformCache(Usd.TimeCode(float(t))).GetLocalToWorldTransform(prim)
        out.append(np.array(m))
    return np.array(out)


def assert_matches_evaluation(stage, ev, up="z"):
    """Every object at every baked time code equals the evaluator to 1e-9 (relative)."""
    for name, m in ev.objects.items():
        prim = [p for p in stage.Traverse() if p.GetCustomDataByKey("maxpath:sourceName") == name
                and p.IsA(UsdGeom.Xformable)][0]
        got = usd_world(stage, prim.GetPath(), m.frames)
        mats = m.matrices
        rot, pos = mats[:, :3], mats[:, 3]
        if up == "y":  # output.md: a world-only change, W C
            rot = rot @ Z_TO_Y_UP
            pos = pos @ Z_TO_Y_UP
        scale = 1.0 + np.abs(pos).max()
        np.testing.assert_allclose(got[:, :3, :3], rot, atol=1e-9 * max(1.0, np.abs(rot).max()))
        np.testing.assert_allclose(got[:, 3, :3], pos, atol=1e-9 * scale)


def validation_errors(stage):
    registry = UsdValidation.ValidationRegistry()
    ctx = UsdValidation.ValidationContext(registry.GetOrLoadAllValidators())
    return [e for e in ctx.Validate(stage)
            if e.GetType() in (UsdValidation.ValidationErrorType.Error,
                               UsdValidation.ValidationErrorType.Warn)]


def check_ops(stage):
    """Every op in xformOpOrder exists with the expected type."""
    expected = {"xformOp:translate": "double3", "xformOp:orient": "quatd",
                "xformOp:scale": "double3", "xformOp:transform": "matrix4d"}
    for prim in stage.Traverse():
        order = prim.GetAttribute("xformOpOrder")
        if not order or not order.HasAuthoredValue():
            continue
        for op in order.Get():
            attr = prim.GetAttribute(op)
            assert attr, f"{prim.GetPath()}: {op} missing"
            assert str(attr.GetTypeName()) == expected[op], (op, attr.GetTypeName())


@pytest.mark.parametrize("sample", SAMPLES, ids=os.path.basename)
@pytest.mark.parametrize("ext", ["usda", "usdc", "usdz"])
def test_every_sample_bakes_and_reads_back(sample, ext, tmp_path):
    scene = maxpath.load_scene(sample)
    out = str(tmp_path / f"out.{ext}")
    bake(scene, out)
    stage = Usd.Stage.Open(out)
    ev = maxpath.evaluate(scene)
    assert_matches_evaluation(stage, ev)
    assert validation_errors(stage) == []
    check_ops(stage)
    assert [p.name for p in tmp_path.iterdir()] == [f"out.{ext}"]  # no temporaries left


def test_stage_metadata(tmp_path):
    tree = circle_tree(follow=True, bank=True)
    tree["time"] = {"fps": 24, "start": 10, "end": 58}
    tree["units"] = {"meters_per_unit": 0.01}
    out = str(tmp_path / "m.usda")
    bake(scene_from_tree(tree, file="scene.json"), out)
    stage = Usd.Stage.Open(out)
    assert UsdGeom.GetStageUpAxis(stage) == "Z"
    assert UsdGeom.GetStageMetersPerUnit(stage) == 0.01
    assert stage.GetTimeCodesPerSecond() == 24 and stage.GetFramesPerSecond() == 24
    assert (stage.GetStartTimeCode(), stage.GetEndTimeCode()) == (10, 58)
    assert stage.GetDefaultPrim().GetPath() == "/World"
    layer = stage.GetRootLayer()
    assert layer.customLayerData["maxpath"]["source"] == "scene.json"
    assert "maxpath" in layer.documentation
    attr = stage.GetPrimAtPath("/World/O").GetAttribute("xformOp:translate")
    assert attr.GetTimeSamples() == [float(f) for f in range(10, 59)]
    assert stage.GetPrimAtPath("/World/O").GetAttribute("xformOpOrder").Get() == \
        ["xformOp:translate", "xformOp:orient"]


def test_scale_op_only_when_needed_and_matrix_mode(tmp_path):
    tree = circle_tree(follow=True, bank=True)
    tree["objects"][0]["local_scale"] = [2, 1, 0.5]
    tree["objects"][0]["local_rotation"] = [0.1, 0.2, 0.3, 0.9]
    scene = scene_from_tree(tree)
    ev = maxpath.evaluate(scene)
    for xform, order in (("ops", ["xformOp:translate", "xformOp:orient", "xformOp:scale"]),
                         ("matrix", ["xformOp:transform"])):
        out = str(tmp_path / f"{xform}.usdc")
        bake(scene, out, BakeOptions(outputs=(UsdOptions(xform=xform),)))
        stage = Usd.Stage.Open(out)
        assert list(stage.GetPrimAtPath("/World/O").GetAttribute("xformOpOrder").Get()) == order
        assert_matches_evaluation(stage, ev)
        check_ops(stage)


def test_up_axis_y_converts_the_scene(tmp_path):
    scene = maxpath.load_scene(os.path.join(ROOT, "samples", "roller_coaster_loop.json"))
    out = str(tmp_path / "y.usda")
    bake(scene, out, BakeOptions(outputs=(UsdOptions(up_axis="y"),)))
    stage = Usd.Stage.Open(out)
    assert UsdGeom.GetStageUpAxis(stage) == "Y"
    assert_matches_evaluation(stage, maxpath.evaluate(scene), up="y")
    assert validation_errors(stage) == []


def test_legal_unique_names_keep_the_source_name(tmp_path):
    tree = line_tree([(0, 0, 0), (100, 0, 0)])
    o = tree["objects"][0]
    tree["objects"] = [dict(o, name=n) for n in ("Box 001", "Box-001", "3ds:Box", "Paths")]
    out = str(tmp_path / "n.usda")
    bake(scene_from_tree(tree), out)
    stage = Usd.Stage.Open(out)
    kids = {p.GetName(): p for p in stage.GetPrimAtPath("/World").GetChildren()}
    # output.md: invalid characters become "_", a leading "_" where a name cannot start
    assert set(kids) == {"Box_001", "Box_001_1", "_3ds_Box", "Paths", "Paths_1"}
    assert kids["Box_001_1"].GetCustomDataByKey("maxpath:sourceName") == "Box-001"
    assert kids["Box_001_1"].GetDisplayName() == "Box-001"
    assert kids["Paths_1"].GetCustomDataByKey("maxpath:sourceName") == "Paths"
    assert kids["Paths"].GetChildren()[0].GetTypeName() == "BasisCurves"


def test_quaternions_keep_one_hemisphere(tmp_path):
    scene = scene_from_tree(circle_tree(follow=True, bank=True, percent={
        "type": "linear", "keys": [{"time": 0, "value": 0}, {"time": 100, "value": 300}]}))
    out = str(tmp_path / "h.usda")
    bake(scene, out)
    stage = Usd.Stage.Open(out)
    attr = stage.GetPrimAtPath("/World/O").GetAttribute("xformOp:orient")
    qs = [attr.Get(t) for t in attr.GetTimeSamples()]
    q = np.array([[*x.GetImaginary(), x.GetReal()] for x in qs])
    assert (np.einsum("ij,ij->i", q[1:], q[:-1]) >= 0).all()
    # USD interpolates between samples the short way: half a frame lies between its neighbours
    mid = attr.Get(10.5)
    a, b = attr.Get(10), attr.Get(11)
    assert Gf.Dot(mid, a) > 0.99 and Gf.Dot(mid, b) > 0.99


def test_paths_are_bezier_basis_curves_in_world_space(tmp_path):
    tree = circle_tree()
    tree["shapes"][0]["transform"] = [[1, 0, 0], [0, 1, 0], [0, 0, 1], [5, 6, 7]]
    tree["shapes"].append({"name": "Open", "splines": [{"knots": [
        {"point": [0, 0, 0], "out": [10, 0, 0]}, {"point": [30, 0, 0], "in": [20, 0, 0]}]}]})
    tree["objects"][0]["path_constraint"]["paths"].append({"shape": "Open"})
    out = str(tmp_path / "p.usda")
    bake(scene_from_tree(tree), out)
    stage = Usd.Stage.Open(out)
    c = UsdGeom.BasisCurves(stage.GetPrimAtPath("/World/Paths/C"))
    assert (c.GetTypeAttr().Get(), c.GetBasisAttr().Get(), c.GetWrapAttr().Get()) == \
        ("cubic", "bezier", "periodic")
    pts = np.array(c.GetPointsAttr().Get())
    assert len(pts) == 12 and list(c.GetCurveVertexCountsAttr().Get()) == [12]
    np.testing.assert_allclose(pts[0], [105, 6, 7])
    o = UsdGeom.BasisCurves(stage.GetPrimAtPath("/World/Paths/Open"))
    assert o.GetWrapAttr().Get() == "nonperiodic"
    np.testing.assert_allclose(np.array(o.GetPointsAttr().Get()),
                               [[0, 0, 0], [10, 0, 0], [20, 0, 0], [30, 0, 0]])
    bake(scene_from_tree(tree), str(tmp_path / "np.usda"), BakeOptions(paths=False))
    assert not Usd.Stage.Open(str(tmp_path / "np.usda")).GetPrimAtPath("/World/Paths")


def test_substeps_and_frame_ranges(tmp_path):
    scene = scene_from_tree(circle_tree(follow=True))
    out = str(tmp_path / "s.usdc")
    bake(scene, out, BakeOptions(frames=FrameOptions(range=(10, 12, 1), substeps=4)))
    stage = Usd.Stage.Open(out)
    attr = stage.GetPrimAtPath("/World/O").GetAttribute("xformOp:translate")
    assert attr.GetTimeSamples() == [10 + i / 4 for i in range(9)]
    ev = maxpath.evaluate(scene, frames=[10.25, 11.75])
    got = usd_world(stage, "/World/O", [10.25, 11.75])
    np.testing.assert_allclose(got[:, 3, :3], ev.objects["O"].positions, atol=1e-9)
    assert stage.GetStartTimeCode() == 10 and stage.GetEndTimeCode() == 12
    assert not math.isnan(got.sum())


def test_a_dot_usd_output_is_written_as_crate_as_pxr_writes_it(tmp_path):
    """`-o shot.usd`, the extension most pipelines use: crate, as pxr writes a new .usd layer."""
    import subprocess
    import sys
    from click.testing import CliRunner
    from pxr import Sdf
    from maxpath.cli import main
    quick = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "samples",
                         "quickstart.json")
    out = tmp_path / "shot.usd"
    r = CliRunner().invoke(main, ["bake", quick, "-o", str(out)])
    assert r.exit_code == 0, r.output
    assert out.read_bytes()[:8] == b"PXR-USDC"
    own = Sdf.Layer.CreateNew(str(tmp_path / "pxr.usd"))  # what pxr itself writes for .usd
    own.Save()
    assert (tmp_path / "pxr.usd").read_bytes()[:8] == b"PXR-USDC"
    assert CliRunner().invoke(main, ["diff", quick, str(out)]).exit_code == 0
    helptext = subprocess.run([sys.executable, "-m", "maxpath.cli", "bake", "--help"], capture_output=True,
                              text=True, check=True).stdout
    assert ".usd (written as crate, as pxr writes .usd)" in " ".join(helptext.split())
