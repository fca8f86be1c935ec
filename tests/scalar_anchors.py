"""A deliberately plain solve of semantics 16 (format version 4: constants read off anchors),
written from the text alone, on top of scalar_rig.py: one object, one anchor, one tick at a
time, in plain floats and lists.

``solve(tree)`` takes a version 4 scene tree and returns the version 3 tree whose "anchor" fields
hold the solved constants (or raises :class:`Unsolvable`), so that its objects can be evaluated
by either implementation; ``anchor_tree(tree, ...)`` goes the other way for property tests: the
anchors a version 3 rig has, as 3ds Max would print them.
"""
from __future__ import annotations

import copy
import json
import math

from maxpath.model import LookAt, PathConstraint, PositionList, RotationList, RotationValue
from maxpath.readers import loads_scene
from scalar_reference import curve_value, local_scale_at, matmul3, mul, quat_of_rows
from scalar_rig import (IDENT, Rig, det3, inverse3, jacobi_sqrt, look_at_frame, rotation_list, tick,
                        transpose)

ZERO3 = [0.0, 0.0, 0.0]
IDENTITY_Q = [0.0, 0.0, 0.0, 1.0]


class Unsolvable(Exception):
    pass


def significant(x, digits=9):
    """x as the exporter prints it: 9 significant digits."""
    return float(f"{x:.{digits}g}")


def load(tree):
    return loads_scene(json.dumps(tree).encode(), "json")


# --- where the anchorable constants are in a tree ----------------------------------------------------

def anchorable(o):
    """(path into the object dict, translation?) of every constant of a tree object that a
    version 4 file may give as "anchor" (16.1), whatever its value."""
    out = []
    if "path_constraint" in o:
        if o["path_constraint"].get("relative"):
            out.append((("path_constraint", "relative_offset"), True))
        out.append((("base_position",), True))
    if "position_list" in o:
        for i, layer in enumerate(o["position_list"]["layers"]):
            if "path_constraint" in layer:
                if layer["path_constraint"].get("relative"):
                    out.append((("position_list", "layers", i, "path_constraint", "relative_offset"), True))
                out.append((("position_list", "layers", i, "base_position"), True))
    looks = []
    if "look_at" in o:
        looks.append(("look_at",))
    if "rotation_list" in o:
        looks += [("rotation_list", "layers", i, "look_at")
                  for i, layer in enumerate(o["rotation_list"]["layers"]) if "look_at" in layer]
    for where in looks:
        la = get(o, where)
        out.append((where + ("relative_offset" if la.get("relative") else "orientation_offset",), False))
    return out


def get(d, path):
    for k in path:
        d = d[k]
    return d


def put(d, path, value):
    for k in path[:-1]:
        d = d[k]
    d[path[-1]] = value


def placeholder(translation):
    return list(ZERO3) if translation else list(IDENTITY_Q)


# --- the solve ----------------------------------------------------------------------------------------

def depends(o):
    out = [o["parent"]] if o.get("parent") else []
    las = [o["look_at"]] if "look_at" in o else []
    las += [layer["look_at"] for layer in o.get("rotation_list", {}).get("layers", []) if "look_at" in layer]
    for la in las:
        out += [t["node"] for t in la["targets"]] + ([la["upnode"]] if la.get("upnode") else [])
    return out


def solve(tree):
    """The version 3 tree of a version 4 one, every "anchor" solved plainly (16.2, 16.3)."""
    base = copy.deepcopy(tree)
    base["maxpath"] = 3
    unknowns = {}
    for o in base["objects"]:
        found = [(path, tr) for path, tr in anchorable(o) if _has(o, path) and get(o, path) == "anchor"]
        for path, tr in found:
            put(o, path, placeholder(tr))
        if found:
            unknowns[o["name"]] = found
        o.pop("anchors", None)
    items = {e["name"]: e for e in base["objects"] + base.get("nodes", [])}
    done = set()
    solved = {}

    def visit(name):
        if name in done or name not in items:
            return
        done.add(name)
        e = items[name]
        for d in depends(e) + ([e["look_at_controller"]["target"]] if "look_at_controller" in e else []):
            visit(d)
        if name in unknowns:
            original = next(o for o in tree["objects"] if o["name"] == name)
            for path, tr in sorted(unknowns[name], key=lambda u: not u[1]):  # translation first
                value, time = (_translation if tr else _rotation)(base, name, path, original["anchors"])
                put(items[name], path, value)
                solved[name, "/".join(map(str, path))] = (value, time)

    for o in base["objects"]:
        visit(o["name"])
    return base, solved


def _has(o, path):
    try:
        get(o, path)
        return True
    except (KeyError, IndexError, TypeError):
        return False


def _anchor_ticks(scene, anchors):
    return [tick(scene, a["time"]) for a in anchors]


def _translation(base, name, path, anchors):
    """16.2: W.t = a(t) + c(t) X; the anchor of largest |c| (the first on ties)."""
    scene = load(base)
    obj = scene.object(name)
    rig = Rig(scene)
    best = None
    for a, t in zip(anchors, _anchor_ticks(scene, anchors), strict=False):
        c = coefficient(scene, obj, path, t)
        if best is None or abs(c) > abs(best[0]):
            best = (c, a, t)
    c, a, t = best
    if abs(c) < 1e-6:
        raise Unsolvable(f"{name}: {path}")
    at = rig.world(name, t)[3]
    return [(a["transform"][3][i] - at[i]) / c for i in range(3)], a["time"]


