"""Build the typed model from a parsed tree (dicts, lists, numbers, strings), validating it.

Both readers produce the same tree shape (the JSON one of ``scene-format.md``), so every rule
and default lives here once. Errors carry a JSON pointer; the XML reader maps it to an element
path.
"""
from __future__ import annotations

import difflib
import math
import re
from dataclasses import dataclass, field, replace
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple

from ..diagnostics import Diagnostic
from ..errors import SceneError
from ..model import (AXES, FOV_TYPES, ORT_TYPES, TANGENT_TYPES, BezierKey, Camera, ConstantCurve,
                     Curve, Knot, KeyedCurve, LinearKey, Node, PathConstraint, PathTarget,
                     Reference, RotationValue, SampledCurve, Inherit, INHERIT_ALL, LookAt, LookAtController,
                     LookAtTarget, PositionLayer, PositionList, PositionValue, RotationLayer,
                     RotationList, VectorCurves, IDENTITY_QUAT, SampledMatrices, SampledQuaternions,
                     SampledVectors, Scene, SceneObject, Shape, Spline, TCBKey, Time, Units)
from ..model import IDENTITY_MATRIX3
from ..options import Limits
from ..timebase import Timebase


@dataclass
class BuildContext:
    strict: bool = True
    limits: Limits = field(default_factory=Limits)
    warnings: List[Diagnostic] = field(default_factory=list)
    collect: Optional[List[SceneError]] = None  # validate mode: gather errors and go on
    version: int = 1                             # the file's format version, once read

    xml: bool = False                            # messages name XML elements and attributes
    failed_names: set = field(default_factory=set)  # validate mode: shapes that failed to build

    def name(self, key: str) -> str:
        """A field as the user wrote it: a JSON key, or an XML element or attribute."""
        if not self.xml:
            return repr(key)
        return XML_ELEMENTS.get(key, key)

    def unknown(self, ptr: str, name: str, allowed: Sequence[str]):
        close = difflib.get_close_matches(name, allowed, n=1, cutoff=0.6)
        if self.xml:
            wanted = ", ".join(self.name(a) for a in allowed)
            what = name if name.startswith("<") else f"<{name}> or {name}="
            msg = f"unknown element or attribute {what} (expected one of: {wanted})"
            close = difflib.get_close_matches(name.strip("<>"), allowed, n=1, cutoff=0.6)
            hint = f"; did you mean {self.name(close[0])}?" if close else ""
        else:
            msg = f"unknown field {name!r} (expected one of: {', '.join(allowed)})"
            hint = f"; did you mean {close[0]!r}?" if close else ""
        msg += hint
        if self.strict:
            self.fail(SceneError(msg, join(ptr, name)))
            return
        self.warnings.append(Diagnostic("unknown-field", f"{join(ptr, name)}: {msg} (ignored)"))

    def fail(self, error: SceneError):
        """An error: raised, or in validate mode recorded so that the build goes on."""
        if self.collect is None:
            raise error
        self.collect.append(error)


class Consequence(SceneError):
    """An error that only follows from one already recorded (validate mode): not reported."""


def join(ptr: str, key) -> str:
    """A JSON pointer one level down (built for every field read: kept cheap)."""
    key = key if type(key) is str else str(key)
    if "~" in key or "/" in key:
        key = key.replace("~", "~0").replace("/", "~1")
    return ptr + "/" + key


def type_name(v: Any) -> str:
    if v is None:
        return "null"
    if isinstance(v, bool):
        return "a boolean"
    if isinstance(v, (int, float)):
        return "a number"
    if isinstance(v, str):
        return "a string"
    if isinstance(v, list):
        return "an array"
    if isinstance(v, dict):
        return "an object"
    return type(v).__name__


# The XML spelling of JSON fields that are lists of elements (scene-format.md, XML)
XML_ELEMENTS = {"paths": "<path>", "keys": "<key>", "knots": "<knot>", "splines": "<spline>",
                "shapes": "<shape>", "objects": "<object>", "nodes": "<node>", "matrices": "<matrix>",
                "quaternions": "<q>", "vectors": "<v>", "transforms": "<transform>",
                "path_constraint": "<path_constraint>", "transform": "<transform>",
                "reference": "<reference>", "camera": "<camera>", "units": "<units>", "time": "<time>",
                "source": "<source>", "layers": "<layer>", "targets": "<target>",
                "position_list": "<position_list>", "rotation_list": "<rotation_list>",
                "look_at": "<look_at>", "look_at_controller": "<look_at_controller>",
                "local_transform": "<local_transform>", "inherit": "<inherit>", "position": "<position>",
                "rotation": "<rotation>"}

# Numbers beyond this overflow float64 arithmetic in products of a few of them (a point times a
# matrix times a weight); no 3ds Max scene comes near it (1e15 inches is 160 astronomical units).
MAX_MAGNITUDE = 1e15


# --- scalar checks --------------------------------------------------------------------------------

def obj(v, ptr, what="an object") -> Dict[str, Any]:
    if not isinstance(v, dict):
        raise SceneError(f"expected {what}, got {type_name(v)}", ptr)
    return v


def arr(v, ptr, what="an array", min_items=0, max_items=None, item="item") -> list:
    if not isinstance(v, list):
        raise SceneError(f"expected {what}, got {type_name(v)}", ptr)
    if len(v) < min_items:
        raise SceneError(f"expected at least {min_items} {item}{'s' if min_items > 1 else ''}, "
                         f"got {len(v)}", ptr)
    if max_items is not None and len(v) > max_items:
        raise SceneError(f"too many {item}s: {len(v)} (limit {max_items})", ptr)
    return v


def number(v, ptr, what="a number") -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise SceneError(f"expected {what}, got {type_name(v)}", ptr)
    try:
        f = float(v)
    except OverflowError:
        raise SceneError(f"expected {what}, got a number too large to represent", ptr) from None
    if not math.isfinite(f):
        raise SceneError(f"expected {what}, got {v!r} (not finite)", ptr)
    if abs(f) > MAX_MAGNITUDE:
        raise SceneError(f"expected {what} of magnitude at most {MAX_MAGNITUDE:g}, got {f:g}", ptr)
    return f


