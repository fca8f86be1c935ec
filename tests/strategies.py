"""Hypothesis strategies for random scenes, as JSON-shaped trees (scene-format.md).

Trees rather than model objects, so that the same draw exercises the readers too (JSON and the
XML rendering in ``xml_render``).
"""
from __future__ import annotations

import math

from hypothesis import strategies as st

ORTS = ["constant", "cycle", "loop", "ping_pong", "linear", "relative_repeat"]
TANGENTS = ["smooth", "linear", "step", "fast", "slow", "custom", "flat", "auto"]

coord = st.floats(-200, 200, allow_nan=False, width=32).map(float)
small = st.floats(-40, 40, allow_nan=False, width=32).map(float)


@st.composite
def key_times(draw, start, end, n):
    """n strictly increasing key times (frames) spread around [start, end]."""
    pool = draw(st.lists(st.integers(int(start) - 10, int(end) + 10), min_size=n, max_size=n,
                         unique=True))
    frac = draw(st.sampled_from([0.0, 0.0, 0.5, 0.25]))
    return [t + (frac if i % 2 else 0.0) for i, t in enumerate(sorted(pool))]


@st.composite
def curves(draw, start, end, lo, hi, allow_constant=True):
    kinds = ["linear", "bezier", "tcb", "sampled"] + (["constant"] if allow_constant else [])
    kind = draw(st.sampled_from(kinds))
    value = st.floats(lo, hi, allow_nan=False, width=32).map(float)
    if kind == "constant":
        return draw(value)
    if kind == "sampled":
        n = draw(st.integers(1, 8))
        return {"type": "sampled", "start": draw(st.integers(int(start) - 5, int(start) + 5)),
                "step": draw(st.sampled_from([1, 2, 0.5, 3.5])),
                "values": draw(st.lists(value, min_size=n, max_size=n))}
    n = draw(st.integers(1, 5))
    times = draw(key_times(start, end, n))
    keys = []
    for t in times:
        k = {"time": t, "value": draw(value)}
        if kind == "bezier":
            for side in ("in", "out"):
                k[f"{side}_tangent_type"] = draw(st.sampled_from(TANGENTS))
                if draw(st.booleans()):
                    k[f"{side}_tangent"] = draw(st.floats(-20, 20, allow_nan=False, width=32).map(float))
                if draw(st.booleans()):
                    k[f"{side}_tangent_length"] = draw(st.floats(0.0, 1.0, width=32).map(float))
            if draw(st.integers(0, 5)) == 0:
                k["free_handle"] = True
                for side in ("in", "out"):
                    if f"{side}_tangent_length" in k:
                        k[f"{side}_tangent_length"] = draw(st.floats(0.0, 3.0, width=32).map(float))
        elif kind == "tcb":
            for f in ("tension", "continuity", "bias"):
                if draw(st.booleans()):
                    k[f] = draw(st.floats(0, 50, width=32).map(float))
            for f in ("ease_to", "ease_from"):
                if draw(st.booleans()):
                    k[f] = draw(st.floats(0, 50, width=32).map(float))
        keys.append(k)
    c = {"type": kind, "keys": keys}
    if draw(st.booleans()):
        c["ort_before"] = draw(st.sampled_from(ORTS))
    if draw(st.booleans()):
        c["ort_after"] = draw(st.sampled_from(ORTS))
    if draw(st.integers(0, 4)) == 0:
        a = draw(st.integers(int(times[0]) - 5, int(times[-1]) + 5))
        c["range"] = [a, a + draw(st.integers(-2, 30))]
    return c


