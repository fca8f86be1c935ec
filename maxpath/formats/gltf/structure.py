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
from typing import Any, Callable, Dict, List, NoReturn, Optional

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


def _is_int(v: Any) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def _number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


MAX_DEPTH = 1000  # levels of parents in a file maxpath reads (the scenes' --max-depth default)


Doc = Dict[str, Any]  # a glTF document (JSON), or one of its objects
Fail = Callable[[str, str], NoReturn]


def check_document(doc: Doc, path: str, max_depth: int = MAX_DEPTH) -> None:
    """Raise one-line :class:`MaxpathError` for the first structural problem of ``doc``."""
    check = _Checker(doc, path)
    parent = check.nodes()
    _check_forest(doc.get("nodes", []), parent, check.fail, max_depth)
    check.scenes(parent)
    check.buffers()
    check.accessors()
    check.animations()
    asset = doc.get("asset", {})
    if not isinstance(asset, dict):
        check.fail("asset", "expected an object")
    if isinstance(asset.get("extras"), dict) and "maxpath" in asset["extras"]:
        check_record(asset["extras"]["maxpath"], "asset.extras.maxpath", check.fail)


class _Checker:
    """The checks of one document, section by section, in the order they are made."""

    def __init__(self, doc: Doc, path: str):
        self.doc, self.path = doc, path
        self.sizes: Dict[str, int] = {}
        for key in ARRAYS:
            value = doc.get(key, [])
            if not isinstance(value, list) or not all(isinstance(x, dict) for x in value):
                self.fail(key, "expected an array of objects")
            self.sizes[key] = len(value)

    def fail(self, where: str, what: str) -> NoReturn:
        raise Problem(f"{self.path}: cannot read as glTF: {where}: {what}")

    def index(self, where: str, v: Any, array: str, optional: bool = True) -> None:
        if v is None and optional:
            return
        size = self.sizes[array]
        if not _is_int(v) or not 0 <= v < size:
            if not size:
                self.fail(where, f"points into {array}, but the file has none")
            self.fail(where, f"expected an index into {array} (0 to {size - 1}), got {v!r}"[:200])

    def nodes(self) -> Dict[int, int]:
        """Each node's fields and children; returns each child's parent."""
        parent: Dict[int, int] = {}
        for i, node in enumerate(self.doc.get("nodes", [])):
            where = f"nodes[{i}]"
            if "name" in node and not isinstance(node["name"], str):
                self.fail(where + ".name", "expected a string")
            extras = node.get("extras")
            if extras is not None and (not isinstance(extras, dict)
                                       or not isinstance(extras.get("maxpath", {}), dict)):
                self.fail(where + ".extras", "expected an object (and its maxpath an object)")
            for field, array in NODE_INDICES:
                self.index(f"{where}.{field}", node.get(field), array)
            for field, n in TRANSFORMS:
                if field in node:
                    v = node[field]
                    if not isinstance(v, list) or len(v) != n or not all(_number(x) for x in v):
                        self.fail(f"{where}.{field}", f"expected {n} finite numbers")
            self._children(i, node.get("children", []), parent)
        return parent

    def _children(self, i: int, children: Any, parent: Dict[int, int]) -> None:
        where = f"nodes[{i}].children"
        if not isinstance(children, list):
            self.fail(where, "expected an array of node indices")
        for c in children:
            self.index(where, c, "nodes", optional=False)
            if c == i:
                self.fail(where, "the node is its own child (a cycle)")
            if c in parent:
                self.fail(where, f"node {c} already has the parent {parent[c]} (glTF nodes "
                          "have one parent at most)")
            parent[c] = i

    def scenes(self, parent: Dict[int, int]) -> None:
        for s, scene in enumerate(self.doc.get("scenes", [])):
            roots = scene.get("nodes", [])
            if not isinstance(roots, list):
                self.fail(f"scenes[{s}].nodes", "expected an array of node indices")
            if len(set(map(repr, roots))) != len(roots):
                self.fail(f"scenes[{s}].nodes", "a root is listed twice")
            for r in roots:
                self.index(f"scenes[{s}].nodes", r, "nodes", optional=False)
                if r in parent:
                    self.fail(f"scenes[{s}].nodes", f"node {r} is a root of the scene but the child of "
                              f"node {parent[r]}")
        if "scene" in self.doc:
            self.index("scene", self.doc["scene"], "scenes", optional=False)

    def buffers(self) -> None:
        for i, b in enumerate(self.doc.get("buffers", [])):
            if not _is_int(b.get("byteLength")) or b["byteLength"] < 0:
                self.fail(f"buffers[{i}].byteLength", "expected a non-negative integer")
        buffers = self.doc.get("buffers", [])
        for i, v in enumerate(self.doc.get("bufferViews", [])):
            self.index(f"bufferViews[{i}].buffer", v.get("buffer"), "buffers", optional=False)
            if not _is_int(v.get("byteLength")):
                self.fail(f"bufferViews[{i}].byteLength", "expected a non-negative integer")
            for field in ("byteOffset", "byteLength", "byteStride"):
                if field in v and (not _is_int(v[field]) or v[field] < 0):
                    self.fail(f"bufferViews[{i}].{field}", "expected a non-negative integer")
            if v.get("byteOffset", 0) + v["byteLength"] > buffers[v["buffer"]]["byteLength"]:
                self.fail(f"bufferViews[{i}]", f"reaches past the end of buffer {v['buffer']}")

    def accessors(self) -> None:
        views = self.doc.get("bufferViews", [])
        for i, a in enumerate(self.doc.get("accessors", [])):
            self.index(f"accessors[{i}].bufferView", a.get("bufferView"), "bufferViews")
            if not _is_int(a.get("count")) or not 0 <= a["count"] <= MAX_COUNT:
                self.fail(f"accessors[{i}].count", f"expected an integer from 0 to {MAX_COUNT}")
            if a.get("componentType") not in COMPONENT_TYPES:
                self.fail(f"accessors[{i}].componentType",
                          f"expected one of {', '.join(map(str, COMPONENT_TYPES))}")
            if a.get("type") not in ACCESSOR_TYPES:
                self.fail(f"accessors[{i}].type", f"expected one of {', '.join(ACCESSOR_TYPES)}")
            if "byteOffset" in a and (not _is_int(a["byteOffset"]) or a["byteOffset"] < 0):
                self.fail(f"accessors[{i}].byteOffset", "expected a non-negative integer")
            if a.get("bufferView") is not None and a["count"]:
                view = views[a["bufferView"]]
                item = _ITEM_BYTES[a["componentType"]] * _COMPONENTS[a["type"]]
                stride = view.get("byteStride") or item
                if a.get("byteOffset", 0) + stride * (a["count"] - 1) + item > view["byteLength"]:
                    self.fail(f"accessors[{i}]", f"its {a['count']:,} elements reach past the end of "
                              f"buffer view {a['bufferView']}")

    def animations(self) -> None:
        for k, anim in enumerate(self.doc.get("animations", [])):
            where = f"animations[{k}]"
            samplers, channels = anim.get("samplers", []), anim.get("channels", [])
            if not isinstance(samplers, list) or not all(isinstance(s, dict) for s in samplers):
                self.fail(f"{where}.samplers", "expected an array of objects")
            if not isinstance(channels, list) or not all(isinstance(c, dict) for c in channels):
                self.fail(f"{where}.channels", "expected an array of objects")
            for s, smp in enumerate(samplers):
                for field in ("input", "output"):
                    self.index(f"{where}.samplers[{s}].{field}", smp.get(field), "accessors", optional=False)
            for c, ch in enumerate(channels):
                self._channel(f"{where}.channels[{c}]", ch, len(samplers))
            extras = anim.get("extras")
            if extras is not None and not isinstance(extras, dict):
                self.fail(f"{where}.extras", "expected an object")
            if isinstance(extras, dict) and "maxpath" in extras:
                check_record(extras["maxpath"], f"{where}.extras.maxpath", self.fail)

    def _channel(self, where: str, ch: Doc, samplers: int) -> None:
        if not _is_int(ch.get("sampler")) or not 0 <= ch["sampler"] < samplers:
            self.fail(f"{where}.sampler", f"expected an index into its samplers, got "
                      f"{ch.get('sampler')!r}"[:200])
        target = ch.get("target")
        if not isinstance(target, dict) or not isinstance(target.get("path"), str):
            self.fail(f"{where}.target", "expected an object with a path")
        self.index(f"{where}.target.node", target.get("node"), "nodes")


def _check_forest(nodes: List[Doc], parent: Dict[int, int], fail: Fail, max_depth: int) -> None:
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


def check_record(rec: Any, where: str, fail: Fail) -> None:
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