def positive(v, ptr, what="a number > 0") -> float:
    f = number(v, ptr, what)
    if f <= 0:
        raise SceneError(f"expected {what}, got {f:g}", ptr)
    return f


def within(lo: float, hi: float, what: str):
    """A number check for lo <= v <= hi, for fields whose extremes would overflow arithmetic."""
    def check(v, ptr):
        f = number(v, ptr, what)
        if not lo <= f <= hi:
            raise SceneError(f"expected {what}, got {f:g}", ptr)
        return f
    return check


def boolean(v, ptr) -> bool:
    if not isinstance(v, bool):
        raise SceneError(f"expected true or false, got {type_name(v)}", ptr)
    return v


def string(v, ptr, what="a string") -> str:
    if not isinstance(v, str):
        raise SceneError(f"expected {what}, got {type_name(v)}", ptr)
    return v


def gltf_node(v, ptr):
    """A glTF node: its name, or its index (models whose nodes have no names)."""
    if isinstance(v, int) and not isinstance(v, bool) and 0 <= v < 2 ** 31:
        return v
    if isinstance(v, str):
        return v
    raise SceneError(f"expected a node name or a node index (an integer from 0), got {type_name(v)}", ptr)


def choice(v, ptr, choices: Sequence[str]) -> str:
    if not isinstance(v, str) or v not in choices:
        got = repr(v) if isinstance(v, str) else type_name(v)
        hint = ""
        if isinstance(v, str):  # a spelling or a case away: say which was meant
            lowered = {c.lower(): c for c in choices}
            close = ([lowered[v.lower()]] if v.lower() in lowered else
                     difflib.get_close_matches(v.lower(), list(choices), n=1, cutoff=0.6))
            hint = f"; did you mean {close[0]!r}?" if close else ""
        raise SceneError(f"expected one of {', '.join(choices)}, got {got}{hint}", ptr)
    return v


def vector(v, ptr, n: int, what: str = "") -> tuple:
    what = what or f"an array of {n} numbers"
    if not isinstance(v, list) or len(v) != n:
        got = f"{len(v)} items" if isinstance(v, list) else type_name(v)
        raise SceneError(f"expected {what}, got {got}", ptr)
    return tuple(number(x, join(ptr, i)) for i, x in enumerate(v))


def matrix3(v, ptr) -> tuple:
    what = "a Matrix3: 4 rows of 3 numbers"
    if not isinstance(v, list) or len(v) != 4:
        got = f"{len(v)} rows" if isinstance(v, list) else type_name(v)
        raise SceneError(f"expected {what}, got {got}", ptr)
    return tuple(vector(row, join(ptr, i), 3, what="a row of 3 numbers") for i, row in enumerate(v))


class Fields:
    """The fields of one object node: typed getters with defaults, unknown-field checks."""

    def __init__(self, v, ptr, ctx: BuildContext, allowed: Sequence[str], what="an object"):
        self.d = obj(v, ptr, what)
        self.ptr = ptr
        self.ctx = ctx
        for k in self.d:
            if k not in allowed:
                ctx.unknown(ptr, k, allowed)

    def at(self, key):
        return join(self.ptr, key)

    def need(self, *keys) -> None:
        """Every one of ``keys`` is there; the message names all that are missing at once."""
        missing = [k for k in keys if k not in self.d]
        if len(missing) > 1:
            names = [self.ctx.name(k) for k in missing]
            raise SceneError(f"missing required fields {', '.join(names[:-1])} and {names[-1]}", self.ptr)

    def req(self, key, fn: Callable, *args):
        if key not in self.d:
            raise SceneError(f"missing required field {self.ctx.name(key)}", self.ptr)
        if self.ctx.collect is None:
            return fn(self.d[key], self.at(key), *args)
        try:
            return fn(self.d[key], self.at(key), *args)
        except Consequence:
            raise
        except SceneError as e:  # validate mode: record it; the item cannot be built without it
            self.ctx.collect.append(e)
            raise Consequence(e.message, e.location) from None

    def opt(self, key, default, fn: Callable, *args):
        if key not in self.d:
            return default
        if self.ctx.collect is None:
            return fn(self.d[key], self.at(key), *args)
        try:
            return fn(self.d[key], self.at(key), *args)
        except Consequence:  # its own problems are recorded: go on with the default
            return default
        except SceneError as e:  # validate mode: record it and go on with the default
            self.ctx.collect.append(e)
            return default


# --- curves ---------------------------------------------------------------------------------------

CURVE_TYPES = ("linear", "bezier", "tcb", "sampled")
KEY_FIELDS = {
    "linear": ("time", "value"),
    "bezier": ("time", "value", "in_tangent", "out_tangent", "in_tangent_type",
               "out_tangent_type", "in_tangent_length", "out_tangent_length", "free_handle",
               "constant_velocity"),
    "tcb": ("time", "value", "tension", "continuity", "bias", "ease_to", "ease_from"),
}


