"""glTF 2.0 output (.gltf, .glb): a small writer of our own on numpy and json.

Why not a library: the file is a handful of accessors and one animation; writing it directly
keeps the buffers exactly as computed (float32, aligned, with min/max), costs no dependency and
is fast. The Khronos validator and three.js check it in the test suite.
"""
from __future__ import annotations

import base64
import json
import os
import struct
from typing import List

import numpy as np

from .. import __version__
from ..atomic import atomic_outputs
from ..pipeline import BakeData, sample_path
from ..errors import OutputError

FLOAT = 5126
UNSIGNED_SHORT = 5123
ARRAY_BUFFER = 34962
ELEMENT_ARRAY_BUFFER = 34963
LINES, LINE_STRIP = 1, 3


class _Builder:
    """Accumulates buffer views and accessors in one binary buffer."""

    def __init__(self):
        self.chunks: List[bytes] = []
        self.size = 0
        self.views: List[dict] = []
        self.accessors: List[dict] = []

    def add(self, array: np.ndarray, gl_type: str, component=FLOAT, target=None, minmax=False) -> int:
        data = np.ascontiguousarray(array).tobytes()
        pad = (-self.size) % 4
        if pad:
            self.chunks.append(b"\0" * pad)
            self.size += pad
        view = {"buffer": 0, "byteOffset": self.size, "byteLength": len(data)}
        if target is not None:
            view["target"] = target
        self.chunks.append(data)
        self.size += len(data)
        self.views.append(view)
        count = array.shape[0]
        acc = {"bufferView": len(self.views) - 1, "componentType": component, "count": count,
               "type": gl_type}
        if minmax:
            flat = array.reshape(count, -1)
            acc["min"] = [float(v) for v in flat.min(axis=0)]
            acc["max"] = [float(v) for v in flat.max(axis=0)]
        self.accessors.append(acc)
        return len(self.accessors) - 1

    def blob(self) -> bytes:
        out = b"".join(self.chunks)
        return out + b"\0" * ((-len(out)) % 4)


def _marker_mesh(b: _Builder, size: float) -> dict:
    """An axis tripod: 3ds Max's local X, Y, Z (red, green, blue) in glTF's converted basis."""
    axes = np.array([[1, 0, 0], [0, 0, -1], [0, 1, 0]], dtype=np.float32) * size  # C applied
    pos = np.zeros((6, 3), dtype=np.float32)
    pos[1::2] = axes
    col = np.repeat(np.eye(3, dtype=np.float32), 2, axis=0)
    col = np.concatenate([col, np.ones((6, 1), dtype=np.float32)], axis=1)
    pa = b.add(pos, "VEC3", target=ARRAY_BUFFER, minmax=True)
    ca = b.add(col, "VEC4", target=ARRAY_BUFFER)
    return {"name": "maxpath_axes", "primitives": [{"attributes": {"POSITION": pa, "COLOR_0": ca},
                                                    "mode": LINES, "material": 0}]}


