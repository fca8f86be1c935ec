"""A deliberately plain, scalar implementation of semantics.md, written from the text alone.

It shares no code with maxpath's vectorized evaluator (only the model dataclasses, which mirror
scene-format.md) and uses plain Python floats and loops, so that the property tests comparing the
two catch mistakes in either.
"""
from __future__ import annotations

import math

from maxpath.model import (ConstantCurve, KeyedCurve, SampledCurve, SampledMatrices,
                           SampledQuaternions, SampledVectors)


# --- section 1 --------------------------------------------------------------------------------

def round_half_away(x):
    return math.floor(x + 0.5) if x >= 0 else -math.floor(-x + 0.5)


def tick_of(scene, t):
    """A time in the scene's unit, rounded to ticks."""
    tpf = 4800.0 / scene.time.fps
    return round_half_away(t if scene.time.unit == "tick" else t * tpf)


def exact_tick(scene, t):
    tpf = 4800.0 / scene.time.fps
    return t if scene.time.unit == "tick" else t * tpf


# --- vectors ----------------------------------------------------------------------------------

def add(a, b): return [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
def sub(a, b): return [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
def mul(a, s): return [a[0] * s, a[1] * s, a[2] * s]
def dot(a, b): return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
def length(a): return math.sqrt(dot(a, a))


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def unit(a):
    n = length(a)
    return [0.0, 0.0, 0.0] if n == 0 else [a[0] / n, a[1] / n, a[2] / n]


def transform_point(p, m):
    return [p[0] * m[0][c] + p[1] * m[1][c] + p[2] * m[2][c] + m[3][c] for c in range(3)]


def matmul3(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


# --- section 2: curves ------------------------------------------------------------------------

def hermite(s, v0, v1, m0, m1):
    h00 = 2 * s ** 3 - 3 * s ** 2 + 1
    h10 = s ** 3 - 2 * s ** 2 + s
    h01 = -2 * s ** 3 + 3 * s ** 2
    h11 = s ** 3 - s ** 2
    return h00 * v0 + h10 * m0 + h01 * v1 + h11 * m1


def bezier1(s, a, b, c, d):
    return (1 - s) ** 3 * a + 3 * (1 - s) ** 2 * s * b + 3 * (1 - s) * s ** 2 * c + s ** 3 * d


def solve_x(x, x1, x2):
    """Bisection only: slow and simple."""
    if x <= 0 or x >= 1:
        return min(max(x, 0.0), 1.0)
    lo, hi = 0.0, 1.0
    for _ in range(200):
        mid = (lo + hi) / 2
        if bezier1(mid, 0.0, x1, x2, 1.0) < x:
            lo = mid
        else:
            hi = mid
        if hi - lo < 1e-15:
            break
    return (lo + hi) / 2


def ease(s, a, b):
    if s == 0 or s == 1 or a + b == 0:
        return s
    if a + b > 1:
        total = a + b
        a, b = a / total, b / total
    k = 1.0 / (2.0 - a - b)
    if s < a:
        return k / a * s * s
    if s < 1 - b:
        return k * (2 * s - a)
    return 1 - k / b * (1 - s) ** 2


def key_ticks(scene, curve):
    return [tick_of(scene, k.time) for k in curve.keys]


def bracket(times, t):
    """(i, s) with times[i] <= t < times[i+1], s the fraction; t strictly inside the times."""
    i = 0
    while not (times[i] <= t < times[i + 1]):
        i += 1
    return i, (t - times[i]) / (times[i + 1] - times[i])


def inner_value(scene, curve, t):
    keys = curve.keys
    times = key_ticks(scene, curve)
    values = [k.value for k in keys]
    if t <= times[0]:
        return values[0]
    if t >= times[-1]:
        return values[-1]
    i, s = bracket(times, t)
    t0, t1 = times[i], times[i + 1]
    v0, v1 = values[i], values[i + 1]
    dt = t1 - t0
    if curve.type == "linear":
        return (1 - s) * v0 + s * v1
    if curve.type == "tcb":
        ds, dd = tcb_tangents(keys, times, values)
        se = ease(s, keys[i].ease_from / 50.0, keys[i + 1].ease_to / 50.0)
        return hermite(se, v0, v1, dd[i], ds[i + 1])
    # bezier
    tpf = 4800.0 / scene.time.fps
    k0, k1 = keys[i], keys[i + 1]
    if k0.out_tangent_type == "step" or k1.in_tangent_type == "step":
        return v0
    if k0.out_tangent_type == "linear":
        out0, a = (v1 - v0) / dt, 1 / 3
    else:
        out0 = missing_or_given(keys, times, values, i, "out", tpf)
        a = handle_length(k0.out_tangent_length, k0.free_handle, tpf, dt)
    if k1.in_tangent_type == "linear":
        in1, b = -(v1 - v0) / dt, 1 / 3
    else:
        in1 = missing_or_given(keys, times, values, i + 1, "in", tpf)
        b = handle_length(k1.in_tangent_length, k1.free_handle, tpf, dt)
    p1 = v0 + out0 * a * dt
    p2 = v1 + in1 * b * dt
    ss = solve_x(s, a, 1 - b)
    return bezier1(ss, v0, p1, p2, v1)


def handle_length(value, free, tpf, dt):
    if value is None:
        return 1 / 3
    frac = value * tpf / dt if free else value
    return min(max(frac, 0.0), 1.0)  # maxpath rule: X(s) stays monotone


def missing_or_given(keys, times, values, i, side, tpf):
    k = keys[i]
    given = k.out_tangent if side == "out" else k.in_tangent
    if given is not None:
        return given / tpf
    n = len(keys)
    if i == 0:
        slope = (values[1] - values[0]) / (times[1] - times[0])
    elif i == n - 1:
        slope = (values[-1] - values[-2]) / (times[-1] - times[-2])
    else:
        slope = (values[i + 1] - values[i - 1]) / (times[i + 1] - times[i - 1])
    ttype = k.out_tangent_type if side == "out" else k.in_tangent_type
    factor = {"flat": 0.0, "fast": 1.5, "slow": 0.5}.get(ttype, 1.0)
    slope *= factor
    return slope if side == "out" else -slope


def tcb_tangents(keys, times, values):
    n = len(keys)
    T = [(k.tension - 25) / 25 for k in keys]
    C = [(k.continuity - 25) / 25 for k in keys]
    B = [(k.bias - 25) / 25 for k in keys]
    ds = [0.0] * n
    dd = [0.0] * n
    if n == 2:
        dd[0] = (1 - T[0]) * (values[1] - values[0])
        ds[1] = (1 - T[1]) * (values[1] - values[0])
        return ds, dd
    for i in range(1, n - 1):
        fp = 2 * (times[i] - times[i - 1]) / (times[i + 1] - times[i - 1])
        fn = 2 * (times[i + 1] - times[i]) / (times[i + 1] - times[i - 1])
        c = abs(C[i])
        fp += c - c * fp
        fn += c - c * fn
        a = values[i] - values[i - 1]
        b = values[i + 1] - values[i]
        ds[i] = (1 - T[i]) / 2 * ((1 - C[i]) * (1 + B[i]) * fp * a + (1 + C[i]) * (1 - B[i]) * fp * b)
        dd[i] = (1 - T[i]) / 2 * ((1 + C[i]) * (1 + B[i]) * fn * a + (1 - C[i]) * (1 - B[i]) * fn * b)
    dd[0] = (1 - T[0]) / 2 * (3 * (values[1] - values[0]) - ds[1])
    ds[n - 1] = (1 - T[n - 1]) / 2 * (3 * (values[n - 1] - values[n - 2]) - dd[n - 2])
    return ds, dd


def curve_value(scene, curve, t):
    """Value at integer tick t."""
    if isinstance(curve, ConstantCurve):
        return curve.value
    if isinstance(curve, SampledCurve):
        vals = curve.values
        if len(vals) == 1:
            return vals[0]
        times = [exact_tick(scene, curve.start + i * curve.step) for i in range(len(vals))]
        if t <= times[0]:
            return vals[0]
        if t >= times[-1]:
            return vals[-1]
        i, s = bracket(times, t)
        return (1 - s) * vals[i] + s * vals[i + 1]
    assert isinstance(curve, KeyedCurve)
    if len(curve.keys) == 1:
        return curve.keys[0].value
    times = key_ticks(scene, curve)
    if curve.range is not None:
        S, E = tick_of(scene, curve.range[0]), tick_of(scene, curve.range[1])
    else:
        S, E = times[0], times[-1]
    L = E - S
    f = lambda x: inner_value(scene, curve, x)  # noqa: E731
    if S <= t <= E:
        return f(t)
    ort = curve.ort_before if t < S else curve.ort_after
    if L <= 0 or ort == "constant":
        return f(S) if t < S else f(E)
    n = math.floor((t - S) / L)
    phase = (t - S) - n * L  # mod with the sign of the divisor
    if ort in ("cycle", "loop"):
        return f(S + phase)
    if ort == "ping_pong":
        return f(S + (L - phase if n % 2 == 1 else phase))
    if ort == "relative_repeat":
        return f(S + phase) + n * (f(E) - f(S))
    if ort == "linear":
        if t > E:
            return f(E) + (f(E) - f(E - 1)) * (t - E)
        return f(S) + (f(S + 1) - f(S)) * (t - S)
    raise AssertionError(ort)


# --- section 3 --------------------------------------------------------------------------------

def fold(per, loop):
    if not loop:
        return min(max(per, 0.0), 1.0)
    if per > 1:
        per -= math.floor(per)
        if per == 0:
            per = 1.0
    if per < 0:
        per -= math.floor(per)
    return per


# --- section 4 --------------------------------------------------------------------------------

def segments(spline):
    knots = spline.knots
    n = len(knots) if spline.closed else len(knots) - 1
    segs = []
    for i in range(n):
        a = knots[i]
        b = knots[(i + 1) % len(knots)]
        segs.append((list(a.point), list(a.out), list(b.in_), list(b.point), a.segment == "line"))
    return segs


def seg_point(seg, s):
    p0, p1, p2, p3, line = seg
    if line:
        return add(p0, mul(sub(p3, p0), s))
    return [bezier1(s, p0[c], p1[c], p2[c], p3[c]) for c in range(3)]


_POLYLINES: dict = {}  # id(spline) -> (spline, polylines, piece lengths, total): built once


def polylines(spline, segs):
    """The constant-velocity polyline of each segment (101 points) and its 100 piece lengths;
    remembered per spline (the same spline is looked up ten times a frame)."""
    hit = _POLYLINES.get(id(spline))
    if hit is not None and hit[0] is spline:
        return hit[1:]
    polys = [[seg_point(seg, j / 100) for j in range(101)] for seg in segs]
    lens = [[length(sub(p[j + 1], p[j])) for j in range(100)] for p in polys]
    total = sum(sum(l) for l in lens)
    if len(_POLYLINES) > 512:
        _POLYLINES.clear()
    _POLYLINES[id(spline)] = (spline, polys, lens, total)
    return polys, lens, total


def spline_point(spline, u, cv):
    if spline.closed:
        if u < 0 or u > 1:
            u = u % 1.0
    else:
        u = min(max(u, 0.0), 1.0)
    segs = segments(spline)
    if not segs:
        return list(spline.knots[0].point)
    n = len(segs)
    if not cv:
        x = u * n
        k = min(int(math.floor(x)), n - 1)
        return seg_point(segs[k], x - k)
    polys, lens, total = polylines(spline, segs)
    if total <= 0:
        return list(spline.knots[0].point)
    if u >= 1:
        return list(spline.knots[0].point if spline.closed else spline.knots[-1].point)
    remaining = u * total
    for k in range(n):
        for j in range(100):
            piece = lens[k][j]
            if remaining < piece:
                f = remaining / piece
                return add(mul(polys[k][j], 1 - f), mul(polys[k][j + 1], f))
            remaining -= piece
    return polys[-1][100]


def matrix_samples(scene, tr):
    """(the one matrix, None, None) of a static or single-sample transform, else (None, the
    samples, their exact tick times) (scene-format.md: sampled matrices)."""
    if not isinstance(tr, SampledMatrices):
        return [list(r) for r in tr], None, None
    if len(tr.matrices) == 1:
        return [list(r) for r in tr.matrices[0]], None, None
    return None, tr.matrices, [exact_tick(scene, tr.start + i * tr.step) for i in range(len(tr.matrices))]


def shape_matrix(scene, shape, t):
    fixed, mats, times = matrix_samples(scene, shape.transform)
    if fixed is not None:
        return fixed
    if t <= times[0]:
        return [list(r) for r in mats[0]]
    if t >= times[-1]:
        return [list(r) for r in mats[-1]]
    i, s = bracket(times, t)
    return [[(1 - s) * mats[i][r][c] + s * mats[i + 1][r][c] for c in range(3)] for r in range(4)]


# --- sections 5-7 -----------------------------------------------------------------------------

def world_point(scene, shape, u, cv, t):
    return transform_point(spline_point(shape.splines[0], u, cv), shape_matrix(scene, shape, t))


def rotation_from_quat(q):
    x, y, z, w = q
    n = math.sqrt(x * x + y * y + z * z + w * w)
    x, y, z, w = x / n, y / n, z / n, w / n
    col = [[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
           [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
           [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]]
    return [[col[j][i] for j in range(3)] for i in range(3)]


IDENT = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]


def evaluate_frame(scene, obj, frame, info=None):
    """(position, rotation rows R_local * R) at one frame, as semantics.md says.

    ``info`` (a dict), if given, receives "ill_conditioned": True when the tangent chord (< 1e-6)
    or the bank window's chords (< 1e-7) are so short against the points' magnitude that any
    two float64 implementations legitimately give different frames (their directions are
    rounding noise at the level of the 1e-9 decisions), and "fold_boundary": True when a looped
    percent is within rounding of a whole number of paths (the fold's two sides differ).
    """
    pc = obj.path_constraint
    t = round_half_away(frame * 4800.0 / scene.time.fps)
    raw = curve_value(scene, pc.percent, t) / 100.0
    u = fold(raw, pc.loop)
    if info is not None and pc.loop and raw != round(raw) and \
            abs(raw - round(raw)) <= 1e-9 * max(1.0, abs(raw)):
        # a looped percent a rounding error away from a whole number of paths: section 3 folds
        # it to the start on one side and to the end on the other, so any two implementations
        # of the curve (Newton's last bits, the one-tick slope) may land on either end
        info["fold_boundary"] = True
    shapes = [scene.shape(p.shape) for p in pc.paths]
    weights = [max(curve_value(scene, p.weight, t), 0.0) for p in pc.paths]
    cv = pc.constant_velocity
    total = sum(weights)
    local = local_rotation_at(scene, obj, t)
    # section 9: without Follow, the parent's 3x3 is kept (identity without a parent)
    kept = IDENT
    if obj.parent is not None and not pc.follow:
        kept = [row[:] for row in node_world(scene, scene.node(obj.parent), t)[:3]]
    if total <= 0:
        return list(obj.base_position), matmul3(local, kept)
    pos = [0.0, 0.0, 0.0]
    for w, sh in zip(weights, shapes, strict=False):
        pos = add(pos, mul(world_point(scene, sh, u, cv, t), w))
    pos = mul(pos, 1.0 / total)
    if pc.relative:
        pos = add(pos, list(pc.relative_offset))
    if not pc.follow:
        return pos, matmul3(local, kept)

    def chord(step):
        tan = [0.0, 0.0, 0.0]
        scale = 0.0
        for w, sh in zip(weights, shapes, strict=False):
            a = world_point(scene, sh, u + step, cv, t)
            b = world_point(scene, sh, u - step, cv, t)
            tan = add(tan, mul(sub(a, b), w))
            scale += w * max(length(a), length(b))
        return tan, scale

    tan = None
    for step in (0.001, 0.01, 0.1):
        tan, scale = chord(step)
        if length(tan) > 1e-12 * scale:
            break
    else:
        return pos, local
    if info is not None and length(tan) < 1e-6 * scale:
        # the tangent's direction is known to ~1e-16 * scale / |T| > 1e-10: the 1e-9 tests
        # (vertical, parallel to the normal) can go either way in two implementations
        info["ill_conditioned"] = True
    X = unit(tan)
    if pc.flip:
        X = mul(X, -1)

    def default_frame():
        y = cross([0, 0, 1], X)
        if length(y) <= 1e-9:
            y = cross([0, 1, 0], X)
        Y = unit(y)
        return Y, cross(X, Y)

    Y, Z = default_frame()
    if pc.allow_upside_down:
        m0 = shape_matrix(scene, shapes[0], t)
        v = [transform_point(spline_point(shapes[0].splines[0], j / 20, cv), m0) for j in range(20)]
        c = [sum(p[i] for p in v) / 20 for i in range(3)]
        R = max(length(sub(p, c)) for p in v)
        R2 = R ** 2
        acc = [0.0, 0.0, 0.0]
        kept = 0
        for j in range(1, 20):
            if 1e-12 * max(length(p) for p in v) >= R:
                break  # the samples coincide: no normal
            term = cross(sub(v[j], c), sub(v[j - 1], c))
            if length(term) <= 1e-9 * R2:
                continue
            kept += 1
            acc = add(acc, unit(term))
        if kept and length(acc) > 1e-6:
            Nc = unit(acc)
            z = cross(X, Nc)
            if length(z) > 1e-9:
                Z = unit(z)
                Y = cross(Z, X)
    rows = [X, Y, Z]
    if pc.axis == 1:
        rows = [mul(Y, -1), X, Z]
    elif pc.axis == 2:
        rows = [mul(Z, -1), Y, X]
    if pc.bank:
        a = bank_angle(scene, pc, shapes[-1], u, t, info)
        if pc.flip:
            a = -a
        if a != 0:
            c, s = math.cos(a), math.sin(a)
            if pc.axis == 0:
                pre = [[1, 0, 0], [0, c, s], [0, -s, c]]
            elif pc.axis == 1:
                pre = [[c, 0, -s], [0, 1, 0], [s, 0, c]]
            else:
                pre = [[c, s, 0], [-s, c, 0], [0, 0, 1]]
            rows = matmul3(pre, rows)
    return pos, matmul3(local, rows)


def bank_angle(scene, pc, shape, u, t, info=None):
    tr = curve_value(scene, pc.smoothness, t) * 0.04
    B = curve_value(scene, pc.bank_amount, t) * 100
    if tr == 0:
        return 0.0
    closed = shape.splines[0].closed
    cv = pc.constant_velocity
    C = lambda x: world_point(scene, shape, x, cv, t)  # noqa: E731
    u0 = u - 3 * tr
    if not closed:
        if u0 + 7 * tr > 1:
            u0 = 1 - 7 * tr
        if u0 < 0:
            u0 = 0
    p1 = C(u0)
    p2 = C(u0 + tr)
    uu = u0 + 2 * tr
    total = 0.0
    n = 0
    for _ in range(5):
        p0 = p1
        p1 = p2
        if not closed and uu > 1:
            break
        uu = math.fmod(uu, 1.0)
        p2 = C(uu)
        v0 = unit(sub(p2, p1))
        v1 = unit(sub(p1, p0))
        d = length(sub(p1, p0))
        d_new = length(sub(p2, p1))
        if info is not None:
            for chord, a, b in ((d, p1, p0), (d_new, p2, p1)):
                scale = max(length(a), length(b))
                if 1e-12 * scale < chord < 1e-7 * scale:
                    info["ill_conditioned"] = True
                # the angle is B * cross / |chord|: rounding of the points (~1e-16 |p|) moves the
                # cross by ~1e-16 |p| / |chord|, so the angle is known to ~B 1e-16 |p| / |chord|^2,
                # which passes the test's 1e-9 on short chords far from the origin (a cusp)
                if chord > 0 and abs(B) * 1e-16 * scale / (chord * chord) > 1e-10:
                    info["ill_conditioned"] = True
        if d > 1e-12 * max(length(p1), length(p0)) and d_new > 1e-12 * max(length(p2), length(p1)):
            total += (v0[0] * v1[1] - v0[1] * v1[0]) * B / d
        n += 1
        uu += tr
    return total / n if n else 0.0


# --- section 9: parents and animated local transforms ----------------------------------------------

def sample_index(times, t):
    """(i, f): the interval [times[i], times[i+1]] holding t and the fraction in it; the end
    samples hold outside (f clamped to 0..1)."""
    if t <= times[0]:
        return 0, 0.0
    if t >= times[-1]:
        return len(times) - 2, 1.0
    i, f = bracket(times, t)
    return i, f


def quat_of_rows(r):
    """A unit quaternion [x, y, z, w] of a row-vector rotation (its column form is r^T)."""
    m = [[r[j][i] for j in range(3)] for i in range(3)]  # column convention
    tr = m[0][0] + m[1][1] + m[2][2]
    if tr > 0:
        s = math.sqrt(tr + 1.0) * 2
        q = [(m[2][1] - m[1][2]) / s, (m[0][2] - m[2][0]) / s, (m[1][0] - m[0][1]) / s, 0.25 * s]
    elif m[0][0] > m[1][1] and m[0][0] > m[2][2]:
        s = math.sqrt(1.0 + m[0][0] - m[1][1] - m[2][2]) * 2
        q = [0.25 * s, (m[0][1] + m[1][0]) / s, (m[0][2] + m[2][0]) / s, (m[2][1] - m[1][2]) / s]
    elif m[1][1] > m[2][2]:
        s = math.sqrt(1.0 + m[1][1] - m[0][0] - m[2][2]) * 2
        q = [(m[0][1] + m[1][0]) / s, 0.25 * s, (m[1][2] + m[2][1]) / s, (m[0][2] - m[2][0]) / s]
    else:
        s = math.sqrt(1.0 + m[2][2] - m[0][0] - m[1][1]) * 2
        q = [(m[0][2] + m[2][0]) / s, (m[1][2] + m[2][1]) / s, 0.25 * s, (m[1][0] - m[0][1]) / s]
    n = math.sqrt(sum(c * c for c in q))
    return [c / n for c in q]


def slerp(q0, q1, f):
    """Shortest-arc slerp of unit quaternions."""
    d = sum(a * b for a, b in zip(q0, q1, strict=False))
    if d < 0:
        q1, d = [-c for c in q1], -d
    d = min(d, 1.0)
    theta = math.acos(d)
    if math.sin(theta) < 1e-9:
        w0, w1 = 1 - f, f
    else:
        w0, w1 = math.sin((1 - f) * theta) / math.sin(theta), math.sin(f * theta) / math.sin(theta)
    q = [w0 * a + w1 * b for a, b in zip(q0, q1, strict=False)]
    n = math.sqrt(sum(c * c for c in q))
    return [c / n for c in q]


def split_sample(m):
    """A sample's 3x3 as diag(s) R (s_i = row lengths; a negative determinant negates s_2 and
    row 2) and whether R is orthonormal within 1e-6."""
    s = [length(m[i]) for i in range(3)]
    if min(abs(x) for x in s) == 0:
        return s, None
    r = [[m[i][j] / s[i] for j in range(3)] for i in range(3)]
    det = dot(r[0], cross(r[1], r[2]))
    if det < 0:
        s[2] = -s[2]
        r[2] = mul(r[2], -1)
    for i in range(3):
        for j in range(3):
            if abs(dot(r[i], r[j]) - (1.0 if i == j else 0.0)) > 1e-6:
                return s, None
    return s, r


def node_world(scene, node, t):
    """W_n(t) as a Matrix3 (4 rows of 3), rigid-body interpolation between samples."""
    fixed, mats, times = matrix_samples(scene, node.transform)
    if fixed is not None:
        return fixed
    i, f = sample_index(times, t)
    a, b = mats[i], mats[i + 1]
    sa, ra = split_sample(a)
    sb, rb = split_sample(b)
    if ra is None or rb is None:  # a sheared end: per-component interpolation
        return [[(1 - f) * a[r][c] + f * b[r][c] for c in range(3)] for r in range(4)]
    q = slerp(quat_of_rows(ra), quat_of_rows(rb), f)
    rot = rotation_from_quat(q)
    s = [(1 - f) * x + f * y for x, y in zip(sa, sb, strict=False)]
    out = [mul(rot[k], s[k]) for k in range(3)]
    out.append([(1 - f) * a[3][c] + f * b[3][c] for c in range(3)])
    return out


def local_rotation_at(scene, obj, t):
    v = obj.local_rotation
    if not isinstance(v, SampledQuaternions):
        return rotation_from_quat(v)
    qs = []
    for raw in v.quaternions:
        n = math.sqrt(sum(c * c for c in raw))
        q = [c / n for c in raw]
        if qs and sum(a * b for a, b in zip(q, qs[-1], strict=False)) < 0:
            q = [-c for c in q]
        qs.append(q)
    if len(qs) == 1:
        return rotation_from_quat(qs[0])
    times = [exact_tick(scene, v.start + i * v.step) for i in range(len(qs))]
    i, f = sample_index(times, t)
    return rotation_from_quat(slerp(qs[i], qs[i + 1], f))


def local_scale_at(scene, obj, t):
    v = obj.local_scale
    if not isinstance(v, SampledVectors):
        return list(v)
    vs = v.vectors
    if len(vs) == 1:
        return list(vs[0])
    times = [exact_tick(scene, v.start + i * v.step) for i in range(len(vs))]
    i, f = sample_index(times, t)
    return [(1 - f) * a + f * b for a, b in zip(vs[i], vs[i + 1], strict=False)]


def world_matrix(scene, obj, frame, info=None):
    """The object's world Matrix3 at a frame: S_local * R_local * M' (sections 7 and 9)."""
    pos, rows = evaluate_frame(scene, obj, frame, info)
    t = round_half_away(frame * 4800.0 / scene.time.fps)
    s = local_scale_at(scene, obj, t)
    return [mul(rows[k], s[k]) for k in range(3)] + [pos]