def curve(v, ptr, ctx: BuildContext, tb: Timebase) -> Curve:
    if isinstance(v, (int, float)) and not isinstance(v, bool):
        return ConstantCurve(number(v, ptr))
    if not isinstance(v, dict):
        raise SceneError(f"expected a number or a curve object, got {type_name(v)}", ptr)
    if "type" not in v:
        raise SceneError("missing required field 'type' (one of linear, bezier, tcb, sampled)", ptr)
    ctype = choice(v["type"], join(ptr, "type"), CURVE_TYPES)
    if ctype == "sampled":
        f = Fields(v, ptr, ctx, ("type", "start", "step", "values"))
        values = f.req("values", arr, "an array of numbers", 1, ctx.limits.max_keys, "value")
        return SampledCurve(f.req("start", number), f.req("step", positive),
                            tuple(number(x, join(f.at("values"), i)) for i, x in enumerate(values)))
    f = Fields(v, ptr, ctx, ("type", "keys", "ort_before", "ort_after", "range"))
    raw = f.req("keys", arr, "an array of keys", 1, ctx.limits.max_keys, "key")
    keys = tuple(_key(ctype, k, join(f.at("keys"), i), ctx, i == 0, i == len(raw) - 1)
                 for i, k in enumerate(raw))
    ticks = [float(x) for x in tb.to_ticks([k.time for k in keys])] if keys else []
    for i in range(1, len(keys)):
        if keys[i].time <= keys[i - 1].time:
            raise SceneError(f"key times must be strictly increasing: {keys[i].time:g} follows "
                             f"{keys[i - 1].time:g}", join(join(f.at("keys"), i), "time"))
        if ticks[i] <= ticks[i - 1]:
            raise SceneError(f"key times {keys[i - 1].time:g} and {keys[i].time:g} fall on the "
                             "same tick (4800 per second)", join(join(f.at("keys"), i), "time"))
    rng = f.opt("range", None, vector, 2, "a range [start, end] of 2 numbers")
    return KeyedCurve(ctype, keys, f.opt("ort_before", "constant", choice, ORT_TYPES),
                      f.opt("ort_after", "constant", choice, ORT_TYPES), rng)


# 3ds Max reports a tangent length of -1 where a key has no neighbour on that side (MAXScript's
# Bezier key inTangentLength of the first key, outTangentLength of the last): that handle takes
# part in no segment, so the value is accepted there, and only there, and ignored.
NO_NEIGHBOUR = -1.0


def _key(ctype, v, ptr, ctx, first=False, last=False):
    f = Fields(v, ptr, ctx, KEY_FIELDS[ctype], "a key object")
    f.need("time", "value")
    time, value = f.req("time", number), f.req("value", number)
    if ctype == "linear":
        return LinearKey(time, value)
    if ctype == "tcb":
        return TCBKey(time, value, f.opt("tension", 25.0, number), f.opt("continuity", 25.0, number),
                      f.opt("bias", 25.0, number), f.opt("ease_to", 0.0, number),
                      f.opt("ease_from", 0.0, number))
    lengths = []
    for key, end in (("in_tangent_length", first), ("out_tangent_length", last)):
        length = f.opt(key, None, number)
        if length is not None and length < 0:
            if end and length == NO_NEIGHBOUR:
                length = None  # the handle toward a key that does not exist: unused
            else:
                raise SceneError(f"expected a tangent length >= 0, got {length:g} (3ds Max's -1, "
                                 "'no neighbouring key', is accepted only on the first key's in "
                                 "side and the last key's out side)", f.at(key))
        lengths.append(length)
    return BezierKey(time, value, f.opt("in_tangent", None, number),
                     f.opt("out_tangent", None, number),
                     f.opt("in_tangent_type", "auto", choice, TANGENT_TYPES),
                     f.opt("out_tangent_type", "auto", choice, TANGENT_TYPES),
                     lengths[0], lengths[1], f.opt("free_handle", False, boolean),
                     f.opt("constant_velocity", False, boolean))


# --- shapes ---------------------------------------------------------------------------------------

def _knot(v, ptr, ctx):
    f = Fields(v, ptr, ctx, ("point", "in", "out", "segment", "type"), "a knot object")
    point = f.req("point", vector, 3)
    return Knot(point, f.opt("in", point, vector, 3), f.opt("out", point, vector, 3),
                f.opt("segment", "curve", choice, ("curve", "line")),
                f.opt("type", None, choice, ("corner", "smooth", "bezier", "bezier_corner")))


def _spline(v, ptr, ctx):
    f = Fields(v, ptr, ctx, ("closed", "knots"), "a spline object")
    closed = f.opt("closed", False, boolean)
    knots = f.req("knots", arr, "an array of knots", 1, ctx.limits.max_knots, "knot")
    built = [_guard(ctx, _knot, k, join(f.at("knots"), i), ctx) for i, k in enumerate(knots)]
    if any(k is None for k in built):  # validate mode: each bad knot was reported on its own
        raise Consequence("a knot has problems", f.at("knots"))
    return Spline(tuple(built), closed)


def _transform(v, ptr, ctx):
    if isinstance(v, dict):
        f = Fields(v, ptr, ctx, ("type", "start", "step", "matrices"))
        f.req("type", choice, ("sampled",))
        mats = f.req("matrices", arr, "an array of Matrix3", 1, ctx.limits.max_keys, "matrix")
        return SampledMatrices(f.req("start", number), f.req("step", positive),
                               tuple(matrix3(m, join(f.at("matrices"), i)) for i, m in enumerate(mats)))
    return matrix3(v, ptr)


def _shape(v, ptr, ctx):
    f = Fields(v, ptr, ctx, ("name", "transform", "splines"), "a shape object")
    name = f.req("name", string)
    splines = f.req("splines", arr, "an array of splines", 1, None, "spline")
    return Shape(name, tuple(_spline(s, join(f.at("splines"), i), ctx) for i, s in enumerate(splines)),
                 f.opt("transform", IDENTITY_MATRIX3, _transform, ctx))


# --- objects --------------------------------------------------------------------------------------

def _axis(v, ptr):
    if isinstance(v, int) and not isinstance(v, bool) and 0 <= v <= 2:
        return v
    if isinstance(v, float) and v in (0.0, 1.0, 2.0):  # JSON's 0.0 is the number 0 (and -0.0)
        return int(v)
    if isinstance(v, str) and v in AXES:
        return AXES.index(v)
    got = repr(v) if isinstance(v, (str, int)) and not isinstance(v, bool) else type_name(v)
    raise SceneError(f'expected "x", "y", "z" or 0, 1, 2, got {got}', ptr)


PC_FIELDS = ("paths", "percent", "follow", "bank", "bank_amount", "smoothness",
             "allow_upside_down", "constant_velocity", "loop", "relative", "relative_offset",
             "axis", "flip")


