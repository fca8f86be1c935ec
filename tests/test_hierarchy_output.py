"""Version 2 in the files (output.md, semantics sections 9-11): nested prims and nodes holding
local transforms that compose back to the evaluation, cameras as their clients see them, and
the up-axis rules, checked through pxr and three.js rather than through maxpath's numbers."""
from __future__ import annotations

import json
import math
import os
from pathlib import Path

import numpy as np
import pytest
from pxr import Gf, Usd, UsdGeom

import maxpath
from clients import assert_gltf_valid, three_sample
from helpers import scene_from_tree
from maxpath.convert import Z_TO_Y_UP
from maxpath.formats.gltf import GltfOptions
from maxpath.formats.usd import UsdOptions
from maxpath.options import BakeOptions
from maxpath.pipeline import bake
from test_usd_output import validation_errors

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
V2_SAMPLES = ["walkthrough_camera.json", "vehicle_on_rig.json"]
C4 = np.eye(4)
C4[:3, :3] = Z_TO_Y_UP


def as4(m43):
    out = np.zeros(m43.shape[:-2] + (4, 4))
    out[..., :3, :3] = m43[..., :3, :]
    out[..., 3, :3] = m43[..., 3, :]
    out[..., 3, 3] = 1.0
    return out


def expected_worlds(scene, frames):
    """3ds Max world matrices (F, 4, 4) of every object (evaluated) and every node whose samples
    fall on the frames (taken from the file itself), and which of them are cameras."""
    ev = maxpath.evaluate(scene, frames=frames)
    out = {n: as4(m.matrices) for n, m in ev.objects.items()}
    cams = {o.name for o in scene.objects if o.camera} | {n.name for n in scene.nodes if n.camera}
    for node in scene.nodes:
        tr = node.transform
        if isinstance(tr, tuple):
            out[node.name] = np.broadcast_to(as4(np.array(tr)), (len(frames), 4, 4))
        elif tr.step == 1 and tr.start == frames[0] and len(tr.matrices) >= len(frames):
            out[node.name] = as4(np.array(tr.matrices[:len(frames)]))
    return out, cams


def usd_world(stage, name, frames):
    prim = next(p for p in stage.Traverse() if p.GetCustomDataByKey("maxpath:sourceName") == name
                and p.IsA(UsdGeom.Xformable) and not p.IsA(UsdGeom.Gprim))
    x = UsdGeom.Xformable(prim)
    return np.array([np.array(x.ComputeLocalToWorldTransform(Usd.TimeCode(float(f)))) for f in frames]), prim


def assert_close(got, want, what):
    scale = 1.0 + np.abs(want[:, 3, :3]).max()
    np.testing.assert_allclose(got[:, :3, :3], want[:, :3, :3], rtol=0, atol=1e-8, err_msg=what)
    np.testing.assert_allclose(got[:, 3, :3], want[:, 3, :3], rtol=0, atol=1e-8 * scale, err_msg=what)


def load_sample(name):
    return maxpath.load_scene(os.path.join(ROOT, "samples", name))


@pytest.mark.parametrize("up", ["z", "y"])
@pytest.mark.parametrize("sample", V2_SAMPLES)
def test_usd_hierarchy_composes_to_the_evaluation(tmp_path, sample, up):
    scene = load_sample(sample)
    out = str(tmp_path / "h.usda")
    bake(scene, out, BakeOptions(outputs=(UsdOptions(up_axis=up),)))
    stage = Usd.Stage.Open(out)
    frames = np.arange(scene.time.start, scene.time.end + 1)
    want, _ = expected_worlds(scene, frames)
    for name, world in want.items():
        got, prim = usd_world(stage, name, frames)
        # output.md: a world-only change, W C (cameras and all)
        w = world @ C4 if up == "y" else world
        assert_close(got, w, f"{name} ({up} up)")
    assert validation_errors(stage) == []
    for obj in scene.objects:  # nested as the parent links say
        _, prim = usd_world(stage, obj.name, frames[:1])
        if obj.parent:
            assert prim.GetParent().GetCustomDataByKey("maxpath:sourceName") == obj.parent