def _path_factor(scene, pc: PathConstraint, field, t):
    total = sum(max(curve_value(scene, p.weight, t), 0.0) for p in pc.paths)
    if field == "relative_offset":
        return 1.0 if total > 0 else 0.0
    return 1.0 if total <= 0 else 0.0


def coefficient(scene, obj, path, t):
    if path[0] in ("path_constraint", "base_position"):
        return _path_factor(scene, obj.position, path[-1], t)
    pl: PositionList = obj.position
    i = path[2]

    def A(layer_index):
        w = curve_value(scene, pl.layers[layer_index].weight, t) / 100.0
        if not pl.average:
            return w
        w0 = sum(curve_value(scene, layer.weight, 0) / 100.0 for layer in pl.layers)
        return 0.0 if w0 == 0 else w / w0

    if curve_value(scene, pl.layers[i].weight, t) == 0:
        return 0.0
    c = A(i) * _path_factor(scene, pl.layers[i].controller, path[-1], t)
    for j in range(i + 1, len(pl.layers)):
        if isinstance(pl.layers[j].controller, PathConstraint) \
                and curve_value(scene, pl.layers[j].weight, t) != 0:
            c *= 1.0 - A(j)
    return c


def stretch(T3):
    """f * S of 15.4, plainly."""
    gram = matmul3(T3, transpose(T3))
    if max(abs(gram[i][j] - (1.0 if i == j else 0.0)) for i in range(3) for j in range(3)) <= 1e-12:
        S = [r[:] for r in IDENT]
    else:
        S = jacobi_sqrt(gram)
    f = 1.0 if det3(T3) > 0 else -1.0
    return [mul(r, f) for r in S]


def is_rotation(m):
    gram = matmul3(m, transpose(m))
    return max(abs(gram[i][j] - (1.0 if i == j else 0.0)) for i in range(3) for j in range(3)) <= 1e-6 \
        and det3(m) > 0


def _rotation(base, name, path, anchors):
    """16.3: Rot = (f S)^-1 S_local^-1 W3, then O = Rot R_la^-1 or U = R_la^-1 Rot; the first
    anchor where Rot is a rotation."""
    scene = load(base)
    obj = scene.object(name)
    rig = Rig(scene)
    for a, t in zip(anchors, _anchor_ticks(scene, anchors), strict=False):
        T = rig.entering(obj, t)
        s = local_scale_at(scene, obj, t)
        if any(x == 0 for x in s):
            continue
        target = [mul(a["transform"][k], 1.0 / s[k]) for k in range(3)]
        if path[0] == "look_at":
            la: LookAt = obj.rotation
        else:
            rl: RotationList = obj.rotation
            i = path[2]
            la = rl.layers[i].controller
            weight = rl.layers[i].weight
            constant = getattr(weight, "value", None)
            if constant is None and len(getattr(weight, "keys", ())) == 1:
                constant = weight.keys[0].value
            if rl.average or constant is None or constant < 100 or not all(
                    isinstance(layer.controller, RotationValue) for layer in rl.layers[i + 1:]):
                raise Unsolvable(f"{name}: {path}: the layer cannot be read back off the anchor")
            before = RotationList(rl.layers[:i], rl.average)
            T = rotation_list(scene, before, T, t, rig.world, None)
            later = rotation_list(scene, RotationList(rl.layers[i + 1:], rl.average),
                                  [r[:] for r in IDENT] + [T[3]], t, rig.world, None)
            target = matmul3(transpose(later[:3]), target)
        try:
            rot = matmul3(inverse3(stretch(T[:3])), target)
        except ZeroDivisionError:
            continue
        if not is_rotation(rot):
            continue
        r_la = look_at_frame(scene, la, T[3], t, rig.world, None)
        off = matmul3(rot, transpose(r_la)) if la.relative else matmul3(transpose(r_la), rot)
        q = quat_of_rows(off)
        n = math.sqrt(sum(x * x for x in q))
        return [x / n for x in q], a["time"]
    raise Unsolvable(f"{name}: {path}")


# --- anchors of a version 3 rig, for property tests ---------------------------------------------------

def anchor_tree(tree, choices, times):
    """The version 4 tree of a version 3 one: for each object name in ``choices`` the fields
    (paths) to give as "anchor", and its anchors at ``times`` (frames) from the plain rig,
    rounded to 9 significant digits as the exporter prints them."""
    scene = load(tree)
    rig = Rig(scene)
    out = copy.deepcopy(tree)
    out["maxpath"] = 4
    for o in out["objects"]:
        paths = choices.get(o["name"])
        if not paths:
            continue
        o["anchors"] = [{"time": f, "transform": [[significant(x) for x in row]
                                                  for row in rig.world(o["name"], tick(scene, f))]}
                        for f in times]
        for path in paths:
            put(o, path, "anchor")
    return out


__all__ = ["solve", "anchor_tree", "anchorable", "coefficient", "Unsolvable"]