def _path_constraint(v, ptr, ctx, tb, shapes: Dict[str, Shape], time: Time):
    f = Fields(v, ptr, ctx, PC_FIELDS, "a path_constraint object")
    raw = f.req("paths", arr, "an array of paths", 1, None, "path")
    paths = [_guard(ctx, _path_target, p, join(f.at("paths"), i), ctx, tb, shapes)
             for i, p in enumerate(raw)]
    default_percent: Curve
    if time.start == time.end or tb.to_ticks(time.start) == tb.to_ticks(time.end):
        # section 2: the default percent curve of an empty range (also one within a tick)
        default_percent = ConstantCurve(0.0)
    else:
        default_percent = KeyedCurve("linear", (LinearKey(time.start, 0.0), LinearKey(time.end, 100.0)))
    percent = f.opt("percent", default_percent, curve, ctx, tb)
    fields = dict(
        follow=f.opt("follow", False, boolean), bank=f.opt("bank", False, boolean),
        bank_amount=f.opt("bank_amount", ConstantCurve(0.5), curve, ctx, tb),
        smoothness=f.opt("smoothness", ConstantCurve(0.5), curve, ctx, tb),
        allow_upside_down=f.opt("allow_upside_down", False, boolean),
        constant_velocity=f.opt("constant_velocity", True, boolean),
        loop=f.opt("loop", True, boolean), relative=f.opt("relative", False, boolean),
        relative_offset=f.opt("relative_offset", (0.0, 0.0, 0.0), vector, 3),
        axis=f.opt("axis", 0, _axis), flip=f.opt("flip", False, boolean))
    if any(p is None for p in paths):  # validate mode: each bad path was reported on its own
        raise Consequence("a path has problems", f.at("paths"))
    return PathConstraint(tuple(paths), percent, **fields)


def _path_target(p, pp, ctx, tb, shapes):
    pf = Fields(p, pp, ctx, ("shape", "weight"), "a path object")
    shape = pf.req("shape", string)
    weight = pf.opt("weight", ConstantCurve(50.0), curve, ctx, tb)
    if shape not in shapes:
        if shape in ctx.failed_names:  # that shape has problems of its own, reported already
            raise Consequence(f"shape {shape!r} has problems", pf.at("shape"))
        names = ", ".join(shapes) if shapes else "none"
        raise SceneError(f"no shape named {shape!r} (shapes: {names})", pf.at("shape"))
    return PathTarget(shape, weight)


def _quaternion(v, ptr):
    q = vector(v, ptr, 4, "a quaternion [x, y, z, w]")
    if sum(c * c for c in q) < 1e-12:
        raise SceneError("expected a non-zero quaternion [x, y, z, w]", ptr)
    return q


def _reference(v, ptr, ctx):
    f = Fields(v, ptr, ctx, ("times", "transforms"), "a reference object")
    times = f.req("times", arr, "an array of times", 1, ctx.limits.max_keys, "time")
    mats = f.req("transforms", arr, "an array of Matrix3", 1, ctx.limits.max_keys, "transform")
    if len(times) != len(mats):
        raise SceneError(f"expected as many transforms as times ({len(times)}), got {len(mats)}",
                         f.at("transforms"))
    return Reference(tuple(number(t, join(f.at("times"), i)) for i, t in enumerate(times)),
                     tuple(matrix3(m, join(f.at("transforms"), i)) for i, m in enumerate(mats)))


V2_OBJECT_FIELDS = ("parent", "camera", "prim_path", "gltf_node")
V3_OBJECT_FIELDS = ("position_list", "position", "rotation_list", "look_at", "inherit")
OBJECT_FIELDS = ("name", "path_constraint", "local_rotation", "local_scale", "base_position",
                 "reference") + V2_OBJECT_FIELDS + V3_OBJECT_FIELDS


def _needs_v2(f: "Fields", ctx: BuildContext, keys) -> None:
    """Version 2 fields in a version 1 file are an error (scene-format.md, version 2)."""
    if ctx.version >= 2:
        return
    for k in keys:
        if k in f.d:
            raise SceneError(f"field {k!r} needs format version 2 (declare \"maxpath\": 2)", f.at(k))


def _sampled(v, ptr, ctx, key: str, item, what: str):
    """{"type": "sampled", "start", "step", key: [items]} (version 2 local tracks)."""
    f = Fields(v, ptr, ctx, ("type", "start", "step", key))
    f.req("type", choice, ("sampled",))
    raw = f.req(key, arr, f"an array of {what}", 1, ctx.limits.max_keys, what.rstrip("s"))
    return f.req("start", number), f.req("step", positive), tuple(
        item(x, join(f.at(key), i)) for i, x in enumerate(raw))


def _local_rotation(v, ptr, ctx):
    if isinstance(v, dict):
        if ctx.version < 2:
            raise SceneError("a sampled local_rotation needs format version 2 (declare \"maxpath\": 2)", ptr)
        return SampledQuaternions(*_sampled(v, ptr, ctx, "quaternions", _quaternion, "quaternions"))
    return _quaternion(v, ptr)


def _vector3(v, ptr):
    return vector(v, ptr, 3)


def _local_scale(v, ptr, ctx):
    if isinstance(v, dict):
        if ctx.version < 2:
            raise SceneError("a sampled local_scale needs format version 2 (declare \"maxpath\": 2)", ptr)
        return SampledVectors(*_sampled(v, ptr, ctx, "vectors", _vector3, "vectors"))
    return vector(v, ptr, 3)


CAMERA_FIELDS = ("fov", "fov_type", "aspect", "film_width_mm", "near", "far", "target_distance")


def _fov_values(c: Curve):
    if isinstance(c, ConstantCurve):
        return [c.value]
    if isinstance(c, SampledCurve):
        return list(c.values)
    return [k.value for k in c.keys]


