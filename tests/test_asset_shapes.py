"""The asset modes on the shapes real studio files have (issue: assets on real files): skinned
meshes and PointInstancer prototypes, Gprims named like the object, odd time-code rates, cameras,
glTF models compressed, quantized, embedded, split in buffers, with their own clips, unnamed
nodes. Every file here is built by the test itself (pxr, pygltflib, gltf-transform)."""
from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from pxr import Gf, Sdf, Usd, UsdGeom, UsdSkel, Vt

import maxpath
from asset_builders import usd_asset
from maxpath.cli import main
from test_asset_modes import QUICK, digest, expected_world

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def run(*args):
    return CliRunner().invoke(main, [str(a) for a in args])


def one_line_error(r, *fragments):
    assert r.exit_code == 2, r.output
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("maxpath: error: "), r.stderr
    for f in fragments:
        assert f in lines[0], lines[0]


def world_of(stage_path, prim_path, codes):
    stage = Usd.Stage.Open(str(stage_path))
    x = UsdGeom.Xformable(stage.GetPrimAtPath(prim_path))
    return np.array([np.array(x.ComputeLocalToWorldTransform(Usd.TimeCode(float(t)))) for t in codes])


# --- USD: what cannot take the motion is refused, naming the prim and why ---------------------------

def skinned_asset(path):
    """/Root/Char (a SkelRoot) with a Skeleton and a Mesh "Box001" bound to it with joint
    influences: skinning places the mesh, whatever its own transform."""
    stage = Usd.Stage.CreateNew(str(path))
    UsdGeom.SetStageUpAxis(stage, "Z")
    UsdGeom.SetStageMetersPerUnit(stage, 0.0254)
    UsdSkel.Root.Define(stage, "/Root")
    skel = UsdSkel.Skeleton.Define(stage, "/Root/Skel")
    skel.GetJointsAttr().Set(Vt.TokenArray(["hip"]))
    skel.GetBindTransformsAttr().Set(Vt.Matrix4dArray([Gf.Matrix4d(1)]))
    skel.GetRestTransformsAttr().Set(Vt.Matrix4dArray([Gf.Matrix4d(1)]))
    mesh = UsdGeom.Mesh.Define(stage, "/Root/Box001")
    mesh.GetPointsAttr().Set(Vt.Vec3fArray([(0, 0, 0), (1, 0, 0), (0, 1, 0)]))
    mesh.GetFaceVertexCountsAttr().Set(Vt.IntArray([3]))
    mesh.GetFaceVertexIndicesAttr().Set(Vt.IntArray([0, 1, 2]))
    binding = UsdSkel.BindingAPI.Apply(mesh.GetPrim())
    binding.CreateSkeletonRel().SetTargets([skel.GetPath()])
    binding.CreateJointIndicesPrimvar(constant=False, elementSize=1).Set(Vt.IntArray([0, 0, 0]))
    binding.CreateJointWeightsPrimvar(constant=False, elementSize=1).Set(Vt.FloatArray([1, 1, 1]))
    stage.GetRootLayer().Save()
    return str(path)


def instancer_asset(path):
    """/Root/Crates, a PointInstancer whose prototype /Root/Crates/Protos/Box001 is instanced
    three times."""
    stage = Usd.Stage.CreateNew(str(path))
    UsdGeom.SetStageUpAxis(stage, "Z")
    UsdGeom.Xform.Define(stage, "/Root")
    inst = UsdGeom.PointInstancer.Define(stage, "/Root/Crates")
    UsdGeom.Xform.Define(stage, "/Root/Crates/Protos")
    proto = UsdGeom.Xform.Define(stage, "/Root/Crates/Protos/Box001")
    UsdGeom.Cube.Define(stage, "/Root/Crates/Protos/Box001/Geom")
    inst.GetPrototypesRel().SetTargets([proto.GetPath()])
    inst.GetProtoIndicesAttr().Set(Vt.IntArray([0, 0, 0]))
    inst.GetPositionsAttr().Set(Vt.Vec3fArray([(0, 0, 0), (10, 0, 0), (20, 0, 0)]))
    stage.GetRootLayer().Save()
    return str(path)


def test_skinned_meshes_and_instancer_prototypes_are_refused_naming_the_prim(tmp_path):
    out = tmp_path / "o.usda"
    skinned = skinned_asset(tmp_path / "skinned.usda")
    one_line_error(run("bake", QUICK, "--over", skinned, "-o", out),
                   "/Root/Box001", "skinned mesh (UsdSkel", "ignores its own transform")
    protos = instancer_asset(tmp_path / "crates.usda")
    one_line_error(run("bake", QUICK, "--over", protos, "-o", out),
                   "/Root/Crates/Protos/Box001", "prototype of the PointInstancer /Root/Crates",
                   "moves every instance")
    assert not out.exists()
    # the dry run says the same
    one_line_error(run("bake", QUICK, "--over", protos, "--dry-run", "-o", out), "PointInstancer")