@pytest.mark.parametrize("local_axes", ["convert", "keep"])
@pytest.mark.parametrize("sample", V2_SAMPLES)
def test_three_js_plays_the_hierarchy_as_evaluated(tmp_path, sample, local_axes):
    scene = load_sample(sample)
    out = str(tmp_path / "h.glb")
    bake(scene, out, BakeOptions(outputs=(GltfOptions(local_axes=local_axes),)))
    frames = np.arange(scene.time.start, scene.time.end + 1)
    want, cams = expected_worlds(scene, frames)
    got = three_sample(out, (frames - frames[0]) / scene.time.fps)["objects"]
    mpu = scene.units.meters_per_unit
    for name, world in want.items():
        w = world.copy()
        w[:, 3, :3] *= mpu
        w = w @ C4 if (name in cams or local_axes == "keep") else np.swapaxes(C4, 0, 1) @ w @ C4
        g = np.array(got[name]).reshape(-1, 4, 4)  # three's column-major elements = row-vector rows
        np.testing.assert_allclose(g[:, :3, :3], w[:, :3, :3], atol=2e-5, err_msg=name)
        np.testing.assert_allclose(g[:, 3, :3], w[:, 3, :3], atol=2e-5 * (1 + np.abs(w[:, 3]).max()),
                                   err_msg=name)


def view_and_up(rows):
    """A camera's view direction (local -Z) and up (local +Y) in world space."""
    z, y = rows[..., 2, :3], rows[..., 1, :3]
    return -z / np.linalg.norm(z, axis=-1, keepdims=True), y / np.linalg.norm(y, axis=-1, keepdims=True)


@pytest.mark.parametrize("fmt", ["usda-z", "usda-y", "glb"])
def test_a_camera_looks_where_it_looks_in_3ds_max(tmp_path, fmt):
    scene = load_sample("walkthrough_camera.json")
    frames = np.arange(0, 301, 10.0)
    m = maxpath.evaluate(scene, frames=frames).objects["WalkCam"]
    view, up = view_and_up(m.rotations)
    # in 3ds Max: the camera looks along the path, level, with world Z up at the start
    assert abs(view[0, 2]) < 1e-9 and up[0, 2] > 0.999
    if fmt == "glb":
        out = str(tmp_path / "w.glb")
        bake(scene, out)
        g = np.array(three_sample(out, frames / scene.time.fps)["objects"]["WalkCam"]).reshape(-1, 4, 4)
    else:
        out = str(tmp_path / "w.usda")
        bake(scene, out, BakeOptions(outputs=(UsdOptions(up_axis=fmt[-1]),)))
        g, _ = usd_world(Usd.Stage.Open(out), "WalkCam", frames)
    gv, gu = view_and_up(g)
    c = Z_TO_Y_UP if fmt != "usda-z" else np.eye(3)
    np.testing.assert_allclose(gv, view @ c, atol=1e-5)
    np.testing.assert_allclose(gu, up @ c, atol=1e-5)