def _camera(v, ptr, ctx, tb):
    f = Fields(v, ptr, ctx, CAMERA_FIELDS, "a camera object")
    fov = f.opt("fov", ConstantCurve(45.0), curve, ctx, tb)
    for value in _fov_values(fov):
        if not 0.0 < value < 180.0:
            raise SceneError(f"expected a field of view between 0 and 180 degrees (exclusive), "
                             f"got {value:g}", f.at("fov"))
    near = f.opt("near", None, within(0.0, MAX_MAGNITUDE, "a number >= 0"))
    far = f.opt("far", None, positive)
    if (near is None) != (far is None):
        raise SceneError("near and far go together (3ds Max's manual clipping planes)",
                         f.at("far" if far is None else "near"))
    if near is not None and near >= far:
        raise SceneError(f"near ({near:g}) must be less than far ({far:g})", f.at("near"))
    # maxpath rules: beyond these, the outputs' lenses overflow (a focal length, an aperture)
    return Camera(fov, f.opt("fov_type", "horizontal", choice, FOV_TYPES),
                  f.opt("aspect", 1.3333333, within(1e-6, 1e6, "an aspect from 1e-6 to 1e6")),
                  f.opt("film_width_mm", 36.0, within(1e-3, 1e6, "a film width from 0.001 to 1e6 mm")),
                  near, far, f.opt("target_distance", None, positive))


PRIM_PATH = re.compile(r"(/[^/]+)+")  # the schema's pattern too


def _prim_path(v, ptr):
    text = string(v, ptr, "an absolute USD prim path")
    if not PRIM_PATH.fullmatch(text):
        raise SceneError(f"expected an absolute USD prim path such as /World/Car, got {text!r}", ptr)
    return text


# --- version 3: the rig around the constraint (scene-format.md "Version 3") -------------------

def _needs_v3(f: "Fields", ctx: BuildContext, keys) -> None:
    """Version 3 fields in an older file are an error."""
    if ctx.version >= 3:
        return
    for k in keys:
        if k in f.d:
            raise SceneError(f"field {k!r} needs format version 3 (declare \"maxpath\": 3)", f.at(k))


def _booleans3(v, ptr):
    if not isinstance(v, list) or len(v) != 3 or not all(isinstance(b, bool) for b in v):
        got = f"{len(v)} items" if isinstance(v, list) else type_name(v)
        raise SceneError(f"expected three booleans [x, y, z], got {got}", ptr)
    return tuple(v)


def _inherit(v, ptr, ctx):
    f = Fields(v, ptr, ctx, ("move", "rotate", "scale"), "an inherit object")
    return Inherit(*(f.opt(k, (True, True, True), _booleans3) for k in ("move", "rotate", "scale")))


VECTOR_SOURCE_FIELDS = ("type", "start", "step", "vectors", "x", "y", "z")


def _vector_source(v, ptr, ctx, tb):
    """[x, y, z], sampled vectors, or {"type": "xyz", "x": Curve, ...} (scene-format.md)."""
    if isinstance(v, dict):
        kind = v.get("type")
        if kind == "xyz":
            f = Fields(v, ptr, ctx, ("type", "x", "y", "z"), "an xyz position")
            return VectorCurves(*(f.opt(k, ConstantCurve(0.0), curve, ctx, tb) for k in "xyz"))
        if kind != "sampled":
            got = repr(kind) if isinstance(kind, str) else type_name(kind)
            raise SceneError(f"expected a type of \"sampled\" or \"xyz\", got {got}",
                             join(ptr, "type") if "type" in v else ptr)
        return SampledVectors(*_sampled(v, ptr, ctx, "vectors", _vector3, "vectors"))
    return vector(v, ptr, 3, "[x, y, z], sampled vectors or an xyz position")


def _position_value(v, ptr, ctx, tb, shapes, time):
    return PositionValue(_vector_source(v, ptr, ctx, tb))


LAYER_FIELDS = ("weight", "name")


def _position_layer(v, ptr, ctx, tb, shapes, time):
    f = Fields(v, ptr, ctx, LAYER_FIELDS + ("base_position", "path_constraint", "position"),
               "a position layer")
    given = [k for k in ("path_constraint", "position") if k in f.d]
    if len(given) != 1:
        raise SceneError("a position layer holds exactly one of 'path_constraint' and 'position'"
                         + (", got both" if len(given) == 2 else ""), ptr)
    if given[0] == "path_constraint":
        controller = f.req("path_constraint", _path_constraint, ctx, tb, shapes, time)
        base = f.opt("base_position", None, vector, 3)
        if base is not None:
            controller = replace(controller, base_position=base)
    else:
        if "base_position" in f.d:
            raise SceneError("base_position goes with a path_constraint layer", f.at("base_position"))
        controller = f.req("position", _position_value, ctx, tb, shapes, time)
    return PositionLayer(controller, f.opt("weight", ConstantCurve(100.0), curve, ctx, tb),
                         f.opt("name", None, string))


def _position_list(v, ptr, ctx, tb, shapes, time):
    f = Fields(v, ptr, ctx, ("average", "layers"), "a position_list object")
    raw = f.req("layers", arr, "an array of layers", 1, ctx.limits.max_keys, "layer")
    layers = [_guard(ctx, _position_layer, x, join(f.at("layers"), i), ctx, tb, shapes, time)
              for i, x in enumerate(raw)]
    if any(x is None for x in layers):
        raise Consequence("a layer has problems", f.at("layers"))
    return PositionList(tuple(layers), f.opt("average", False, boolean))


UP_CONTROLS = ("axis_alignment", "look_at")
LOOK_AT_FIELDS = ("targets", "target_axis", "target_axis_flip", "upnode", "up_control", "upnode_axis",
                  "source_up_axis", "source_up_axis_flip", "relative", "relative_offset",
                  "orientation_offset")


def _look_at_target(v, ptr, ctx, tb):
    f = Fields(v, ptr, ctx, ("node", "weight"), "a target object")
    return LookAtTarget(f.req("node", string, "a node's or object's name"),
                        f.opt("weight", ConstantCurve(50.0), curve, ctx, tb))