@pytest.mark.parametrize("tcps", [0.0, -24.0])
def test_a_stage_without_a_positive_time_code_rate_is_refused(tmp_path, tcps):
    asset = usd_asset(str(tmp_path / "a.usda"))
    stage = Usd.Stage.Open(asset)
    stage.SetTimeCodesPerSecond(tcps)
    stage.GetRootLayer().Save()
    before = digest(asset)
    for extra in ((), ("--dry-run",)):
        one_line_error(run("bake", QUICK, "--over", asset, "-o", tmp_path / "o.usda", *extra),
                       "timeCodesPerSecond", "expected a positive number")
    assert not (tmp_path / "o.usda").exists() and digest(asset) == before


# --- USD: Gprims by name -------------------------------------------------------------------------------

def test_a_mesh_named_like_the_object_takes_the_motion(tmp_path):
    """A stage whose objects are bare Gprims (a Cube called Box001 under a transformed Xform):
    the Cube is the candidate and composes to 3ds Max's world."""
    path = str(tmp_path / "gprims.usda")
    stage = Usd.Stage.CreateNew(path)
    UsdGeom.SetStageUpAxis(stage, "Z")
    UsdGeom.SetStageMetersPerUnit(stage, 0.0254)
    rig = UsdGeom.Xform.Define(stage, "/Root")
    rig.AddTranslateOp().Set(Gf.Vec3d(5, 6, 7))
    UsdGeom.Cube.Define(stage, "/Root/Box001").AddTranslateOp().Set(Gf.Vec3d(1, 1, 1))
    stage.GetRootLayer().Save()
    out = tmp_path / "o.usda"
    r = run("bake", QUICK, "--over", path, "-o", out)
    assert r.exit_code == 0, r.output
    frames, want = expected_world(QUICK, "Box001", "Z", 1.0)
    codes = frames * 24.0 / maxpath.load_scene(QUICK).time.fps  # the stage's default 24 codes/s
    np.testing.assert_allclose(world_of(out, "/Root/Box001", codes), want, rtol=1e-9, atol=1e-9 * 300)


def test_an_xform_wins_over_its_own_mesh_of_the_same_name(tmp_path):
    asset = usd_asset(str(tmp_path / "a.usda"))
    stage = Usd.Stage.Open(asset)
    UsdGeom.Mesh.Define(stage, "/Root/Rig/Box001/Box001")  # the node's mesh, named alike
    stage.GetRootLayer().Save()
    r = run("bake", QUICK, "--over", asset, "--dry-run", "-o", tmp_path / "o.usda")
    assert r.exit_code == 0, r.output
    assert "Box001 -> /Root/Rig/Box001 (by name)" in r.stdout


# --- USD: time codes ---------------------------------------------------------------------------------

def test_start_at_puts_the_first_sample_on_the_code_asked_for(tmp_path):
    """A 24 codes-per-second stage under a 30 fps scene: the same seconds (frame f at code
    0.8 f); --start-at 1001 puts the first sample at code 1001 (not 800.8), the next ones 0.8
    apart; --fps 24 too writes whole codes from 1001."""
    asset = usd_asset(str(tmp_path / "a.usda"), fps=24)
    fps = maxpath.load_scene(QUICK).time.fps
    assert fps == 30

    def codes(*extra):
        out = tmp_path / f"o{len(extra)}.usda"
        r = run("bake", QUICK, "--over", asset, "-o", out, *extra)
        assert r.exit_code == 0, r.output
        stage = Usd.Stage.Open(str(out))
        attr = stage.GetPrimAtPath("/Root/Rig/Box001").GetAttribute("xformOp:translate:maxpath")
        return attr.GetTimeSamples()
    plain = codes()
    assert plain[0] == 0 and plain[1] == pytest.approx(0.8)
    started = codes("--start-at", "1001")
    assert started[0] == 1001 and started[1] == pytest.approx(1001.8)
    assert len(started) == len(plain)
    retimed = codes("--start-at", "1001", "--fps", "24")
    assert retimed[:3] == [1001, 1002, 1003]


# --- dry runs fail exactly when the bake would, and list what the layer sets ----------------------

def test_the_dry_run_lists_every_attribute_the_layer_sets(tmp_path):
    asset = usd_asset(str(tmp_path / "asset.usda"), names=(), camera="WalkCam")
    walk = os.path.join(ROOT, "samples", "walkthrough_camera.json")
    r = run("bake", walk, "--over", asset, "--dry-run", "-o", tmp_path / "d.usda")
    assert r.exit_code == 0, r.output
    line = next(x for x in r.stdout.splitlines() if x.strip().startswith("/Root/WalkCam:"))
    for attr in ("xformOpOrder", "xformOp:translate:maxpath", "xformOp:orient:maxpath", "focalLength",
                 "verticalAperture", "clippingRange"):
        assert attr in line, line
    assert not (tmp_path / "d.usda").exists()


