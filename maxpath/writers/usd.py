"""USD output (.usda, .usdc, .usdz) through the Sdf layer API, following output.md.

Time samples are authored with ``Sdf.Layer.SetTimeSample`` inside one ``Sdf.ChangeBlock``:
per-sample ``Usd`` API calls would be several times slower.
"""
from __future__ import annotations

import os
import shutil
import tempfile
from itertools import repeat
from typing import Dict, List

import numpy as np
from pxr import Gf, Sdf, Tf, UsdUtils, Vt

from .. import __version__
from ..atomic import atomic_outputs
from ..errors import OutputError

T = Sdf.ValueTypeNames


def legal_names(names: List[str], reserved=()) -> Dict[str, str]:
    """Source name -> a legal, unique USD prim name (Tf.MakeValidIdentifier, then _1, _2...)."""
    out: Dict[str, str] = {}
    taken = set(reserved)
    for n in names:
        base = Tf.MakeValidIdentifier(n) if n else "_"
        cand, i = base, 0
        while cand in taken:
            i += 1
            cand = f"{base}_{i}"
        taken.add(cand)
        out[n] = cand
    return out


def _author_samples(layer, path, times, values):
    set_sample = layer.SetTimeSample
    for _ in map(set_sample, repeat(path), times, values):
        pass


def _pick(times, keys):
    return times if keys is None else [times[i] for i in keys]


def _rows(values, keys):
    return values if keys is None else np.ascontiguousarray(values[keys])


def _attr(prim, name, vtype, uniform=False):
    return Sdf.AttributeSpec(prim, name, vtype,
                             Sdf.VariabilityUniform if uniform else Sdf.VariabilityVarying)


def build_layer(layer, data, options) -> None:
    """Author the whole stage into ``layer``."""
    frames = data.frames
    times = [float(f) for f in frames]
    root = layer.pseudoRoot
    layer.defaultPrim = "World"
    layer.startTimeCode = times[0]
    layer.endTimeCode = times[-1]
    layer.timeCodesPerSecond = data.fps
    layer.framesPerSecond = data.fps
    src = os.path.basename(data.source_file) if data.source_file else "scene"
    layer.documentation = f"Baked by maxpath {__version__} from {src}"
    layer.customLayerData = {"maxpath": {"version": __version__, "source": src}}
    root.SetInfo("upAxis", data.up_axis)
    root.SetInfo("metersPerUnit", float(data.meters_per_unit))
    with Sdf.ChangeBlock():
        world = Sdf.PrimSpec(root, "World", Sdf.SpecifierDef, "Xform")
        # /World/Paths holds the path shapes (output.md): an object called "Paths" becomes Paths_1
        names = legal_names([o.name for o in data.objects], reserved=["Paths"] if data.paths else [])
        for obj in data.objects:
            prim = Sdf.PrimSpec(world, names[obj.name], Sdf.SpecifierDef, "Xform")
            prim.SetInfo("displayName", obj.name)
            # a nested dictionary: Usd reads it as GetCustomDataByKey("maxpath:sourceName")
            prim.SetInfo("customData", {"maxpath": {"sourceName": obj.name}})
            if options.xform == "matrix":
                a = _attr(prim, "xformOp:transform", T.Matrix4d)
                _author_samples(layer, a.path, times, Vt.Matrix4dArray.FromNumpy(obj.matrices4()))
                order = ["xformOp:transform"]
            else:
                a = _attr(prim, "xformOp:translate", T.Double3)
                keys = obj.pos_keys
                _author_samples(layer, a.path, _pick(times, keys),
                                Vt.Vec3dArray.FromNumpy(_rows(obj.positions, keys)))
                # GfQuatd's memory layout is (x, y, z, w): FromNumpy takes maxpath's order as is
                a = _attr(prim, "xformOp:orient", T.Quatd)
                keys = obj.rot_keys
                _author_samples(layer, a.path, _pick(times, keys),
                                Vt.QuatdArray.FromNumpy(_rows(obj.quaternions, keys)))
                order = ["xformOp:translate", "xformOp:orient"]
                if obj.has_scale:
                    a = _attr(prim, "xformOp:scale", T.Double3)
                    s = Gf.Vec3d(*map(float, obj.scale))
                    # constant: with --reduce only the first and last samples remain
                    st = [times[0], times[-1]] if obj.pos_keys is not None else times
                    _author_samples(layer, a.path, st, repeat(s, len(st)))
                    order.append("xformOp:scale")
            a = _attr(prim, "xformOpOrder", T.TokenArray, uniform=True)
            a.default = Vt.TokenArray(order)
        if data.paths:
            _author_paths(layer, world, "Paths", data, times)