def test_usd_cameras_through_gf_camera(tmp_path):
    scene = load_sample("walkthrough_camera.json")
    out = str(tmp_path / "w.usda")
    bake(scene, out)
    stage = Usd.Stage.Open(out)
    _, prim = usd_world(stage, "WalkCam", [0])
    cam = UsdGeom.Camera(prim)
    assert prim.GetTypeName() == "Camera"
    assert len(cam.GetFocalLengthAttr().GetTimeSamples()) == 301  # the fov is animated
    for frame, fov in ((0, 65.0), (75, 55.0), (150, 45.0)):
        gf = cam.GetCamera(Usd.TimeCode(frame))
        assert gf.GetFieldOfView(Gf.Camera.FOVHorizontal) == pytest.approx(fov, abs=1e-4)
        v = 2 * math.degrees(math.atan(math.tan(math.radians(fov) / 2) / 1.7777778))
        assert gf.GetFieldOfView(Gf.Camera.FOVVertical) == pytest.approx(v, abs=1e-4)
        assert gf.clippingRange.min == pytest.approx(4) and gf.clippingRange.max == pytest.approx(40000)
    assert cam.GetProjectionAttr().Get() == "perspective"
    # lens values in tenths of a stage unit (UsdGeomCamera): a 36 mm film on an inch stage
    mpu = UsdGeom.GetStageMetersPerUnit(stage)
    assert mpu == pytest.approx(0.0254)
    assert cam.GetHorizontalApertureAttr().Get() == pytest.approx(36 / (100 * mpu))
    focal_mm = cam.GetFocalLengthAttr().Get(Usd.TimeCode(150)) * 100 * mpu
    assert focal_mm == pytest.approx(36 / 2 / math.tan(math.radians(45) / 2), rel=1e-6)
    # a metre stage divides millimetres by 100
    tree = json.loads(Path(os.path.join(ROOT, "samples", "walkthrough_camera.json")).read_text())
    tree["units"] = {"meters_per_unit": 1.0}
    out_m = str(tmp_path / "w_m.usda")
    bake(scene_from_tree(tree), out_m)
    stage_m = Usd.Stage.Open(out_m)
    cam_m = UsdGeom.Camera(usd_world(stage_m, "WalkCam", [0])[1])
    assert cam_m.GetHorizontalApertureAttr().Get() == pytest.approx(0.36)
    fov = cam_m.GetCamera(Usd.TimeCode(150)).GetFieldOfView(Gf.Camera.FOVHorizontal)
    assert fov == pytest.approx(45, abs=1e-4)


@pytest.mark.parametrize("fov_type,aspect", [("horizontal", 1.5), ("vertical", 1.5), ("diagonal", 2.0)])
def test_fov_types_as_pxr_and_three_see_them(tmp_path, fov_type, aspect):
    tree = json.loads(Path(os.path.join(ROOT, "samples", "walkthrough_camera.json")).read_text())
    tree["objects"][0]["camera"] = {"fov": 40, "fov_type": fov_type, "aspect": aspect, "film_width_mm": 24}
    scene = scene_from_tree(tree)
    f = math.radians(40)
    h = {"horizontal": f, "vertical": 2 * math.atan(aspect * math.tan(f / 2)),
         "diagonal": 2 * math.atan(aspect * math.tan(f / 2) / math.sqrt(1 + aspect ** 2))}[fov_type]
    v = 2 * math.atan(math.tan(h / 2) / aspect)
    out = str(tmp_path / "c.usda")
    bake(scene, out)
    stage = Usd.Stage.Open(out)
    _, prim = usd_world(stage, "WalkCam", [0])
    gf = UsdGeom.Camera(prim).GetCamera(Usd.TimeCode(0))
    assert gf.GetFieldOfView(Gf.Camera.FOVHorizontal) == pytest.approx(math.degrees(h), abs=1e-4)
    assert gf.GetFieldOfView(Gf.Camera.FOVVertical) == pytest.approx(math.degrees(v), abs=1e-4)
    assert UsdGeom.Camera(prim).GetFocalLengthAttr().GetTimeSamples() == []  # constant: a default
    glb = str(tmp_path / "c.glb")
    report = bake(scene, glb)
    assert not any("field of view" in w for w in report.warnings)
    cam = three_sample(glb, [0.0])["cameras"]["WalkCam"]
    assert cam["fov"] == pytest.approx(math.degrees(v), abs=1e-4)
    assert cam["aspect"] == pytest.approx(aspect) and cam["near"] == pytest.approx(0.01)


