"""glTF files read back as tracks (``maxpath diff``, the tests): composed as a player does."""
from __future__ import annotations

import struct
from typing import Optional

import numpy as np

from ...convert import OutputBasis, output_to_world
from ...errors import MaxpathError
from ...rotations import quaternions_to_rows, slerp, split_rows
from ...tracks import Track, TrackSet
from .container import load


class _Buffers:
    """A model's buffers, each read when an accessor first needs it: a buffer nothing read here
    uses (an EXT_meshopt_compression fallback without data, a mesh's buffer) is never loaded."""

    def __init__(self, f):
        self.file = f

    def __getitem__(self, index):
        return self.file.buffer(index)


def _load_document(path: str):
    f = load(path)
    return f.doc, _Buffers(f)


_COUNT = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT4": 16}
# componentType -> (numpy type, the divisor of a normalized value, signed)
_COMPONENTS = {5120: (np.int8, 127.0, True), 5121: (np.uint8, 255.0, False),
               5122: (np.int16, 32767.0, True), 5123: (np.uint16, 65535.0, False),
               5125: (np.uint32, None, False), 5126: (np.float32, None, False)}


def _accessor(doc, buffers, i):
    """An accessor's values as float64 (count, n), any layout the spec allows: every component
    type, normalized integers (signed ones clamped at -1), interleaved views (byteStride).
    Sparse accessors and accessors without a view are refused."""
    acc = doc["accessors"][i]
    if "sparse" in acc or "bufferView" not in acc:
        raise ValueError(f"accessor {i} is sparse or has no buffer view, which maxpath does not read")
    view = doc["bufferViews"][acc["bufferView"]]
    n = _COUNT[acc["type"]]
    dtype, divisor, signed = _COMPONENTS[acc["componentType"]]
    item = np.dtype(dtype).itemsize * n
    stride = view.get("byteStride") or item
    start = view.get("byteOffset", 0) + acc.get("byteOffset", 0)
    count = acc["count"]
    data = buffers[view["buffer"]]
    if count and start + stride * (count - 1) + item > len(data):
        raise ValueError(f"accessor {i} reaches past the end of its buffer")
    raw = np.lib.stride_tricks.as_strided(
        np.frombuffer(data, np.uint8, len(data) - start, start), shape=(count, item), strides=(stride, 1))
    values = np.ascontiguousarray(raw).view(dtype).reshape(count, n).astype(np.float64)
    if acc.get("normalized") and divisor is not None:
        values = values / divisor
        if signed:
            values = np.maximum(values, -1.0)
    return values