def _look_at(v, ptr, ctx, tb, shapes=None, time=None):
    f = Fields(v, ptr, ctx, LOOK_AT_FIELDS, "a look_at object")
    raw = f.req("targets", arr, "an array of targets", 1, ctx.limits.max_keys, "target")
    targets = tuple(_look_at_target(t, join(f.at("targets"), i), ctx, tb) for i, t in enumerate(raw))
    seen: Dict[str, int] = {}
    for i, t in enumerate(targets):
        if t.node in seen:
            raise SceneError(f"{t.node!r} is a target twice (also at {f.at('targets')}/{seen[t.node]}): "
                             "3ds Max refuses that", join(join(f.at("targets"), i), "node"))
        seen[t.node] = i
    return LookAt(targets, f.opt("target_axis", 0, _axis), f.opt("target_axis_flip", False, boolean),
                  f.opt("upnode", None, string, "a node's or object's name"),
                  f.opt("up_control", "axis_alignment", choice, UP_CONTROLS),
                  f.opt("upnode_axis", 2, _axis), f.opt("source_up_axis", 2, _axis),
                  f.opt("source_up_axis_flip", False, boolean), f.opt("relative", False, boolean),
                  f.opt("relative_offset", IDENTITY_QUAT, _quaternion),
                  f.opt("orientation_offset", IDENTITY_QUAT, _quaternion))


def _rotation_layer(v, ptr, ctx, tb, shapes, time):
    f = Fields(v, ptr, ctx, LAYER_FIELDS + ("rotation", "look_at"), "a rotation layer")
    given = [k for k in ("rotation", "look_at") if k in f.d]
    if len(given) != 1:
        raise SceneError("a rotation layer holds exactly one of 'rotation' and 'look_at'"
                         + (", got both" if len(given) == 2 else ""), ptr)
    if given[0] == "rotation":
        controller = RotationValue(f.req("rotation", _local_rotation, ctx))
    else:
        controller = f.req("look_at", _look_at, ctx, tb)
    return RotationLayer(controller, f.opt("weight", ConstantCurve(100.0), curve, ctx, tb),
                         f.opt("name", None, string))


def _rotation_list(v, ptr, ctx, tb, shapes, time):
    f = Fields(v, ptr, ctx, ("average", "layers"), "a rotation_list object")
    raw = f.req("layers", arr, "an array of layers", 1, ctx.limits.max_keys, "layer")
    layers = [_guard(ctx, _rotation_layer, x, join(f.at("layers"), i), ctx, tb, shapes, time)
              for i, x in enumerate(raw)]
    if any(x is None for x in layers):
        raise Consequence("a layer has problems", f.at("layers"))
    return RotationList(tuple(layers), f.opt("average", False, boolean))


LOOK_AT_CONTROLLER_FIELDS = ("target", "axis", "flip", "use_target_as_up", "roll", "position", "scale")


def _look_at_controller(v, ptr, ctx, tb):
    f = Fields(v, ptr, ctx, LOOK_AT_CONTROLLER_FIELDS, "a look_at_controller object")
    return LookAtController(f.req("target", string, "a node's or object's name"),
                            f.opt("axis", 2, _axis), f.opt("flip", False, boolean),
                            f.opt("use_target_as_up", False, boolean),
                            f.opt("roll", ConstantCurve(0.0), curve, ctx, tb),
                            f.opt("position", (0.0, 0.0, 0.0), _vector_source, ctx, tb),
                            f.opt("scale", (1.0, 1.0, 1.0), _local_scale, ctx))


def _rotation_value(v, ptr, ctx, tb, shapes, time):
    return RotationValue(_local_rotation(v, ptr, ctx))


# The position and rotation controllers an object can have, by the field that holds each (one
# builder per controller kind; scene-format.md). A new kind is one entry here and one module in
# maxpath.controllers.
POSITION_CONTROLLERS: Dict[str, Callable] = {"path_constraint": _path_constraint,
                                             "position_list": _position_list,
                                             "position": _position_value}
ROTATION_CONTROLLERS: Dict[str, Callable] = {"local_rotation": _rotation_value,
                                             "rotation_list": _rotation_list, "look_at": _look_at}


def _controller(f: "Fields", table: Dict[str, Callable], required: bool, default, *args):
    """The one controller field of ``table`` the object has, built by its kind's builder."""
    given = [k for k in table if k in f.d]
    if len(given) > 1:
        raise SceneError(f"{' and '.join(f.ctx.name(k) for k in given)} exclude each other (an object "
                         "has one controller of each kind)", f.at(given[1]))
    if not given:
        if required:
            if f.ctx.version < 3:
                raise SceneError(f"missing required field {f.ctx.name(next(iter(table)))}", f.ptr)
            raise SceneError("missing the position controller (one of "
                             f"{', '.join(f.ctx.name(k) for k in table)})", f.ptr)
        return default
    key = given[0]
    return f.req(key, table[key], *args) if required else f.opt(key, default, table[key], *args)


def _object(v, ptr, ctx, tb, shapes, time):
    f = Fields(v, ptr, ctx, OBJECT_FIELDS, "an object")
    _needs_v2(f, ctx, V2_OBJECT_FIELDS)
    _needs_v3(f, ctx, V3_OBJECT_FIELDS)
    name = f.req("name", string)
    position = _controller(f, POSITION_CONTROLLERS, True, None, ctx, tb, shapes, time)
    rotation = _controller(f, ROTATION_CONTROLLERS, False, RotationValue(), ctx, tb, shapes, time)
    base = f.opt("base_position", None, vector, 3)
    if base is not None:
        if not isinstance(position, PathConstraint):
            raise SceneError("base_position belongs to the object's own path_constraint (a list's "
                             "path layers have their own)", f.at("base_position"))
        position = replace(position, base_position=base)  # the path constraint's own (section 5)
    inherit = f.opt("inherit", INHERIT_ALL, _inherit, ctx)
    if isinstance(position, PositionList) and not inherit.everything:
        raise SceneError("an object whose position controller is a Position List must inherit every "
                         "axis (semantics 12.4: maxpath does not filter its parent)", f.at("inherit"))
    return SceneObject(
        name, position, rotation,
        local_scale=f.opt("local_scale", (1.0, 1.0, 1.0), _local_scale, ctx),
        reference=f.opt("reference", None, _reference, ctx),
        parent=f.opt("parent", None, string, "a node's name"),
        camera=f.opt("camera", None, _camera, ctx, tb),
        prim_path=f.opt("prim_path", None, _prim_path),
        gltf_node=f.opt("gltf_node", None, gltf_node),
        inherit=inherit)