def test_the_dry_run_fails_where_the_bake_fails(tmp_path):
    """A parent scaled to zero in the asset: the motion cannot be written relative to it; the
    dry run says so too, with the same line, and writes nothing."""
    asset = usd_asset(str(tmp_path / "a.usda"))
    stage = Usd.Stage.Open(asset)
    UsdGeom.Xformable(stage.GetPrimAtPath("/Root")).AddScaleOp().Set(Gf.Vec3f(0, 1, 1))
    stage.GetRootLayer().Save()
    bake = run("bake", QUICK, "--over", asset, "-o", tmp_path / "o.usda")
    dry = run("bake", QUICK, "--over", asset, "--dry-run", "-o", tmp_path / "o.usda")
    one_line_error(bake, "singular")
    assert dry.exit_code == 2 and dry.stderr == bake.stderr
    assert not (tmp_path / "o.usda").exists()


def test_the_output_never_replaces_a_file_the_asset_uses(tmp_path):
    """-o naming the asset, its sublayer, a referenced layer or a texture is refused before
    anything is written, naming the asset."""
    sub = tmp_path / "anim.usda"
    ref = tmp_path / "crate.usda"
    tex = tmp_path / "wood.png"
    tex.write_bytes(b"\x89PNG\r\n\x1a\n")
    anim = Usd.Stage.CreateNew(str(sub))
    anim.GetRootLayer().Save()
    crate = Usd.Stage.CreateNew(str(ref))
    UsdGeom.Xform.Define(crate, "/Crate")
    crate.SetDefaultPrim(crate.GetPrimAtPath("/Crate"))
    crate.GetRootLayer().Save()
    asset = usd_asset(str(tmp_path / "shot.usda"))
    stage = Usd.Stage.Open(asset)
    stage.GetRootLayer().subLayerPaths.append("anim.usda")
    stage.DefinePrim("/Root/Crate").GetReferences().AddReference("crate.usda")
    shader = stage.DefinePrim("/Root/Looks/Wood", "Shader")
    shader.CreateAttribute("inputs:file", Sdf.ValueTypeNames.Asset).Set(Sdf.AssetPath("wood.png"))
    stage.GetRootLayer().Save()
    for victim, name in ((asset, "the asset"), (sub, "a file the asset"), (ref, "a file the asset"),
                         (tex, "a file the asset")):
        before = digest(str(victim))
        r = run("bake", QUICK, "--over", asset, "-o", victim, "--format", "usda")
        one_line_error(r, "refusing to overwrite", name, "shot.usda")
        assert digest(str(victim)) == before


def test_batch_converts_again_when_a_layer_the_asset_uses_changes(tmp_path):
    """Up to date means the asset's whole dependency set: a changed sublayer (or referenced
    layer) of the asset converts the scene again; an untouched set does not."""
    shots, assets = tmp_path / "shots", tmp_path / "assets"
    shots.mkdir()
    assets.mkdir()
    (shots / "shot010.json").write_text(Path(QUICK).read_text())
    asset = usd_asset(str(assets / "shot010.usda"))
    sub = assets / "lighting.usda"
    light = Usd.Stage.CreateNew(str(sub))
    light.DefinePrim("/Lights")
    light.GetRootLayer().Save()
    stage = Usd.Stage.Open(asset)
    stage.GetRootLayer().subLayerPaths.append("lighting.usda")
    stage.GetRootLayer().Save()
    args = ("batch", shots, "-o", tmp_path / "layers", "--format", "usda",
            "--over", str(assets) + "/{stem}.usda")
    assert run(*args).exit_code == 0
    assert "0 converted, 1 skipped" in run(*args).stderr
    light.DefinePrim("/Lights/Key")
    light.GetRootLayer().Save()
    assert "1 converted, 0 skipped" in run(*args).stderr


# --- diff verifies asset outputs: in time, only what the scene bakes --------------------------------

def test_diff_compares_an_over_layer_in_time_and_only_on_the_baked_prims(tmp_path):
    """An over layer on a 24 codes-per-second stage (with --start-at 1001): diff against the
    scene says "same", comparing only the prim maxpath wrote (not the asset's other prims)."""
    asset = usd_asset(str(tmp_path / "a.usda"), fps=24, names=("Box001", "Crate"), animated_parent=True)
    out = tmp_path / "o.usda"
    assert run("bake", QUICK, "--over", asset, "-o", out, "--start-at", "1001").exit_code == 0
    r = run("diff", QUICK, out)
    assert r.exit_code == 0, r.output
    assert "Crate" not in r.output and "Box001" in r.output
    # a perturbed layer is DIFFERENT
    layer = Sdf.Layer.FindOrOpen(str(out))
    attr = layer.GetAttributeAtPath("/Root/Rig/Box001.xformOp:translate:maxpath")
    t = layer.ListTimeSamplesForPath(attr.path)[10]
    v = layer.QueryTimeSample(attr.path, t)
    layer.SetTimeSample(attr.path, t, Gf.Vec3d(v[0] + 1, v[1], v[2]))
    layer.Save()
    assert run("diff", QUICK, out).exit_code == 1