def _author_paths(layer, world, scope_name, data, times):
    scope = Sdf.PrimSpec(world, scope_name, Sdf.SpecifierDef, "Xform")
    names = legal_names([p.name for p in data.paths])
    for path in data.paths:
        prim = Sdf.PrimSpec(scope, names[path.name], Sdf.SpecifierDef, "BasisCurves")
        prim.SetInfo("displayName", path.name)
        prim.SetInfo("customData", {"maxpath": {"sourceName": path.name}})
        _attr(prim, "type", T.Token, uniform=True).default = "cubic"
        _attr(prim, "basis", T.Token, uniform=True).default = "bezier"
        _attr(prim, "wrap", T.Token, uniform=True).default = "periodic" if path.closed else "nonperiodic"
        pts = _bezier_vertices(path.controls, path.closed)  # (T, V, 3)
        _attr(prim, "curveVertexCounts", T.IntArray).default = Vt.IntArray([pts.shape[1]])
        points = _attr(prim, "points", T.Point3fArray)
        extent = _attr(prim, "extent", T.Float3Array)
        if path.animated:
            for t, p in zip(times, pts):
                layer.SetTimeSample(points.path, t, Vt.Vec3fArray.FromNumpy(p.astype(np.float32)))
                layer.SetTimeSample(extent.path, t, _extent(p))
        else:
            points.default = Vt.Vec3fArray.FromNumpy(pts[0].astype(np.float32))
            extent.default = _extent(pts[0])


def _extent(p):
    lo, hi = p.min(axis=0), p.max(axis=0)
    return Vt.Vec3fArray([Gf.Vec3f(*map(float, lo)), Gf.Vec3f(*map(float, hi))])


def _bezier_vertices(controls: np.ndarray, closed: bool) -> np.ndarray:
    """BasisCurves bezier vertices: K0 O0 I1 K1 O1 ... (periodic: ... K_n-1 O_n-1 I_0)."""
    tcount, n = controls.shape[:2]
    body = controls[:, :, :3].reshape(tcount, n * 3, 3)
    if closed:
        return body
    return np.concatenate([body, controls[:, -1:, 3]], axis=1)


def write(data, target: str, fmt: str, options) -> None:
    """Write a .usda/.usdc/.usdz atomically (temporary file beside the target, then rename)."""
    with atomic_outputs(target) as (tmp,):
        if fmt == "usdz":
            workdir = tempfile.mkdtemp(prefix="maxpath-usdz-")
            try:
                inner = os.path.join(workdir, os.path.splitext(os.path.basename(target))[0] + ".usdc")
                _save(data, inner, options, target)
                try:
                    ok = UsdUtils.CreateNewUsdzPackage(inner, tmp)
                except Tf.ErrorException as e:
                    raise OutputError(f"{target}: USD could not write the package: "
                                      f"{_tf_detail(e, tmp, target)}") from None
                if not ok:
                    raise OutputError(f"{target}: could not package the .usdz")
            finally:
                shutil.rmtree(workdir, ignore_errors=True)
        else:
            _save(data, tmp, options, target)


def _save(data, path, options, target):
    """Author and save one layer at ``path`` (a temporary name); errors name ``target``."""
    try:
        layer = Sdf.Layer.CreateNew(path)
        if layer is None:
            raise OutputError(f"{target}: USD cannot create the file")
        build_layer(layer, data, options)
        if not layer.Save():
            raise OutputError(f"{target}: USD could not save the file")
    except Tf.ErrorException as e:
        raise OutputError(f"{target}: USD could not write the file: "
                          f"{_tf_detail(e, path, target)}") from None


def _tf_detail(error, tmp: str, target: str) -> str:
    """The first message of a Tf error, without its C++ location, naming the target."""
    first = str(error).strip().splitlines()[0].split(" : ", 1)[-1].strip().strip("'")
    return first.replace(tmp, os.path.basename(target))


def read_tracks(path: str, frames=None):
    """Read a baked (or any) USD file back as tracks: every Xform that has time-sampled xform
    ops, at its time samples (or at ``frames``, as USD interpolates), in Z up and stage units."""
    from pxr import Usd, UsdGeom

    from ..convert import Z_TO_Y_UP
    from ..errors import MaxpathError
    from ..tracks import Track, TrackSet, split_scale

    stage = Usd.Stage.Open(path) if os.path.exists(path) else None
    if stage is None:
        raise MaxpathError(f"{path}: cannot open as USD")
    up = UsdGeom.GetStageUpAxis(stage)
    tracks = {}
    for prim in stage.Traverse():
        if not prim.IsA(UsdGeom.Xformable) or prim.IsA(UsdGeom.Gprim):
            continue
        ops = UsdGeom.Xformable(prim).GetOrderedXformOps()
        times = sorted({t for op in ops for t in op.GetAttr().GetTimeSamples()})
        if not times:
            continue
        if frames is not None:
            times = [float(f) for f in frames]
        name = prim.GetCustomDataByKey("maxpath:sourceName") or prim.GetName()
        mats = np.array([np.array(UsdGeom.XformCache(Usd.TimeCode(t)).GetLocalToWorldTransform(prim))
                         for t in times])
        rot, _ = split_scale(mats[:, :3, :3])
        pos = mats[:, 3, :3]
        if up == "Y":  # back to 3ds Max's Z up: p C^T, C R C^T
            pos = pos @ Z_TO_Y_UP.T
            rot = Z_TO_Y_UP @ rot @ Z_TO_Y_UP.T
        tracks[name] = Track(np.array(times, dtype=float), pos, rot)
    return TrackSet(path, UsdGeom.GetStageMetersPerUnit(stage), tracks,
                    stage.GetTimeCodesPerSecond())