V3_NODE_FIELDS = ("local_transform", "look_at_controller", "inherit", "reference")
NODE_FIELDS = ("name", "parent", "transform", "camera", "prim_path", "gltf_node") + V3_NODE_FIELDS


def _node(v, ptr, ctx, tb):
    f = Fields(v, ptr, ctx, NODE_FIELDS, "a node object")
    _needs_v3(f, ctx, V3_NODE_FIELDS)
    given = [k for k in ("transform", "local_transform", "look_at_controller") if k in f.d]
    if len(given) > 1:
        raise SceneError(f"{' and '.join(repr(k) for k in given)} exclude each other (a node's world "
                         "is given, or computed from a local transform or a LookAt controller)",
                         f.at(given[1]))
    if "inherit" in f.d and "local_transform" not in f.d:
        raise SceneError("inherit goes with a local_transform (a look_at_controller node inherits "
                         "everything: semantics 12.4)", f.at("inherit"))
    return Node(f.req("name", string), f.opt("parent", None, string, "a node's name"),
                f.opt("transform", IDENTITY_MATRIX3, _transform, ctx),
                f.opt("camera", None, _camera, ctx, tb), f.opt("prim_path", None, _prim_path),
                f.opt("gltf_node", None, gltf_node),
                local_transform=f.opt("local_transform", None, _transform, ctx),
                look_at_controller=f.opt("look_at_controller", None, _look_at_controller, ctx, tb),
                inherit=f.opt("inherit", INHERIT_ALL, _inherit, ctx),
                reference=f.opt("reference", None, _reference, ctx))


def _dependencies(item) -> List[Tuple[str, str]]:
    """(field, name) of every entity an item's evaluation reads besides its parent (section 13):
    look-at targets and upnodes, a legacy look-at's target."""
    out: List[Tuple[str, str]] = []
    looks = []
    if isinstance(item, SceneObject):
        if isinstance(item.rotation, LookAt):
            looks.append(("look_at", item.rotation))
        elif isinstance(item.rotation, RotationList):
            looks += [(f"rotation_list/layers/{i}/look_at", layer.controller)
                      for i, layer in enumerate(item.rotation.layers) if isinstance(layer.controller, LookAt)]
    elif item.look_at_controller is not None:
        out.append(("look_at_controller/target", item.look_at_controller.target))
    for where, la in looks:
        out += [(f"{where}/targets/{i}/node", t.node) for i, t in enumerate(la.targets)]
        if la.upnode is not None:
            out.append((f"{where}/upnode", la.upnode))
    return out


CYCLE_SHOWN = 12  # members of a cycle named in its error (a 100,000-node cycle is not one line of 1 MB)