def test_gltf_animated_fov_plays_through_the_animation_pointer(tmp_path):
    """A zoom in glTF: KHR_animation_pointer animates the camera's yfov (declared used, not
    required: a client without it shows the camera's own yfov, the first value); the file stays
    validator-clean; the pointer's samples are 3ds Max's vertical fov at every frame."""
    from maxpath.formats.gltf.container import load
    scene = load_sample("walkthrough_camera.json")
    out = str(tmp_path / "w.glb")
    report = bake(scene, out)
    assert not any("field of view" in w.message for w in report.warnings)
    assert_gltf_valid(out)
    doc = load(out).doc
    assert "KHR_animation_pointer" in doc["extensionsUsed"]
    assert "KHR_animation_pointer" not in doc.get("extensionsRequired", [])
    (ch,) = [c for c in doc["animations"][0]["channels"] if c["target"]["path"] == "pointer"]
    assert ch["target"]["extensions"]["KHR_animation_pointer"]["pointer"] == "/cameras/0/perspective/yfov"
    from maxpath.formats.gltf.read import _load_document, _accessor
    gdoc, buffers = _load_document(out)
    sampler = gdoc["animations"][0]["samplers"][ch["sampler"]]
    yfov = _accessor(gdoc, buffers, sampler["output"])[:, 0]
    h = np.radians(np.interp(np.arange(301), [0, 150, 300], [65, 45, 65]))  # the sample's fov keys
    want = 2 * np.arctan(np.tan(h / 2) / 1.7777778)
    np.testing.assert_allclose(yfov, want, atol=1e-6)
    cam = three_sample(out, [0.0])["cameras"]["WalkCam"]
    v = 2 * math.degrees(math.atan(math.tan(math.radians(65) / 2) / 1.7777778))
    assert cam["fov"] == pytest.approx(v, abs=1e-4)
    assert cam["near"] == pytest.approx(4 * 0.0254) and cam["far"] == pytest.approx(40000 * 0.0254)


def _rig_tree(parent_matrix):
    tree = json.loads(Path(os.path.join(ROOT, "samples", "vehicle_on_rig.json")).read_text())
    tree["nodes"] = [{"name": "Base", "transform": [[1, 0, 0], [0, 1, 0], [0, 0, 1], [10, 20, 30]]},
                     {"name": "Arm", "parent": "Base", "transform": parent_matrix}]
    for o in tree["objects"]:
        o["parent"] = "Arm"
    return tree


def test_constant_locals_are_written_once_without_time_samples(tmp_path):
    tree = _rig_tree([[0, 1, 0], [-1, 0, 0], [0, 0, 1], [40, 20, 30]])
    out = str(tmp_path / "c.usda")
    bake(scene_from_tree(tree), out)
    stage = Usd.Stage.Open(out)
    for name in ("Base", "Arm"):
        _, prim = usd_world(stage, name, [0])
        for op in UsdGeom.Xformable(prim).GetOrderedXformOps():
            assert op.GetAttr().GetTimeSamples() == [] and op.GetAttr().Get() is not None, name
    _, arm = usd_world(stage, "Arm", [0])
    got = np.array(UsdGeom.Xformable(arm).GetLocalTransformation(Usd.TimeCode(0)))
    np.testing.assert_allclose(got[3, :3], [30, 0, 0], atol=1e-12)  # relative to Base
    glb = str(tmp_path / "c.glb")
    bake(scene_from_tree(tree), glb)
    from test_gltf_output import read_glb_json
    doc = read_glb_json(glb)
    animated = {doc["nodes"][c["target"]["node"]]["name"] for c in doc["animations"][0]["channels"]}
    assert "Base" not in animated and "Arm" not in animated and "Truck" in animated


def test_a_sheared_local_falls_back_in_each_format(tmp_path):
    # a rotated, non-uniformly scaled parent: the follow-on child's local is sheared
    c, s = math.cos(0.6), math.sin(0.6)
    tree = _rig_tree([[3 * c, 3 * s, 0], [-s, c, 0], [0, 0, 1], [0, 0, 0]])
    scene = scene_from_tree(tree)
    out = str(tmp_path / "s.usda")
    report = bake(scene, out)
    assert any(w.entity == "Truck" and w.code == "sheared-local" for w in report.warnings)
    stage = Usd.Stage.Open(out)
    frames = np.arange(0, 121)
    got, prim = usd_world(stage, "Truck", frames)
    assert [op.GetOpName() for op in UsdGeom.Xformable(prim).GetOrderedXformOps()] == ["xformOp:transform"]
    want, _ = expected_worlds(scene, frames)
    assert_close(got, want["Truck"], "Truck")
    glb = str(tmp_path / "s.glb")
    bake(scene, glb)
    from test_gltf_output import read_glb_json
    doc = read_glb_json(glb)
    truck = next(i for i, n in enumerate(doc["nodes"]) if n["name"] == "Truck")
    assert truck in doc["nodes"][0]["children"]  # moved to the top level
    g = np.array(three_sample(glb, frames / 30.0)["objects"]["Truck"]).reshape(-1, 4, 4)
    w = want["Truck"].copy()
    w[:, 3, :3] *= scene.units.meters_per_unit
    w = C4.T @ w @ C4
    np.testing.assert_allclose(g, w, atol=2e-5 * (1 + np.abs(w).max()))