def read_tracks(path: str, frames: Optional[np.ndarray] = None) -> TrackSet:
    """A glTF's nodes as tracks in 3ds Max's basis (Z up), in meters.

    Node transforms are composed with their parents' (as a player does), at the animation's
    sample times or at ``frames`` (sampled between keys as players do: lerp, slerp, clamped at
    the ends). Frames come from ``extras.maxpath`` (fps, first_frame) when present, else 30 fps
    from 0. maxpath's files give their constrained objects; other files every animated node.
    """
    try:
        doc, buffers = _load_document(path)
        nodes = doc.get("nodes", [])
        anims = doc.get("animations", [])
        # the clip maxpath wrote into: the one with its record, else one called maxpath, else the first
        anim = next((a for a in anims if isinstance(a.get("extras"), dict) and "maxpath" in a["extras"]),
                    next((a for a in anims if a.get("name") == "maxpath"), anims[0] if anims else None))
        asset_meta = (doc.get("asset", {}).get("extras") or {}).get("maxpath") or {}
        meta = (anim or {}).get("extras", {}).get("maxpath") or asset_meta
        # --local-axes keep: the non-camera nodes' local axes are 3ds Max's (none turned)
        turned = (meta.get("local_axes") or asset_meta.get("local_axes") or "convert") != "keep"
        fps, first = float(meta.get("fps", 30.0)), float(meta.get("first_frame", 0.0))
        chans: dict = {}
        for ch in (anim or {}).get("channels", []):
            if ch["target"].get("node") is None:
                continue  # a KHR_animation_pointer channel (a camera's fov): not a transform
            s = (anim or {})["samplers"][ch["sampler"]]
            t = _accessor(doc, buffers, s["input"])[:, 0]
            v = _accessor(doc, buffers, s["output"])
            chans.setdefault(ch["target"]["node"], {})[ch["target"]["path"]] = (t, v)
        parents = {c: i for i, n in enumerate(nodes) for c in n.get("children", [])}
    except (OSError, ValueError, KeyError, IndexError, TypeError, struct.error) as e:
        raise MaxpathError(f"{path}: cannot read as glTF: {e}") from None
    marked = [i for i, n in enumerate(nodes)
              if (n.get("extras") or {}).get("maxpath", {}).get("role") in ("object", "computed")]
    written = meta.get("nodes")  # onto mode: the model's nodes maxpath moves, by 3ds Max name
    labels: dict = {}
    cameras: dict = {}  # node -> whether it was written as a camera (its local axes kept)
    if isinstance(written, dict) and not marked:
        for k, v in written.items():
            if str(k).isdigit() and int(k) < len(nodes):
                marked.append(int(k))
                labels[int(k)] = str(v.get("name") if isinstance(v, dict) else v)
                if isinstance(v, dict) and isinstance(v.get("camera"), bool):
                    cameras[int(k)] = v["camera"]
    wanted = marked or sorted(chans)
    scene = meta.get("scene")
    scene = scene if isinstance(scene, dict) and {"first", "step", "fps"} <= set(scene) else None
    step = float(meta.get("frame_step", 1.0) or 1.0)
    if frames is not None:
        fr = np.asarray(frames, dtype=np.float64)
        if scene is not None:  # frames asked for are the scene's
            fr = np.asarray(first + (fr - float(scene["first"])) / float(scene["step"]) * step,
                            dtype=np.float64)
        t = ((fr - first) / fps).astype(np.float32).astype(np.float64)
    elif "frame_count" in meta:
        fr = np.asarray(first + float(meta.get("frame_step", 1.0)) * np.arange(int(meta["frame_count"])),
                        dtype=np.float64)
        t = ((fr - first) / fps).astype(np.float32).astype(np.float64)
    else:
        t = np.array(sorted({float(x) for c in chans.values() for kt, _ in c.values() for x in kt}))
    if len(t) == 0:
        t = np.zeros(1)
    cache: dict = {}

    def local(i):
        node, c = nodes[i], chans.get(i, {})
        if "matrix" in node:
            m = np.array(node["matrix"], dtype=np.float64).reshape(4, 4)  # column-major = rows
            return np.broadcast_to(m, (len(t), 4, 4))

        def sample(key, default):
            if key not in c:
                return np.broadcast_to(np.array(node.get(key, default), float), (len(t), len(default)))
            kt, kv = c[key]
            if key == "rotation":
                return _slerp_at(kt, kv, t)
            return np.stack([np.interp(t, kt, kv[:, k]) for k in range(kv.shape[1])], axis=1)

        m = np.zeros((len(t), 4, 4))
        m[:, :3, :3] = quaternions_to_rows(np.array(sample("rotation", [0, 0, 0, 1]))) \
            * sample("scale", [1, 1, 1])[:, :, None]
        m[:, 3, :3] = sample("translation", [0, 0, 0])
        m[:, 3, 3] = 1.0
        return m

    def world(i):
        chain = []  # up to the nearest ancestor already composed (iteratively: any depth)
        while i not in cache:
            chain.append(i)
            if i not in parents:
                break
            i = parents[i]
        for k in reversed(chain):
            m = local(k)
            cache[k] = np.matmul(m, cache[parents[k]]) if k in parents else m
        return cache[chain[0]] if chain else cache[i]

    tracks = {}
    for i in wanted:
        node = nodes[i]
        w = world(i)
        # cameras keep their local axes (semantics.md section 11); other nodes had them turned
        basis = OutputBasis("y", turned and not cameras.get(i, "camera" in node), 1.0)
        pos, lin = output_to_world(w[:, 3, :3], w[:, :3, :3], basis)
        _, rot, _ = split_rows(lin)
        written = t * fps + first
        at = (float(scene["first"]) + (written - first) / step * float(scene["step"])
              if scene is not None else written)
        name = labels[i] if i in labels else node.get("name")  # "" is a name too
        tracks[name if isinstance(name, str) else f"node{i}"] = Track(at, pos, rot)
    # float32 seconds: a frame is known to a few float32 steps of the longest time
    longest = max((float(np.abs(tr.frames - first).max()) for tr in tracks.values()), default=0.0)
    rate = float(scene["fps"]) if scene is not None else fps
    return TrackSet(path, 1.0, tracks, rate, frame_tolerance=max(1e-6, 4 * longest * 2.0 ** -24))


def _slerp_at(kt, kq, t):
    """Quaternion keys (x, y, z, w) slerped at times t (glTF LINEAR rotation interpolation)."""
    if len(kt) == 1:
        return np.broadcast_to(kq[0], (len(t), 4))
    idx = np.clip(np.searchsorted(kt, t, side="right") - 1, 0, len(kt) - 2)
    f = np.clip((t - kt[idx]) / np.where(kt[idx + 1] > kt[idx], kt[idx + 1] - kt[idx], 1.0), 0, 1)
    return slerp(kq[idx], kq[idx + 1], f)