def _cycle_text(cycle: List[str]) -> str:
    if len(cycle) <= CYCLE_SHOWN + 1:
        return " -> ".join(cycle)
    return " -> ".join(cycle[:CYCLE_SHOWN // 2]) + f" -> ... ({len(cycle) - CYCLE_SHOWN} more) -> " \
        + " -> ".join(cycle[-CYCLE_SHOWN // 2:])


def _hierarchy(nodes, objects, ptr_nodes: str, ptr_objects: str, version: int = 2,
               max_depth: int = 1000):
    """Parents and the other dependencies name nodes or (version 3) objects, names are shared by
    nodes and objects, the parent links form a forest no deeper than ``max_depth`` levels and the
    dependencies have no cycle (semantics 13). Linear in the number of items, however they are
    ordered in the file."""
    _unique(nodes, ptr_nodes, "node")
    by_name = {n.name: i for i, n in enumerate(nodes) if n is not None}
    object_names = {}
    for i, o in enumerate(objects):
        if o is not None and o.name in by_name:
            raise SceneError(f"{o.name!r} names both a node and an object (they share one namespace)",
                             join(join(ptr_objects, i), "name"))
        if o is not None:
            object_names[o.name] = i
    known = ", ".join(sorted(by_name)[:CYCLE_SHOWN]) + (", ..." if len(by_name) > CYCLE_SHOWN else "")
    items = [(n, join(ptr_nodes, i)) for i, n in enumerate(nodes) if n is not None] \
        + [(o, join(ptr_objects, i)) for i, o in enumerate(objects) if o is not None]
    ptr_of = {item.name: ptr for item, ptr in items}

    def check_name(owner, name, at, what):
        if name in object_names:
            if version < 3:
                raise SceneError(f"{what} {name!r} is a constrained object: that needs format "
                                 "version 3 (declare \"maxpath\": 3)", at)
        elif name not in by_name:
            raise SceneError(f"no node or object named {name!r} (nodes: {known or 'none'})"
                             if version >= 3 else f"no node named {name!r} (nodes: {known or 'none'})", at)

    for item, ptr in items:
        if item.parent is not None:
            at = join(ptr, "parent")
            check_name(item.name, item.parent, at, "parent")
            if item.parent == item.name:
                raise SceneError(f"{item.name!r} is its own parent (a cycle)", at)
        for field_path, name in _dependencies(item):
            at = ptr + "/" + field_path
            check_name(item.name, name, at, "target")
            if name == item.name:
                raise SceneError(f"{item.name!r} looks at itself (3ds Max refuses that)", at)
    # cycles: along parents only (a forest), then along every dependency (section 13)
    for deps_of, what in ((lambda it: [it.parent] if it.parent else [], "the parent links form a cycle"),
                          (lambda it: ([it.parent] if it.parent else []) + [n for _, n in _dependencies(it)],
                           "the dependencies (parents, look-at targets, upnodes) form a cycle")):
        item_of = {item.name: item for item, _ in items}
        state: Dict[str, int] = {}
        for start, _ in items:
            if start.name in state:
                continue
            stack = [(start.name, iter(deps_of(start)))]
            path = [start.name]
            state[start.name] = 1
            while stack:
                name, it = stack[-1]
                nxt = next(it, None)
                if nxt is None:
                    state[name] = 2
                    stack.pop()
                    path.pop()
                    continue
                if nxt not in item_of:
                    continue
                if state.get(nxt) == 1:
                    cycle = path[path.index(nxt):] + [nxt]
                    first = item_of[cycle[0]]
                    field = "parent" if first.parent == cycle[1] else next(
                        fp for fp, n in _dependencies(first) if n == cycle[1])
                    raise SceneError(f"{what}: {_cycle_text(cycle)}", ptr_of[cycle[0]] + "/" + field)
                if nxt not in state:
                    state[nxt] = 1
                    path.append(nxt)
                    stack.append((nxt, iter(deps_of(item_of[nxt]))))
    # depth: levels of parents, memoized along each chain (no cycle is left)
    depth: Dict[str, int] = {}
    parent_of = {item.name: item.parent for item, _ in items}
    for item, ptr in items:
        chain = []
        up: Optional[str] = item.name
        while up is not None and up not in depth and up in parent_of:
            chain.append(up)
            up = parent_of[up]
        base = depth.get(up, -1) if up is not None else -1
        for k, member in enumerate(reversed(chain)):
            depth[member] = base + 1 + k
        if depth[item.name] > max_depth:
            raise SceneError(f"{item.name!r} is {depth[item.name]:,} levels of parents deep, over the "
                             f"limit of {max_depth:,} (raise it with --max-depth: USD and glTF tools "
                             "slow down sharply on deeper chains)", ptr + "/parent")


# --- root -----------------------------------------------------------------------------------------

SOURCE_FIELDS = ("application", "file", "exported", "exporter")
ROOT_FIELDS = ("maxpath", "source", "units", "time", "shapes", "objects", "nodes")
VERSIONS = (1, 2, 3)


def _unique(items, ptr, kind):
    """Names must be unique; ``items`` holds None where an item failed to build."""
    seen: Dict[str, int] = {}
    for i, it in enumerate(items):
        if it is None:
            continue
        if it.name in seen:
            raise SceneError(f"duplicate {kind} name {it.name!r} (also at {ptr}/{seen[it.name]})",
                             join(join(ptr, i), "name"))
        seen[it.name] = i


def _guard(ctx: BuildContext, fn, *args):
    """Run one item's build; in validate mode record its error and go on (None returned)."""
    if ctx.collect is None:
        return fn(*args)
    try:
        return fn(*args)
    except Consequence:
        return None
    except SceneError as e:
        ctx.collect.append(e)
        return None


def build_scene(tree: Any, ctx: BuildContext, file: Optional[str] = None) -> Scene:
    f = Fields(tree, "", ctx, ROOT_FIELDS, "an object at the root")
    if "maxpath" not in f.d:
        raise SceneError("missing required field 'maxpath' (the format version, 1, 2 or 3): is this "
                         "a maxpath scene?", "")
    version = f.d["maxpath"]
    if isinstance(version, bool) or version not in VERSIONS:
        raise SceneError(f"unsupported format version {version!r} (this maxpath reads versions 1, 2 "
                         "and 3)", f.at("maxpath"))
    ctx.version = int(version)
    _needs_v2(f, ctx, ("nodes",))
    source = f.opt("source", {}, obj)
    for key in SOURCE_FIELDS:  # free-form, but the documented fields are text
        if key in source:
            string(source[key], join(f.at("source"), key))
    if "warnings" in source:  # the exporter's summary: a list of text
        if not isinstance(source["warnings"], list):
            raise SceneError("expected a list of strings (the exporter's warnings)",
                             join(f.at("source"), "warnings"))
        for i, w in enumerate(source["warnings"]):
            string(w, join(join(f.at("source"), "warnings"), str(i)))
    units = f.opt("units", {}, obj)
    uf = Fields(units, f.at("units"), ctx, ("meters_per_unit",))
    meters = uf.opt("meters_per_unit", 0.0254, within(1e-9, 1e6, "a number from 1e-9 to 1e6"))
    tf = Fields(f.opt("time", {}, obj), f.at("time"), ctx, ("fps", "start", "end", "unit"))
    unit = tf.opt("unit", "frame", choice, ("frame", "tick"))
    fps = tf.opt("fps", 30.0, within(1e-3, 1e6, "a frame rate from 0.001 to 1e6"))
    time = Time(fps, tf.opt("start", 0.0, number),
                tf.opt("end", 100.0, number), unit)
    if time.start > time.end:
        raise SceneError(f"time.start ({time.start:g}) is after time.end ({time.end:g})", f.at("time"))
    tb = Timebase(time.fps, time.unit)

    raw_shapes = f.req("shapes", arr, "an array of shapes", 1, None, "shape")
    shapes = [_guard(ctx, _shape, s, join(f.at("shapes"), i), ctx) for i, s in enumerate(raw_shapes)]
    _guard(ctx, _unique, shapes, f.at("shapes"), "shape")
    good_shapes = [s for s in shapes if s is not None]
    ctx.failed_names = {raw.get("name") for raw, built in zip(raw_shapes, shapes, strict=True)
                        if built is None and isinstance(raw, dict) and isinstance(raw.get("name"), str)}
    by_name = {s.name: s for s in good_shapes}
    raw_objects = f.req("objects", arr, "an array of objects", 1, ctx.limits.max_objects, "object")
    objects = [_guard(ctx, _object, o, join(f.at("objects"), i), ctx, tb, by_name, time)
               for i, o in enumerate(raw_objects)]
    _guard(ctx, _unique, objects, f.at("objects"), "object")
    raw_nodes = f.opt("nodes", [], arr, "an array of nodes", 0, ctx.limits.max_objects, "node")
    nodes = [_guard(ctx, _node, n, join(f.at("nodes"), i), ctx, tb) for i, n in enumerate(raw_nodes)]
    _guard(ctx, _hierarchy, nodes, objects, f.at("nodes"), f.at("objects"), ctx.version,
           ctx.limits.max_depth)
    good_objects = [o for o in objects if o is not None]
    good_nodes = [n for n in nodes if n is not None]
    return Scene(tuple(good_shapes), tuple(good_objects), Units(meters), time, dict(source),
                 ctx.version, file, tuple(good_nodes))