def build(data: BakeData, options, bin_uri=None):
    """(gltf JSON dict, binary buffer) for ``data``."""
    b = _Builder()
    times = ((data.frames - data.frames[0]) / data.fps).astype(np.float32)
    if len(times) > 1 and not np.all(np.diff(times) > 0):
        raise OutputError("glTF: sample times collapse in float32 (too many samples per second "
                          "over too long a range); bake fewer substeps or a shorter range")
    nodes = [{"name": "World", "children": []}]
    meshes, samplers, channels = [], [], []
    time_acc = b.add(times, "SCALAR", minmax=True)
    reduced_times = {}

    def times_for(keys):
        """The input accessor of a channel: all samples, or the ones --reduce kept."""
        if keys is None or len(keys) == len(times):
            return time_acc
        key = keys.tobytes()
        if key not in reduced_times:
            reduced_times[key] = b.add(times[keys], "SCALAR", minmax=True)
        return reduced_times[key]
    marker = None
    if options.markers:
        ext = _extent_of(data)
        meshes.append(_marker_mesh(b, max(ext * 0.05, 1e-3)))
        marker = 0
    for obj in data.objects:
        q = (obj.quaternions / np.linalg.norm(obj.quaternions, axis=1, keepdims=True)).astype(np.float32)
        node = {"name": obj.name,
                "translation": [float(v) for v in obj.positions[0]],
                "rotation": [float(v) for v in q[0]]}
        if obj.has_scale:
            node["scale"] = [float(v) for v in obj.scale]
        if marker is not None:
            node["mesh"] = marker
        nodes.append(node)
        idx = len(nodes) - 1
        nodes[0]["children"].append(idx)
        pk, rk = obj.pos_keys, obj.rot_keys
        pos = obj.positions if pk is None else obj.positions[pk]
        tracks = [("translation", times_for(pk), b.add(pos.astype(np.float32), "VEC3")),
                  ("rotation", times_for(rk), b.add(q if rk is None else q[rk], "VEC4"))]
        if obj.has_scale:
            sk = None if pk is None else np.array([0, len(times) - 1])
            count = len(times) if sk is None else 2
            tracks.append(("scale", times_for(sk), b.add(np.repeat(
                obj.scale[None].astype(np.float32), count, axis=0), "VEC3")))
        for prop, inp, acc in tracks:
            samplers.append({"input": inp, "output": acc, "interpolation": "LINEAR"})
            channels.append({"sampler": len(samplers) - 1, "target": {"node": idx, "path": prop}})
    for path in data.paths:
        pts = sample_path(path).astype(np.float32)
        pa = b.add(pts, "VEC3", target=ARRAY_BUFFER, minmax=True)
        meshes.append({"name": path.name, "primitives": [{"attributes": {"POSITION": pa},
                                                          "mode": LINE_STRIP, "material": 0}]})
        nodes.append({"name": path.name, "mesh": len(meshes) - 1})
        nodes[0]["children"].append(len(nodes) - 1)
    blob = b.blob()
    src = os.path.basename(data.source_file) if data.source_file else "scene"
    doc = {
        "asset": {"version": "2.0", "generator": f"maxpath {__version__}",
                  "extras": {"maxpath": {"source": src}}},
        "scene": 0,
        "scenes": [{"name": "maxpath", "nodes": [0]}],
        "nodes": nodes,
        "animations": [{"name": "maxpath", "samplers": samplers, "channels": channels,
                        "extras": {"maxpath": {"fps": data.fps, "first_frame": float(data.frames[0])}}}],
        "accessors": b.accessors,
        "bufferViews": b.views,
        "buffers": [{"byteLength": len(blob)}],
    }
    if meshes:
        doc["meshes"] = meshes
        doc["materials"] = [{"name": "maxpath_unlit", "pbrMetallicRoughness": {
            "baseColorFactor": [1, 1, 1, 1], "metallicFactor": 0.0},
            "extensions": {"KHR_materials_unlit": {}}}]
        doc["extensionsUsed"] = ["KHR_materials_unlit"]
    if not channels:
        del doc["animations"]
    if bin_uri is not None:
        doc["buffers"][0]["uri"] = bin_uri
    return doc, blob


def _extent_of(data: BakeData) -> float:
    pts = [o.positions for o in data.objects] + [p.controls[0].reshape(-1, 3) for p in data.paths]
    allp = np.concatenate(pts)
    return float(np.linalg.norm(allp.max(axis=0) - allp.min(axis=0)))


def glb_bytes(doc: dict, blob: bytes) -> bytes:
    js = json.dumps(doc, separators=(",", ":")).encode()
    js += b" " * ((-len(js)) % 4)
    total = 12 + 8 + len(js) + (8 + len(blob) if blob else 0)
    out = [struct.pack("<III", 0x46546C67, 2, total), struct.pack("<II", len(js), 0x4E4F534A), js]
    if blob:
        out += [struct.pack("<II", len(blob), 0x004E4942), blob]
    return b"".join(out)


