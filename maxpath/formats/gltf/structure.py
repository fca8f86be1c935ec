"""The shape of a glTF document, checked before anything walks it.

maxpath reads glTF files users send (``--onto``) and files it is asked to compare (``diff``,
``verify``): a hostile or broken file must end in one line, not in a hang, a RecursionError or
an IndexError deep in a walk. So the arrays hold objects, every index is an integer inside its
array, transforms have their sizes, the nodes form strict trees (one parent each, no cycle,
roots in the scenes, at most ``max_depth`` levels deep) and maxpath's own records
(``extras.maxpath``) have their types and sane counts. Pure Python: cheap next to the reading.
"""
from __future__ import annotations

import math
from typing import Dict, List, Optional

from ...errors import MaxpathError
from ...options import MAX_SAMPLES_PER_OBJECT

ARRAYS = ("accessors", "animations", "buffers", "bufferViews", "cameras", "images", "materials",
          "meshes", "nodes", "samplers", "scenes", "skins", "textures")
# node field -> the array its index points into
NODE_INDICES = (("camera", "cameras"), ("mesh", "meshes"), ("skin", "skins"))
TRANSFORMS = (("matrix", 16), ("translation", 3), ("rotation", 4), ("scale", 3))
COMPONENT_TYPES = (5120, 5121, 5122, 5123, 5125, 5126)
ACCESSOR_TYPES = ("SCALAR", "VEC2", "VEC3", "VEC4", "MAT2", "MAT3", "MAT4")
_ITEM_BYTES = {5120: 1, 5121: 1, 5122: 2, 5123: 2, 5125: 4, 5126: 4}
_COMPONENTS = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT2": 4, "MAT3": 9, "MAT4": 16}
MAX_COUNT = 1 << 31   # elements in one accessor (a glTF accessor's count is a uint32 at most)
MAX_RECORD_FRAMES = MAX_SAMPLES_PER_OBJECT  # frames a maxpath record may claim
SHOWN = 12            # nodes named in a message (a 100,000-node cycle is not a line of 1 MB)


class Problem(MaxpathError):
    pass


def _is_int(v) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def _number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


MAX_DEPTH = 1000  # levels of parents in a file maxpath reads (the scenes' --max-depth default)


