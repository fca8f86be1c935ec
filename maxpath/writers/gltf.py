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
        tracks = [("translation", b.add(obj.positions.astype(np.float32), "VEC3")),
                  ("rotation", b.add(q, "VEC4"))]
        if obj.has_scale:
            tracks.append(("scale", b.add(np.repeat(obj.scale[None].astype(np.float32),
                                                     len(times), axis=0), "VEC3")))
        for prop, acc in tracks:
            samplers.append({"input": time_acc, "output": acc, "interpolation": "LINEAR"})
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
            _write_file(tmp, glb_bytes(doc, blob))
        return
    if options.embed:
        doc, blob = build(data, options)
        doc["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64.b64encode(blob).decode()
        with atomic_outputs(target) as (tmp,):
            _write_file(tmp, json.dumps(doc, indent=1).encode())
        return
    bin_target = os.path.splitext(target)[0] + ".bin"
    doc, blob = build(data, options, bin_uri=os.path.basename(bin_target))
    with atomic_outputs(bin_target, target) as (tmp_bin, tmp):
        _write_file(tmp_bin, blob)
        _write_file(tmp, json.dumps(doc, indent=1).encode())


def _write_file(path: str, data: bytes) -> None:
    try:
        with open(path, "wb") as fh:
            fh.write(data)
    except OSError as e:
        raise OutputError(f"{path}: cannot write: {e.strerror}") from None