@pytest.mark.parametrize("ext", ["usda", "glb"])
def test_diff_compares_a_retimed_bake_in_time(tmp_path, ext):
    """A bake at --fps 60 of a 30 fps scene is the same motion (frames in time, not numbers);
    the rates are said."""
    out = tmp_path / f"r.{ext}"
    assert run("bake", QUICK, "-o", out, "--fps", "60").exit_code == 0
    r = run("diff", QUICK, out)
    assert r.exit_code == 0, r.output
    plain = tmp_path / f"p.{ext}"
    assert run("bake", QUICK, "-o", plain, "--start-at", "101").exit_code == 0
    r = run("diff", plain, out)
    assert r.exit_code == 0, r.output


# --- glTF: which clip plays ------------------------------------------------------------------------

def _gltf_doc(path):
    from maxpath.formats.gltf.container import load
    return load(str(path)).doc


def test_the_motion_joins_the_first_clip_or_the_one_asked_for(tmp_path):
    """Blender's importer and most viewers play a model's first clip: the motion joins it by
    default (the model's own channels kept beside it); --animation NAME joins that clip, and a
    name the model does not have makes a new clip placed first. Every clip of the model stays."""
    from asset_builders import gltf_model
    model = gltf_model(tmp_path / "m.glb", animate_target=False)
    doc = _gltf_doc(model)
    doc_second = dict(doc)
    # a second clip of the model, to be asked for by name
    out = tmp_path / "first.glb"
    assert run("bake", QUICK, "--onto", model, "-o", out).exit_code == 0
    anims = _gltf_doc(out)["animations"]
    assert [a["name"] for a in anims] == ["exporter_take"]
    assert "maxpath" in anims[0]["extras"] and len(anims[0]["channels"]) == 3  # Spinner + Box001 x2
    new = tmp_path / "new.glb"
    assert run("bake", QUICK, "--onto", model, "-o", new, "--animation", "Drive").exit_code == 0
    anims = _gltf_doc(new)["animations"]
    assert [a["name"] for a in anims] == ["Drive", "exporter_take"]
    assert len(anims[1]["channels"]) == 1  # the model's own clip as it was
    named = tmp_path / "named.glb"
    assert run("bake", QUICK, "--onto", model, "-o", named, "--animation", "exporter_take").exit_code == 0
    assert [a["name"] for a in _gltf_doc(named)["animations"]] == ["exporter_take"]
    assert doc_second  # (the model itself is untouched: read again)
    assert _gltf_doc(model)["animations"][0]["channels"] == doc["animations"][0]["channels"]
    # diff reads the clip maxpath wrote into, whichever it is
    for f in (out, new, named):
        assert run("diff", QUICK, f).exit_code == 0, f


# --- glTF: models as pipelines make them ------------------------------------------------------------

def _issues(report):
    """A validator report as (errors, warnings, the set of info codes)."""
    codes = {m.split()[1] for m in report["messages"] if m.startswith("2 ")}
    return report["errors"], report["warnings"], codes


def _same_validity(model, out):
    from clients import validate_gltf
    rin, rout = validate_gltf(model, out)
    assert _issues(rout) == _issues(rin), (rin["messages"], rout["messages"])


def _three_world(out, name="Box001"):
    from clients import three_sample
    frames, want = expected_world(QUICK, name, "Y", 0.0254, gltf=True)
    times = ((frames - frames[0]) / 30.0).astype(np.float32).astype(float)
    got = np.array(three_sample(str(out), times[::20])["objects"][name]).reshape(-1, 4, 4)
    np.testing.assert_allclose(got[:, 3, :3], want[::20, 3, :3], atol=2e-6 * (1 + np.abs(want[:, 3]).max()))


def test_a_quantized_model_keeps_its_mesh_size_or_is_refused(tmp_path):
    """gltf-transform quantize: an animated node's mesh moves to a child carrying the
    dequantization, so the motion lands on the node and the mesh keeps its size; a still leaf node
    carries the dequantization in its own matrix, which the motion would replace: refused."""
    from asset_builders import gltf_model
    from clients import gltf_transform
    model = gltf_transform(gltf_model(tmp_path / "m.glb"), tmp_path / "q.glb", "quantize")
    out = tmp_path / "o.glb"
    r = run("bake", QUICK, "--onto", model, "-o", out)
    assert r.exit_code == 0, r.output
    doc_in, doc_out = _gltf_doc(model), _gltf_doc(out)
    box = next(n for n in doc_in["nodes"] if n.get("name") == "Box001")
    (child,) = box["children"]
    assert doc_out["nodes"][child] == doc_in["nodes"][child]  # the dequantization, as it was
    _same_validity(model, out)
    _three_world(out)
    still = gltf_transform(gltf_model(tmp_path / "s.glb", animate_target=False), tmp_path / "sq.glb",
                           "quantize")
    one_line_error(run("bake", QUICK, "--onto", still, "-o", tmp_path / "x.glb"),
                   "Box001", "quantized mesh (KHR_mesh_quantization)", "dequantize")
    assert not (tmp_path / "x.glb").exists()


