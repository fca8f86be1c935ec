"""Shapes (scene-format.md "Shapes"): splines of knots, and a transform, static or sampled, as shapes
and nodes hold one."""
from __future__ import annotations


from ...model import IDENTITY_MATRIX3, Knot, SampledMatrices, Shape, Spline
from .fields import (Consequence, Fields, arr, boolean, choice, guard, join, matrix3, number, positive,
                     string, vector)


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
    built = [guard(ctx, _knot, k, join(f.at("knots"), i), ctx) for i, k in enumerate(knots)]
    if any(k is None for k in built):  # validate mode: each bad knot was reported on its own
        raise Consequence("a knot has problems", f.at("knots"))
    return Spline(tuple(built), closed)


def transform_value(v, ptr, ctx):
    if isinstance(v, dict):
        f = Fields(v, ptr, ctx, ("type", "start", "step", "matrices"))
        f.req("type", choice, ("sampled",))
        mats = f.req("matrices", arr, "an array of Matrix3", 1, ctx.limits.max_keys, "matrix")
        return SampledMatrices(f.req("start", number), f.req("step", positive),
                               tuple(matrix3(m, join(f.at("matrices"), i)) for i, m in enumerate(mats)))
    return matrix3(v, ptr)


def build_shape(v, ptr, ctx):
    f = Fields(v, ptr, ctx, ("name", "transform", "splines"), "a shape object")
    name = f.req("name", string)
    splines = f.req("splines", arr, "an array of splines", 1, None, "spline")
    return Shape(name, tuple(_spline(s, join(f.at("splines"), i), ctx) for i, s in enumerate(splines)),
                 f.opt("transform", IDENTITY_MATRIX3, transform_value, ctx))