def check_document(doc: dict, path: str, max_depth: int = MAX_DEPTH) -> None:
    """Raise one-line :class:`MaxpathError` for the first structural problem of ``doc``."""
    def fail(where: str, what: str):
        raise Problem(f"{path}: cannot read as glTF: {where}: {what}")

    sizes: Dict[str, int] = {}
    for key in ARRAYS:
        value = doc.get(key, [])
        if not isinstance(value, list) or not all(isinstance(x, dict) for x in value):
            fail(key, "expected an array of objects")
        sizes[key] = len(value)

    def index(where: str, v, array: str, optional: bool = True):
        if v is None and optional:
            return
        if not _is_int(v) or not 0 <= v < sizes[array]:
            if not sizes[array]:
                fail(where, f"points into {array}, but the file has none")
            fail(where, f"expected an index into {array} (0 to {sizes[array] - 1}), got {v!r}"[:200])

    nodes: List[dict] = doc.get("nodes", [])
    parent: Dict[int, int] = {}
    for i, node in enumerate(nodes):
        where = f"nodes[{i}]"
        if "name" in node and not isinstance(node["name"], str):
            fail(where + ".name", "expected a string")
        extras = node.get("extras")
        if extras is not None and (not isinstance(extras, dict)
                                   or not isinstance(extras.get("maxpath", {}), dict)):
            fail(where + ".extras", "expected an object (and its maxpath an object)")
        for field, array in NODE_INDICES:
            index(f"{where}.{field}", node.get(field), array)
        for field, n in TRANSFORMS:
            if field in node:
                v = node[field]
                if not isinstance(v, list) or len(v) != n or not all(_number(x) for x in v):
                    fail(f"{where}.{field}", f"expected {n} finite numbers")
        children = node.get("children", [])
        if not isinstance(children, list):
            fail(f"{where}.children", "expected an array of node indices")
        for c in children:
            index(f"{where}.children", c, "nodes", optional=False)
            if c == i:
                fail(f"{where}.children", "the node is its own child (a cycle)")
            if c in parent:
                fail(f"{where}.children", f"node {c} already has the parent {parent[c]} (glTF nodes "
                     "have one parent at most)")
            parent[c] = i
    _check_forest(nodes, parent, fail, max_depth)

    scenes = doc.get("scenes", [])
    for s, scene in enumerate(scenes):
        roots = scene.get("nodes", [])
        if not isinstance(roots, list):
            fail(f"scenes[{s}].nodes", "expected an array of node indices")
        if len(set(map(repr, roots))) != len(roots):
            fail(f"scenes[{s}].nodes", "a root is listed twice")
        for r in roots:
            index(f"scenes[{s}].nodes", r, "nodes", optional=False)
            if r in parent:
                fail(f"scenes[{s}].nodes", f"node {r} is a root of the scene but the child of "
                     f"node {parent[r]}")
    if "scene" in doc:
        index("scene", doc["scene"], "scenes", optional=False)

    for i, b in enumerate(doc.get("buffers", [])):
        if not _is_int(b.get("byteLength")) or b["byteLength"] < 0:
            fail(f"buffers[{i}].byteLength", "expected a non-negative integer")
    buffers, views = doc.get("buffers", []), doc.get("bufferViews", [])
    for i, v in enumerate(views):
        index(f"bufferViews[{i}].buffer", v.get("buffer"), "buffers", optional=False)
        if not _is_int(v.get("byteLength")):
            fail(f"bufferViews[{i}].byteLength", "expected a non-negative integer")
        for field in ("byteOffset", "byteLength", "byteStride"):
            if field in v and (not _is_int(v[field]) or v[field] < 0):
                fail(f"bufferViews[{i}].{field}", "expected a non-negative integer")
        if v.get("byteOffset", 0) + v["byteLength"] > buffers[v["buffer"]]["byteLength"]:
            fail(f"bufferViews[{i}]", f"reaches past the end of buffer {v['buffer']}")
    for i, a in enumerate(doc.get("accessors", [])):
        index(f"accessors[{i}].bufferView", a.get("bufferView"), "bufferViews")
        if not _is_int(a.get("count")) or not 0 <= a["count"] <= MAX_COUNT:
            fail(f"accessors[{i}].count", f"expected an integer from 0 to {MAX_COUNT}")
        if a.get("componentType") not in COMPONENT_TYPES:
            fail(f"accessors[{i}].componentType", f"expected one of {', '.join(map(str, COMPONENT_TYPES))}")
        if a.get("type") not in ACCESSOR_TYPES:
            fail(f"accessors[{i}].type", f"expected one of {', '.join(ACCESSOR_TYPES)}")
        if "byteOffset" in a and (not _is_int(a["byteOffset"]) or a["byteOffset"] < 0):
            fail(f"accessors[{i}].byteOffset", "expected a non-negative integer")
        if a.get("bufferView") is not None and a["count"]:
            view = views[a["bufferView"]]
            item = _ITEM_BYTES[a["componentType"]] * _COMPONENTS[a["type"]]
            stride = view.get("byteStride") or item
            if a.get("byteOffset", 0) + stride * (a["count"] - 1) + item > view["byteLength"]:
                fail(f"accessors[{i}]", f"its {a['count']:,} elements reach past the end of buffer "
                     f"view {a['bufferView']}")

    for k, anim in enumerate(doc.get("animations", [])):
        where = f"animations[{k}]"
        samplers, channels = anim.get("samplers", []), anim.get("channels", [])
        if not isinstance(samplers, list) or not all(isinstance(s, dict) for s in samplers):
            fail(f"{where}.samplers", "expected an array of objects")
        if not isinstance(channels, list) or not all(isinstance(c, dict) for c in channels):
            fail(f"{where}.channels", "expected an array of objects")
        for s, smp in enumerate(samplers):
            for field in ("input", "output"):
                index(f"{where}.samplers[{s}].{field}", smp.get(field), "accessors", optional=False)
        for c, ch in enumerate(channels):
            if not _is_int(ch.get("sampler")) or not 0 <= ch["sampler"] < len(samplers):
                fail(f"{where}.channels[{c}].sampler", f"expected an index into its samplers, got "
                     f"{ch.get('sampler')!r}"[:200])
            target = ch.get("target")
            if not isinstance(target, dict) or not isinstance(target.get("path"), str):
                fail(f"{where}.channels[{c}].target", "expected an object with a path")
            index(f"{where}.channels[{c}].target.node", target.get("node"), "nodes")
        extras = anim.get("extras")
        if extras is not None and not isinstance(extras, dict):
            fail(f"{where}.extras", "expected an object")
        if isinstance(extras, dict) and "maxpath" in extras:
            check_record(extras["maxpath"], f"{where}.extras.maxpath", fail)
    asset = doc.get("asset", {})
    if not isinstance(asset, dict):
        fail("asset", "expected an object")
    if isinstance(asset.get("extras"), dict) and "maxpath" in asset["extras"]:
        check_record(asset["extras"]["maxpath"], "asset.extras.maxpath", fail)