@pytest.mark.parametrize("ext", ["glb", "gltf"])
def test_a_draco_model_stays_exactly_as_valid(tmp_path, ext):
    """Draco-compressed accessors have no bufferView: maxpath writes no byteOffset on them, and
    the validator reports exactly what it reports of the model."""
    from asset_builders import gltf_model
    from clients import gltf_transform
    model = gltf_transform(gltf_model(tmp_path / "m.glb"), tmp_path / "d.glb", "draco")
    out = tmp_path / f"o.{ext}"
    assert run("bake", QUICK, "--onto", model, "-o", out).exit_code == 0
    _same_validity(model, out)
    doc = _gltf_doc(out)
    for a in doc["accessors"]:
        assert "bufferView" in a or "byteOffset" not in a, a
    assert doc["extensionsRequired"] == _gltf_doc(model)["extensionsRequired"]


def _as_gltf(glb, target, edit=None):
    """A .gltf of a .glb model (buffer as a file beside it), edited by ``edit(doc, blob, folder)``."""
    from maxpath.formats.gltf.container import load
    f = load(str(glb))
    doc, blob = json.loads(json.dumps(f.doc)), f.buffer(0)
    folder = os.path.dirname(str(target))
    doc["buffers"][0]["uri"] = os.path.basename(str(target)) + ".bin"
    if edit is not None:
        blob = edit(doc, blob, folder) or blob
    doc["buffers"][0]["byteLength"] = len(blob)
    if not doc["buffers"][0]["uri"].startswith("data:"):
        with open(os.path.join(folder, doc["buffers"][0]["uri"]), "wb") as fh:
            fh.write(blob)
    with open(str(target), "w") as fh:
        json.dump(doc, fh)
    return str(target)


def test_a_sparse_accessor_without_a_buffer_view_is_kept_valid(tmp_path):
    from asset_builders import gltf_model

    def add_sparse(doc, blob, folder):
        # a morph-style accessor of zeros with one value set, no bufferView of its own
        views = doc["bufferViews"]
        base = len(blob)
        views.append({"buffer": 0, "byteOffset": base, "byteLength": 4})       # one uint32 index (0)
        views.append({"buffer": 0, "byteOffset": base + 4, "byteLength": 12})  # one vec3 of values
        doc["accessors"].append({"componentType": 5126, "count": 8, "type": "VEC3",
                                 "sparse": {"count": 1,
                                            "indices": {"bufferView": len(views) - 2, "componentType": 5125},
                                            "values": {"bufferView": len(views) - 1}}})
        return blob + np.zeros(1, np.uint32).tobytes() + np.array([0, 1, 0], np.float32).tobytes()
    model = _as_gltf(gltf_model(tmp_path / "m.glb"), tmp_path / "sparse.gltf", add_sparse)
    for ext in ("glb", "gltf"):
        out = tmp_path / f"o.{ext}"
        assert run("bake", QUICK, "--onto", model, "-o", out).exit_code == 0
        _same_validity(model, out)
        sparse = [a for a in _gltf_doc(out)["accessors"] if "sparse" in a]
        assert sparse and all("bufferView" not in a and "byteOffset" not in a for a in sparse)


def test_embedded_gltf_buffer_data_uris_are_read(tmp_path):
    """The standard embedded .gltf form: data:application/gltf-buffer;base64,..."""
    import base64
    from asset_builders import gltf_model

    def embed(doc, blob, folder):
        doc["buffers"][0]["uri"] = "data:application/gltf-buffer;base64," + base64.b64encode(blob).decode()
    model = _as_gltf(gltf_model(tmp_path / "m.glb"), tmp_path / "embedded.gltf", embed)
    for ext in ("glb", "gltf"):
        out = tmp_path / f"o.{ext}"
        r = run("bake", QUICK, "--onto", model, "-o", out)
        assert r.exit_code == 0, r.output
        _same_validity(model, out)
        _three_world(out)