@st.composite
def rotation_matrix(draw):
    """A rotation (rows) from a random unit quaternion, optionally scaled per axis."""
    q = [draw(st.floats(-1, 1, width=32).map(float)) for _ in range(4)]
    n = math.sqrt(sum(c * c for c in q))
    if n < 1e-3:
        q, n = [0.0, 0.0, 0.0, 1.0], 1.0
    x, y, z, w = (c / n for c in q)
    m = [[1 - 2 * (y * y + z * z), 2 * (x * y + z * w), 2 * (x * z - y * w)],
         [2 * (x * y - z * w), 1 - 2 * (x * x + z * z), 2 * (y * z + x * w)],
         [2 * (x * z + y * w), 2 * (y * z - x * w), 1 - 2 * (x * x + y * y)]]
    if draw(st.booleans()):
        s = [draw(st.floats(0.25, 3, width=32).map(float)) for _ in range(3)]
        m = [[v * s[i] for v in row] for i, row in enumerate(m)]
    return m


@st.composite
def matrix3(draw):
    rows = draw(rotation_matrix())
    return rows + [[draw(small), draw(small), draw(small)]]


@st.composite
def shapes(draw, name, start, end):
    n = draw(st.integers(1, 6))
    knots = []
    for _ in range(n):
        p = [draw(coord) for _ in range(3)]
        if draw(st.integers(0, 2)) == 0:
            p[2] = 0.0  # flat paths are common
        k = {"point": p,
             "in": [p[i] + draw(small) for i in range(3)],
             "out": [p[i] + draw(small) for i in range(3)]}
        if draw(st.integers(0, 3)) == 0:
            k["segment"] = "line"
        knots.append(k)
    shape = {"name": name, "splines": [{"closed": draw(st.booleans()), "knots": knots}]}
    kind = draw(st.sampled_from(["none", "static", "static", "sampled"]))
    if kind == "static":
        shape["transform"] = draw(matrix3())
    elif kind == "sampled":
        count = draw(st.integers(1, 4))
        shape["transform"] = {"type": "sampled", "start": start,
                              "step": max(1, (end - start) // max(count - 1, 1)),
                              "matrices": [draw(matrix3()) for _ in range(count)]}
    return shape


def _snap_small(curve, below=0.01):
    snap = lambda v: 0.0 if abs(v) < below else v  # noqa: E731
    if isinstance(curve, float):
        return snap(curve)
    if curve["type"] == "sampled":
        curve["values"] = [snap(v) for v in curve["values"]]
    else:
        for k in curve["keys"]:
            k["value"] = snap(k["value"])
    return curve


def draw_node_values(draw, o):
    """Maybe a local rotation, a local scale and a base position for object ``o``."""
    if draw(st.booleans()):
        o["local_rotation"] = [draw(st.floats(-1, 1, width=32).map(float)) for _ in range(3)] + [1.0]
    if draw(st.booleans()):
        o["local_scale"] = [draw(st.floats(0.125, 4, width=32).map(float)) for _ in range(3)]
    if draw(st.booleans()):
        o["base_position"] = [draw(small) for _ in range(3)]


@st.composite
def scenes(draw, max_objects=2):
    fps = draw(st.sampled_from([30, 24, 25, 60, 29.97]))
    start = draw(st.integers(-5, 10))
    end = start + draw(st.integers(0, 40))
    n_shapes = draw(st.integers(1, 3))
    shape_list = [draw(shapes(f"Shape{i}", start, end)) for i in range(n_shapes)]
    objects = []
    for i in range(draw(st.integers(1, max_objects))):
        paths = []
        for _ in range(draw(st.integers(1, 3))):
            p = {"shape": f"Shape{draw(st.integers(0, n_shapes - 1))}"}
            if draw(st.booleans()):
                p["weight"] = draw(curves(start, end, -20, 100))
            paths.append(p)
        pc = {"paths": paths}
        if draw(st.integers(0, 4)):
            pc["percent"] = draw(curves(start, end, -150, 250))
        for flag in ("follow", "bank", "allow_upside_down", "constant_velocity", "loop",
                     "relative", "flip"):
            if draw(st.booleans()):
                pc[flag] = draw(st.booleans())
        if pc.get("bank"):
            pc["follow"] = draw(st.sampled_from([True, True, False]))
            if draw(st.booleans()):
                pc["bank_amount"] = draw(curves(start, end, -2, 2))
            if draw(st.booleans()):
                # a smoothness of 1e-7 makes the bank a ratio of rounding errors (chords of
                # 1e-9 of the path): legitimately different in any two implementations
                pc["smoothness"] = _snap_small(draw(curves(start, end, 0, 5)))
        if draw(st.booleans()):
            pc["relative_offset"] = [draw(small) for _ in range(3)]
        if draw(st.booleans()):
            pc["axis"] = draw(st.sampled_from(["x", "y", "z", 0, 1, 2]))
        o = {"name": f"Object{i}", "path_constraint": pc}
        draw_node_values(draw, o)
        objects.append(o)
    return {"maxpath": 1, "units": {"meters_per_unit": draw(st.sampled_from([0.0254, 1.0, 0.01]))},
            "time": {"fps": fps, "start": start, "end": end},
            "shapes": shape_list, "objects": objects}


@st.composite
def unit_quaternion(draw):
    q = [draw(st.floats(-1, 1, width=32).map(float)) for _ in range(4)]
    if sum(c * c for c in q) < 1e-3:
        q = [0.0, 0.0, 0.0, 1.0]
    return q


@st.composite
def node_transform(draw, start, end):
    """A node's world transform: static, or sampled (rotated, non-uniformly scaled, sometimes
    mirrored or sheared: section 9's fallbacks)."""
    def one():
        m = draw(matrix3())
        kind = draw(st.integers(0, 9))
        if kind == 0:  # mirrored: a negative determinant
            m[2] = [-v for v in m[2]]
        elif kind == 1:  # sheared: a row leaning on another
            m[1] = [a + 0.5 * b for a, b in zip(m[1], m[0], strict=False)]
        return m
    if draw(st.booleans()):
        return one()
    count = draw(st.integers(1, 5))
    return {"type": "sampled", "start": start + draw(st.sampled_from([0, 0, -2, 3])),
            "step": draw(st.sampled_from([1, 2, 5, 0.5])),
            "matrices": [one() for _ in range(count)]}


@st.composite
def scenes_v2(draw, max_objects=3):
    """Version 2 scenes: objects under static or sampled parents (chains of nodes), sampled
    local rotations and scales, follow on and off, zero weights under a parent, cameras."""
    tree = draw(scenes(max_objects=max_objects))
    tree["maxpath"] = 2
    start, end = tree["time"]["start"], tree["time"]["end"]
    nodes = []
    for i in range(draw(st.integers(0, 3))):
        n = {"name": f"Node{i}", "transform": draw(node_transform(start, end))}
        if i and draw(st.booleans()):
            n["parent"] = f"Node{draw(st.integers(0, i - 1))}"
        if draw(st.integers(0, 3)) == 0:
            n["camera"] = {"fov": draw(st.floats(5, 120, width=32).map(float))}
        nodes.append(n)
    if nodes:
        tree["nodes"] = nodes
    for o in tree["objects"]:
        if nodes and draw(st.integers(0, 3)):
            o["parent"] = f"Node{draw(st.integers(0, len(nodes) - 1))}"
        if draw(st.integers(0, 2)) == 0:
            count = draw(st.integers(1, 5))
            o["local_rotation"] = {"type": "sampled", "start": start + draw(st.sampled_from([0, -1, 2])),
                                   "step": draw(st.sampled_from([1, 3, 0.5])),
                                   "quaternions": [draw(unit_quaternion()) for _ in range(count)]}
        if draw(st.integers(0, 2)) == 0:
            count = draw(st.integers(1, 4))
            o["local_scale"] = {"type": "sampled", "start": start, "step": draw(st.sampled_from([1, 4])),
                                "vectors": [[draw(st.floats(0.25, 3, width=32).map(float)) for _ in range(3)]
                                            for _ in range(count)]}
        if draw(st.integers(0, 4)) == 0:  # zero weights (under a parent, often)
            for p in o["path_constraint"]["paths"]:
                p["weight"] = 0.0
        if draw(st.integers(0, 4)) == 0:
            o["camera"] = {"fov": draw(curves(start, end, 10, 100)), "aspect": 1.5,
                           "fov_type": draw(st.sampled_from(["horizontal", "vertical", "diagonal"]))}
    return tree


# --- version 3: the rig (semantics 12-15) -------------------------------------------------------

AXIS_NAMES = ["x", "y", "z", 0, 1, 2]


@st.composite
def vector_source(draw, start, end):
    kind = draw(st.sampled_from(["constant", "constant", "sampled", "xyz"]))
    if kind == "constant":
        return [draw(small) for _ in range(3)]
    if kind == "sampled":
        count = draw(st.integers(1, 4))
        return {"type": "sampled", "start": start, "step": draw(st.sampled_from([1, 3, 0.5])),
                "vectors": [[draw(small) for _ in range(3)] for _ in range(count)]}
    out = {"type": "xyz"}
    for k in "xyz":
        if draw(st.booleans()):
            out[k] = draw(curves(start, end, -30, 30))
    return out


@st.composite
def inherit_flags(draw):
    out = {}
    for k in ("move", "rotate", "scale"):
        if draw(st.booleans()):
            out[k] = [draw(st.booleans()) for _ in range(3)]
    return out


@st.composite
def look_at(draw, targets, start, end):
    chosen = draw(st.lists(st.sampled_from(targets), min_size=1, max_size=min(3, len(targets)), unique=True))
    la = {"targets": [{"node": n} for n in chosen]}
    for t in la["targets"]:
        if draw(st.booleans()):
            t["weight"] = draw(curves(start, end, 5, 100))  # positive: no all-zero weights
    for k in ("target_axis", "upnode_axis", "source_up_axis"):
        if draw(st.booleans()):
            la[k] = draw(st.sampled_from(AXIS_NAMES))
    for k in ("target_axis_flip", "source_up_axis_flip", "relative"):
        if draw(st.booleans()):
            la[k] = draw(st.booleans())
    if draw(st.booleans()):
        la["up_control"] = draw(st.sampled_from(["axis_alignment", "look_at"]))
    if draw(st.integers(0, 2)) == 0:
        la["upnode"] = draw(st.sampled_from(targets))
    for k in ("relative_offset", "orientation_offset"):
        if draw(st.booleans()):
            la[k] = draw(unit_quaternion())
    return la


@st.composite
def scenes_v3(draw, max_entities=4):
    """Version 3 rigs: objects under objects (path, plain position, position lists with path and
    offset layers), rotation lists with value and look-at layers, look-at constraints with every
    up mode, plain children (static and sampled local transforms) with inheritance flags, and
    legacy LookAt nodes, each depending only on entities before it (no cycle)."""
    base = draw(scenes(max_objects=1))
    start, end = base["time"]["start"], base["time"]["end"]
    tree = {"maxpath": 3, "units": base["units"], "time": base["time"], "shapes": base["shapes"]}
    n_shapes = len(tree["shapes"])
    nodes = [{"name": "Rig", "transform": draw(matrix3())}]  # a version 2 node, its world given
    objects = []
    names = ["Rig"]
    # entities whose node TM's 3x3 is diag(k) * rotation, k > 0: 12.3's inheritance applies under
    # them (matrix3() draws scaled rotations; a top-level entity keeps that form)
    unscaled = {"Rig": True}

    def path_constraint():
        pc = {"paths": [{"shape": f"Shape{draw(st.integers(0, n_shapes - 1))}"}]}
        if draw(st.booleans()):
            pc["paths"][0]["weight"] = draw(curves(start, end, -10, 100))
        pc["percent"] = draw(curves(start, end, -50, 150))
        for flag in ("follow", "constant_velocity", "loop", "flip", "bank"):
            if draw(st.booleans()):
                pc[flag] = draw(st.booleans())
        if draw(st.booleans()):
            pc["axis"] = draw(st.sampled_from(AXIS_NAMES))
        return pc

    for i in range(draw(st.integers(1, max_entities))):
        kind = draw(st.sampled_from(["object", "object", "object", "child", "legacy"]))
        parent = draw(st.sampled_from([None] + names))
        if draw(st.booleans()):  # often under a parent that inheritance flags can filter
            parent = draw(st.sampled_from([n for n in names if unscaled[n]]))
        name = f"E{i}"
        if kind == "child":
            n = {"name": name, "local_transform": (draw(matrix3()) if draw(st.booleans()) else {
                "type": "sampled", "start": start, "step": draw(st.sampled_from([1, 4])),
                "matrices": [draw(matrix3()) for _ in range(draw(st.integers(1, 3)))]})}
            if parent:
                n["parent"] = parent
                if unscaled.get(parent) and draw(st.booleans()):
                    n["inherit"] = draw(inherit_flags())
            nodes.append(n)
            unscaled[name] = parent is None
        elif kind == "legacy":
            n = {"name": name, "look_at_controller": {"target": draw(st.sampled_from(names)),
                                                      "position": draw(vector_source(start, end))}}
            lac = n["look_at_controller"]
            for k in ("flip", "use_target_as_up"):
                if draw(st.booleans()):
                    lac[k] = draw(st.booleans())
            if draw(st.booleans()):
                lac["axis"] = draw(st.sampled_from(AXIS_NAMES))
            if draw(st.booleans()):
                lac["roll"] = draw(curves(start, end, -180, 180))
            if parent:
                n["parent"] = parent
            nodes.append(n)
            unscaled[name] = parent is None and not lac.get("use_target_as_up")
        else:
            o = {"name": name}
            pos_kind = draw(st.sampled_from(["path", "position", "list"]))
            if pos_kind == "path":
                o["path_constraint"] = path_constraint()
            elif pos_kind == "position":
                o["position"] = draw(vector_source(start, end))
            else:
                layers = []
                for _ in range(draw(st.integers(1, 3))):
                    layer = ({"path_constraint": path_constraint()} if draw(st.booleans())
                             else {"position": draw(vector_source(start, end))})
                    if draw(st.booleans()):
                        layer["weight"] = draw(curves(start, end, -50, 150))
                    layers.append(layer)
                o["position_list"] = {"layers": layers, "average": draw(st.booleans())}
            targets = [n for n in names if n != name]
            rot_kind = draw(st.sampled_from(["none", "value", "list", "look_at"]))
            if rot_kind == "value":
                o["local_rotation"] = draw(unit_quaternion())
            elif rot_kind == "look_at":
                o["look_at"] = draw(look_at(targets, start, end))
            elif rot_kind == "list":
                layers = []
                for _ in range(draw(st.integers(1, 3))):
                    layer = ({"rotation": draw(unit_quaternion())} if draw(st.booleans())
                             else {"look_at": draw(look_at(targets, start, end))})
                    if draw(st.booleans()):
                        layer["weight"] = draw(curves(start, end, -20, 120))
                    layers.append(layer)
                o["rotation_list"] = {"layers": layers, "average": draw(st.booleans())}
            scaled = draw(st.booleans())
            if scaled:
                o["local_scale"] = [draw(st.floats(0.25, 3, width=32).map(float)) for _ in range(3)]
            if parent:
                o["parent"] = parent
                if unscaled.get(parent) and pos_kind != "list" and draw(st.booleans()):
                    o["inherit"] = draw(inherit_flags())
            objects.append(o)
            unscaled[name] = parent is None
        names.append(name)
    if not objects:
        objects.append({"name": "Extra", "path_constraint": path_constraint()})
    tree["nodes"] = nodes
    tree["objects"] = objects
    return tree