def _check_forest(nodes: List[dict], parent: Dict[int, int], fail, max_depth: int) -> None:
    """With one parent each, the nodes are trees exactly when every node is reached from a
    node without a parent; depth is counted on the way, iteratively (any depth, linear)."""
    depth: Dict[int, int] = {}
    stack = [(i, 0) for i in range(len(nodes)) if i not in parent]
    while stack:
        i, d = stack.pop()
        depth[i] = d
        if d > max_depth:
            fail(f"nodes[{i}]", f"{d:,} levels of parents deep, over the limit of {max_depth:,} "
                 "(maxpath reads no deeper glTF files)")
        stack.extend((c, d + 1) for c in nodes[i].get("children", []))
    if len(depth) < len(nodes):
        caught = [i for i in range(len(nodes)) if i not in depth]
        more = f", ... ({len(caught)} nodes)" if len(caught) > SHOWN else ""
        shown = ", ".join(map(str, caught[:SHOWN])) + more
        fail("nodes", f"the children form a cycle (nodes {shown})")


def check_record(rec, where: str, fail) -> None:
    """maxpath's record of a bake (``extras.maxpath``): the sampling it claims is sane."""
    if not isinstance(rec, dict):
        fail(where, "expected an object")
    for field in ("fps", "frame_step"):
        if field in rec and not (_number(rec[field]) and rec[field] > 0):
            fail(f"{where}.{field}", "expected a positive number")
    if "first_frame" in rec and not _number(rec["first_frame"]):
        fail(f"{where}.first_frame", "expected a finite number")
    count = rec.get("frame_count", 0)
    if not (_is_int(count) and 0 <= count <= MAX_RECORD_FRAMES):
        fail(f"{where}.frame_count", f"expected an integer from 0 to {MAX_RECORD_FRAMES:,}")
    scene: Optional[object] = rec.get("scene")
    if scene is not None and (not isinstance(scene, dict)
                              or not all(_number(scene.get(k)) for k in ("first", "step", "fps"))
                              or not (scene["step"] > 0 and scene["fps"] > 0)):
        fail(f"{where}.scene", "expected an object with a finite first, a positive step and fps")
    nodes = rec.get("nodes")
    if nodes is not None and not isinstance(nodes, dict):
        fail(f"{where}.nodes", "expected an object")
    axes = rec.get("local_axes")
    if axes is not None and axes not in ("convert", "keep"):
        fail(f"{where}.local_axes", "expected \"convert\" or \"keep\"")
    role = rec.get("role")
    if role is not None and not isinstance(role, str):
        fail(f"{where}.role", "expected a string")