def test_a_singular_parent_puts_the_object_at_the_top_level(tmp_path):
    tree = _rig_tree({"type": "sampled", "start": 0, "step": 60, "matrices": [
        [[1, 0, 0], [0, 1, 0], [0, 0, 1], [0, 0, 0]], [[0, 0, 0], [0, 0, 0], [0, 0, 0], [5, 5, 5]],
        [[1, 0, 0], [0, 1, 0], [0, 0, 1], [0, 0, 0]]]})
    scene = scene_from_tree(tree)
    for fmt in ("usda", "glb"):
        out = str(tmp_path / f"z.{fmt}")
        report = bake(scene, out)
        assert any(w.entity == "Truck" and w.code == "singular-parent" for w in report.warnings), \
            report.warnings
    stage = Usd.Stage.Open(str(tmp_path / "z.usda"))
    frames = np.arange(0, 121)
    got, prim = usd_world(stage, "Truck", frames)
    assert prim.GetParent().GetName() == "World"
    assert_close(got, expected_worlds(scene, frames)[0]["Truck"], "Truck")


def test_version_1_files_bake_flat_under_world(tmp_path):
    scene = load_sample("quickstart.json")
    out = str(tmp_path / "q.usda")
    bake(scene, out)
    stage = Usd.Stage.Open(out)
    kids = [p.GetName() for p in stage.GetPrimAtPath("/World").GetChildren()]
    assert kids == ["Box001", "Paths"]
    assert stage.GetPrimAtPath("/World").GetMetadata("kind") == "assembly"
    curves = stage.GetPrimAtPath("/World/Paths").GetChildren()[0]
    assert UsdGeom.Imageable(curves).ComputePurpose() == UsdGeom.Tokens.guide


def test_eval_json_prints_world_matrices_of_objects_under_parents():
    from click.testing import CliRunner
    from maxpath.cli import main
    path = os.path.join(ROOT, "samples", "vehicle_on_rig.json")
    r = CliRunner().invoke(main, ["eval", path, "--format", "json", "--frames", "0:120:30"])
    assert r.exit_code == 0, r.output
    doc = json.loads(r.stdout)
    assert list(doc["objects"]) == ["Truck", "Crate"]
    scene = maxpath.load_scene(path)
    want, _ = expected_worlds(scene, np.array([0, 30, 60, 90, 120.0]))
    crate = as4(np.array(doc["objects"]["Crate"]["matrices"]))
    assert_close(crate, want["Crate"], "Crate")
    # Follow off keeps the rig's rotation, scaled by the crate's own scale
    rig = np.array(json.loads(Path(path).read_text())["nodes"][1]["transform"]["matrices"][60])
    np.testing.assert_allclose(crate[2, :3, :3], 1.5 * rig[:3], atol=1e-12)


def test_a_scale_within_noise_of_one_is_one_even_where_another_axis_is_animated():
    from maxpath.steps import _settled
    s = np.array([[1.0, 0.9999999999999999, 2.0], [1.0000000000000002, 1.0, 3.0]])
    np.testing.assert_array_equal(_settled(s), [[1.0, 1.0, 2.0], [1.0, 1.0, 3.0]])
    np.testing.assert_array_equal(_settled(np.array([[1.0, 0.9999999999999999, 1.0]] * 3)), [1.0, 1.0, 1.0])
    assert _settled(np.array([[1.0, 1.001, 1.0], [1.0, 1.0, 1.0]]))[0, 1] == 1.001  # real: kept