def test_several_buffers_and_external_images_in_any_output(tmp_path):
    """A .gltf with two buffer files and an external image: a .glb elsewhere holds every buffer
    in its BIN chunk and embeds the image as a buffer view (no DATA_URI_GLB); a .gltf elsewhere
    keeps them by relative URIs that resolve; both are exactly as valid as the model."""
    from asset_builders import _png_1x1, gltf_model
    src = tmp_path / "model"
    src.mkdir()

    def split(doc, blob, folder):
        # the image as a file, and the animation's accessors' views in a second buffer
        image = doc["images"][0]
        view = doc["bufferViews"][image.pop("bufferView")]
        image.pop("mimeType", None)
        with open(os.path.join(folder, "paint.png"), "wb") as fh:
            fh.write(_png_1x1())
        image["uri"] = "paint.png"
        view["byteLength"] = view["byteLength"]  # (left in buffer 0, unused: as an exporter might)
        times = doc["accessors"][doc["animations"][0]["samplers"][0]["input"]]
        tv = doc["bufferViews"][times["bufferView"]]
        data = blob[tv.get("byteOffset", 0): tv.get("byteOffset", 0) + tv["byteLength"]]
        with open(os.path.join(folder, "anim.bin"), "wb") as fh:
            fh.write(data)
        doc["buffers"].append({"uri": "anim.bin", "byteLength": len(data)})
        doc["bufferViews"].append({"buffer": 1, "byteLength": len(data)})
        times["bufferView"] = len(doc["bufferViews"]) - 1
    model = _as_gltf(gltf_model(tmp_path / "m.glb"), src / "split.gltf", split)
    elsewhere = tmp_path / "out"
    elsewhere.mkdir()
    for ext in ("glb", "gltf"):
        out = elsewhere / f"o.{ext}"
        r = run("bake", QUICK, "--onto", model, "-o", out)
        assert r.exit_code == 0, r.output
        _same_validity(model, out)
        doc = _gltf_doc(out)
        if ext == "glb":
            assert len(doc["buffers"]) == 1 and "uri" not in doc["images"][0]
            assert doc["images"][0]["mimeType"] == "image/png"
        else:
            # the image by a relative URI that resolves; buffers that would climb out of the
            # output's folder embedded (readers refuse to follow them)
            assert doc["images"][0]["uri"] == "../model/paint.png"
            assert all(b["uri"].startswith("data:") for b in doc["buffers"])
            assert run("diff", QUICK, out).exit_code == 0
        _three_world(out)


def test_what_the_model_had_stays_where_it_was(tmp_path):
    """Buffer views keep their offsets, the generator is the model's, images get no names. (The
    slots of a channel maxpath replaces, which nothing uses any more, are reused for its own data:
    the model here has no channel on the node, so every view is the model's.)"""
    from asset_builders import gltf_model
    model = gltf_model(tmp_path / "m.glb", animate_target=False)
    out = tmp_path / "o.glb"
    assert run("bake", QUICK, "--onto", model, "-o", out).exit_code == 0
    din, dout = _gltf_doc(model), _gltf_doc(out)
    n = len(din["bufferViews"])
    assert dout["bufferViews"][:n] == din["bufferViews"]
    assert dout["asset"]["generator"] == din["asset"]["generator"]
    assert dout["images"] == din["images"] and "name" not in dout["images"][0]


def test_the_output_never_replaces_a_file_the_model_uses(tmp_path):
    from asset_builders import gltf_model
    model = _as_gltf(gltf_model(tmp_path / "m.glb"), tmp_path / "ext.gltf")
    side = tmp_path / "ext.gltf.bin"
    before = digest(str(side))
    one_line_error(run("bake", QUICK, "--onto", model, "-o", side, "--format", "glb"),
                   "refusing to overwrite", "a file the asset", "ext.gltf")
    assert digest(str(side)) == before


# --- glTF: nodes by index ------------------------------------------------------------------------------

def test_unnamed_nodes_are_given_by_index(tmp_path):
    """COLLADA2GLTF-style models have no node names: the error says how to give one by index,
    and gltf_node (JSON integer or XML digits) and --map take the index."""
    from asset_builders import gltf_model

    def unname(doc, blob, folder):
        for node in doc["nodes"]:
            node.pop("name", None)
    model = _as_gltf(gltf_model(tmp_path / "m.glb"), tmp_path / "unnamed.gltf", unname)
    out = tmp_path / "o.glb"
    one_line_error(run("bake", QUICK, "--onto", model, "-o", out), "no prim or node matches 'Box001'",
                   "given by index", "gltf_node", '--map {"Box001": ')
    mapping = tmp_path / "map.json"
    mapping.write_text(json.dumps({"Box001": 2}))
    r = run("bake", QUICK, "--onto", model, "-o", out, "--map", mapping)
    assert r.exit_code == 0, r.output
    assert "Box001 -> node 2 (by map)" in run("bake", QUICK, "--onto", model, "-o", out, "--map", mapping,
                                              "--dry-run").stdout
    tree = json.loads(Path(QUICK).read_text())
    tree["maxpath"] = 2
    tree["objects"][0]["gltf_node"] = 2
    scene = tmp_path / "s.json"
    scene.write_text(json.dumps(tree))
    r = run("bake", scene, "--onto", model, "-o", out, "--dry-run")
    assert r.exit_code == 0 and "Box001 -> node 2 (by gltf_node)" in r.stdout
    from xml_render import render
    xml = tmp_path / "s.xml"
    xml.write_text(render(tree))
    r = run("bake", xml, "--onto", model, "-o", out, "--dry-run")
    assert r.exit_code == 0 and "Box001 -> node 2 (by gltf_node)" in r.stdout, r.output