def write(data: BakeData, target: str, fmt: str, options) -> None:
    if fmt == "glb":
        doc, blob = build(data, options)
        with atomic_outputs(target) as (tmp,):
            _write_file(tmp, glb_bytes(doc, blob), target)
        return
    if options.embed:
        doc, blob = build(data, options)
        doc["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64.b64encode(blob).decode()
        with atomic_outputs(target) as (tmp,):
            _write_file(tmp, json.dumps(doc, indent=1).encode(), target)
        return
    bin_target = os.path.splitext(target)[0] + ".bin"
    doc, blob = build(data, options, bin_uri=os.path.basename(bin_target))
    with atomic_outputs(bin_target, target) as (tmp_bin, tmp):
        _write_file(tmp_bin, blob, bin_target)
        _write_file(tmp, json.dumps(doc, indent=1).encode(), target)


def _write_file(path: str, data: bytes, target: str) -> None:
    try:
        with open(path, "wb") as fh:
            fh.write(data)
    except OSError as e:
        raise OutputError(f"{target}: cannot write: {e.strerror}") from None


# --- reading back -------------------------------------------------------------------------------

def _load_document(path: str):
    data = open(path, "rb").read()
    if data[:4] == b"glTF":
        (jlen,) = struct.unpack("<I", data[12:16])
        doc = json.loads(data[20:20 + jlen])
        rest = data[20 + jlen:]
        blob = rest[8:8 + struct.unpack("<I", rest[:4])[0]] if len(rest) >= 8 else b""
        return doc, [blob]
    doc = json.loads(data)
    buffers = []
    for b in doc.get("buffers", []):
        uri = b.get("uri", "")
        if uri.startswith("data:"):
            buffers.append(base64.b64decode(uri.split(",", 1)[1]))
        else:
            with open(os.path.join(os.path.dirname(path), uri), "rb") as fh:
                buffers.append(fh.read())
    return doc, buffers


_COUNT = {"SCALAR": 1, "VEC3": 3, "VEC4": 4}


def _accessor(doc, buffers, i):
    acc = doc["accessors"][i]
    view = doc["bufferViews"][acc["bufferView"]]
    n = _COUNT[acc["type"]]
    arr = np.frombuffer(buffers[view["buffer"]], np.float32, acc["count"] * n,
                        view.get("byteOffset", 0) + acc.get("byteOffset", 0))
    return arr.reshape(acc["count"], n).astype(np.float64)


def read_tracks(path: str, frames=None):
    """Read a glTF's animated nodes back as tracks in 3ds Max's axes (Z up), in meters.

    Frames come from ``extras.maxpath`` (fps, first_frame) when present, else 30 fps from 0.
    Nodes are taken as children of an identity root, as maxpath writes them.
    """
    from ..convert import Z_TO_Y_UP, quaternions_to_rows
    from ..errors import MaxpathError
    from ..tracks import Track, TrackSet

    try:
        doc, buffers = _load_document(path)
    except (OSError, ValueError, KeyError, struct.error) as e:
        raise MaxpathError(f"{path}: cannot read as glTF: {e}") from None
    anims = doc.get("animations", [])
    anim = next((a for a in anims if a.get("name") == "maxpath"), anims[0] if anims else None)
    tracks = {}
    if anim is None:
        return TrackSet(path, 1.0, tracks, None)
    meta = anim.get("extras", {}).get("maxpath", {})
    fps, first = float(meta.get("fps", 30.0)), float(meta.get("first_frame", 0.0))
    per_node = {}
    for ch in anim["channels"]:
        s = anim["samplers"][ch["sampler"]]
        t = _accessor(doc, buffers, s["input"])[:, 0]
        v = _accessor(doc, buffers, s["output"])
        per_node.setdefault(ch["target"]["node"], {})[ch["target"]["path"]] = (t, v)
    c = Z_TO_Y_UP
    for node_index, chans in per_node.items():
        node = doc["nodes"][node_index]
        if frames is None:
            t = np.array(sorted({float(x) for t, _ in chans.values() for x in t}))
        else:  # sample between keys as a player does (LINEAR: lerp, slerp)
            t = ((np.asarray(frames, dtype=np.float64) - first) / fps).astype(np.float32).astype(np.float64)

        def sample(key, default):
            if key not in chans:
                return np.broadcast_to(np.array(node.get(key, default), float), (len(t), len(default)))
            kt, kv = chans[key]
            if key == "rotation":
                return _slerp_at(kt, kv, t)
            return np.stack([np.interp(t, kt, kv[:, i]) for i in range(kv.shape[1])], axis=1)

        # (clamped at the ends, as players do with LoopOnce / clampWhenFinished)

        pos = sample("translation", [0, 0, 0]) @ c.T
        rot = c @ quaternions_to_rows(np.array(sample("rotation", [0, 0, 0, 1]))) @ c.T
        tracks[node.get("name", f"node{node_index}")] = Track(t * fps + first, pos, rot)
    # float32 seconds: a frame is known to a few float32 steps of the longest time
    longest = max((float(np.abs(tr.frames - first).max()) for tr in tracks.values()), default=0.0)
    return TrackSet(path, 1.0, tracks, fps, frame_tolerance=max(1e-6, 4 * longest * 2.0 ** -24))


def _slerp_at(kt, kq, t):
    """Quaternion keys (x, y, z, w) slerped at times t (glTF LINEAR rotation interpolation)."""
    from ..reduce import slerp
    idx = np.clip(np.searchsorted(kt, t, side="right") - 1, 0, max(len(kt) - 2, 0))
    if len(kt) == 1:
        return np.broadcast_to(kq[0], (len(t), 4))
    f = np.clip((t - kt[idx]) / np.where(kt[idx + 1] > kt[idx], kt[idx + 1] - kt[idx], 1.0), 0, 1)
    return slerp(kq[idx], kq[idx + 1], f)