def test_an_orthographic_model_camera_keeps_its_projection_with_a_warning(tmp_path):
    from asset_builders import gltf_model

    def ortho(doc, blob, folder):
        doc["cameras"][0] = {"type": "orthographic", "orthographic": {"xmag": 2, "ymag": 1.5,
                                                                       "znear": 0.1, "zfar": 100}}
    model = _as_gltf(gltf_model(tmp_path / "m.glb", camera="WalkCam"), tmp_path / "ortho.gltf", ortho)
    out = tmp_path / "o.glb"
    walk = os.path.join(ROOT, "samples", "walkthrough_camera.json")
    r = run("bake", walk, "--onto", model, "-o", out)
    assert r.exit_code == 0, r.output
    assert "orthographic: it keeps its own projection" in r.stderr
    assert _gltf_doc(out)["cameras"][0] == {"type": "orthographic", "orthographic": {
        "xmag": 2, "ymag": 1.5, "znear": 0.1, "zfar": 100}}
    _same_validity(model, out)


def test_asset_modes_keep_stderr_to_maxpaths_own_lines(tmp_path):
    """No library chatter: every stderr line of an onto and an over bake is maxpath's own."""
    from asset_builders import gltf_model
    import subprocess
    import sys
    model = gltf_model(tmp_path / "m.glb")
    asset = usd_asset(str(tmp_path / "a.usda"))
    for flag, target, out in (("--onto", model, "o.glb"), ("--over", asset, "o.usda")):
        p = subprocess.run([sys.executable, "-c", "from maxpath.cli import main; main()", "bake", QUICK,
                            flag, str(target), "-o", str(tmp_path / out)],
                           capture_output=True, text=True, check=False)
        assert p.returncode == 0, p.stderr
        for line in p.stderr.strip().splitlines():
            assert line.startswith(("maxpath: ", "wrote ")), line


def test_usd_warnings_about_the_asset_are_one_line_warnings(tmp_path):
    """A sublayer the asset lists but nobody has: USD's multi-line C++ report becomes one of
    maxpath's warnings, naming the layer; the bake still writes the motion."""
    import subprocess
    import sys
    asset = usd_asset(str(tmp_path / "a.usda"))
    stage = Usd.Stage.Open(asset)
    stage.GetRootLayer().subLayerPaths.append("missing_lighting.usda")
    stage.GetRootLayer().Save()
    del stage
    p = subprocess.run([sys.executable, "-c", "from maxpath.cli import main; main()", "bake", QUICK,
                        "--over", asset, "-o", str(tmp_path / "o.usda")],
                       capture_output=True, text=True, check=False)
    assert p.returncode == 0, p.stderr
    lines = p.stderr.strip().splitlines()
    assert all(line.startswith(("maxpath: ", "wrote ")) for line in lines), lines
    assert any("USD:" in line and "missing_lighting.usda" in line for line in lines), lines


def test_a_meshopt_fallback_buffer_without_data_is_kept(tmp_path):
    """EXT_meshopt_compression's fallback buffer has no URI and no data: it stays a buffer of its
    own (a .glb holds the rest in its BIN chunk), nothing tries to read it, diff reads the result."""
    from asset_builders import gltf_model

    def fallback(doc, blob, folder):
        doc["buffers"].append({"byteLength": 64,
                               "extensions": {"EXT_meshopt_compression": {"fallback": True}}})
        doc.setdefault("extensionsUsed", []).append("EXT_meshopt_compression")
    model = _as_gltf(gltf_model(tmp_path / "m.glb"), tmp_path / "meshopt.gltf", fallback)
    for ext in ("glb", "gltf"):
        out = tmp_path / f"o.{ext}"
        r = run("bake", QUICK, "--onto", model, "-o", out)
        assert r.exit_code == 0, r.output
        bufs = _gltf_doc(out)["buffers"]
        assert any("EXT_meshopt_compression" in (b.get("extensions") or {}) and "uri" not in b for b in bufs)
        assert run("diff", QUICK, out).exit_code == 0


def test_an_object_mapped_onto_a_camera_node_reads_back_as_written(tmp_path):
    """A 3ds Max object (not a camera) mapped onto a glTF camera node is written with an
    object's local axes; diff reads it back the same way (the clip records it)."""
    from asset_builders import gltf_model
    model = gltf_model(tmp_path / "m.glb", camera="Cam")
    mapping = tmp_path / "map.json"
    mapping.write_text(json.dumps({"Box001": "Cam"}))
    out = tmp_path / "o.glb"
    assert run("bake", QUICK, "--onto", model, "--map", mapping, "-o", out).exit_code == 0
    assert run("diff", QUICK, out).exit_code == 0


# --- a car and its wheels, both matched, with a prim between them ------------------------------------

CAR = os.path.join(ROOT, "samples", "car_with_wheels.json")


def _car_stage(path, fps=24):
    """/Root/Garage (transformed) / Car / Suspension (transformed, not in the scene) / the wheels,
    and the cockpit camera directly under the car: a car and its wheels both mapped."""
    stage = Usd.Stage.CreateNew(str(path))
    UsdGeom.SetStageUpAxis(stage, "Y")
    UsdGeom.SetStageMetersPerUnit(stage, 0.01)
    stage.SetTimeCodesPerSecond(fps)
    garage = UsdGeom.Xform.Define(stage, "/Root")
    garage.AddTranslateOp().Set(Gf.Vec3d(100, 0, -50))
    garage.AddRotateYOp().Set(35.0)
    UsdGeom.Xform.Define(stage, "/Root/Car").AddTranslateOp().Set(Gf.Vec3d(1, 2, 3))  # replaced
    susp = UsdGeom.Xform.Define(stage, "/Root/Car/Suspension")
    susp.AddTranslateOp().Set(Gf.Vec3d(0, -4, 0))
    susp.AddRotateXOp().Set(3.0)
    for w in ("FL", "FR", "RL", "RR"):
        UsdGeom.Xform.Define(stage, f"/Root/Car/Suspension/Car_Wheel_{w}")
    UsdGeom.Camera.Define(stage, "/Root/Car/Car_CockpitCam")
    stage.GetRootLayer().Save()
    return str(path)


def test_a_matched_child_of_a_matched_parent_composes_to_maxpaths_world_usd(tmp_path):
    """Every matched prim's local is taken against its parent as the result composes: the car's
    world is maxpath's, the suspension between keeps the asset's own local, the wheels land on
    maxpath's world (1e-9 relative)."""
    asset = _car_stage(tmp_path / "car.usda")
    out = tmp_path / "o.usda"
    r = run("bake", CAR, "--over", asset, "-o", out)
    assert r.exit_code == 0, r.output
    fps = maxpath.load_scene(CAR).time.fps
    for name, prim in (("Car", "/Root/Car"), ("Car.Wheel_FL", "/Root/Car/Suspension/Car_Wheel_FL"),
                       ("Car.Wheel_RR", "/Root/Car/Suspension/Car_Wheel_RR"),
                       ("Car.CockpitCam", "/Root/Car/Car_CockpitCam")):
        scene = maxpath.load_scene(CAR)
        m = maxpath.evaluate(scene).motion(name)
        w = np.zeros((len(m.frames), 4, 4))
        w[:, :3, :3], w[:, 3, :3], w[:, 3, 3] = m.matrices[:, :3], m.matrices[:, 3] * 2.54, 1.0
        c = np.eye(4)
        c[:3, :3] = [[1, 0, 0], [0, 0, -1], [0, 1, 0]]  # Z up to Y up, a world-only change
        want = w @ c
        got = world_of(out, prim, m.frames * 24.0 / fps)
        np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-9 * (1 + np.abs(want).max()), err_msg=name)
    assert run("diff", CAR, out).exit_code == 0


def test_a_matched_child_of_a_matched_parent_composes_to_maxpaths_world_gltf(tmp_path):
    """The same in glTF: the car node animated, a static node between, the wheels under it; every
    matched node's world in three.js is maxpath's."""
    import pygltflib
    from clients import three_sample
    nodes = [pygltflib.Node(name="Garage", translation=[1, 0, -0.5], rotation=[0, 0.3007058, 0, 0.953717],
                            children=[1]),
             pygltflib.Node(name="Car", children=[2, 7]),
             pygltflib.Node(name="Suspension", translation=[0, -0.04, 0], children=[3, 4, 5, 6])]
    nodes += [pygltflib.Node(name=f"Car.Wheel_{w}") for w in ("FL", "FR", "RL", "RR")]
    nodes.append(pygltflib.Node(name="Car.CockpitCam", camera=0))
    model = pygltflib.GLTF2(asset=pygltflib.Asset(version="2.0"), scene=0,
                            scenes=[pygltflib.Scene(nodes=[0])], nodes=nodes,
                            cameras=[pygltflib.Camera(type="perspective", perspective=pygltflib.Perspective(
                                yfov=0.8, aspectRatio=1.5, znear=0.05, zfar=500.0))])
    path = str(tmp_path / "car.gltf")
    model.save_json(path)
    out = tmp_path / "o.glb"
    r = run("bake", CAR, "--onto", path, "-o", out)
    assert r.exit_code == 0, r.output
    scene = maxpath.load_scene(CAR)
    ev = maxpath.evaluate(scene)
    times = ((ev.frames - ev.frames[0]) / scene.time.fps)[::40]
    got = three_sample(str(out), times)["objects"]
    c = np.eye(4)
    c[:3, :3] = [[1, 0, 0], [0, 0, -1], [0, 1, 0]]
    for name in ("Car", "Car.Wheel_FL", "Car.Wheel_RR"):
        m = ev.motion(name)
        w = np.zeros((len(m.frames), 4, 4))
        w[:, :3, :3], w[:, 3, :3], w[:, 3, 3] = m.matrices[:, :3], m.matrices[:, 3] * 0.0254, 1.0
        want = (c.T @ w @ c)[::40]  # glTF: the world change and the local axes
        g = np.array(got[name]).reshape(-1, 4, 4)
        np.testing.assert_allclose(g[:, 3, :3], want[:, 3, :3], atol=2e-6 * (1 + np.abs(want[:, 3]).max()),
                                   err_msg=name)
        # three.js composes four float32 levels here (garage, car, suspension, wheel)
        np.testing.assert_allclose(g[:, :3, :3], want[:, :3, :3], atol=1e-5, err_msg=name)
    assert run("diff", CAR, out).exit_code == 0
