"""A deliberately plain, scalar implementation of semantics.md sections 12-15 (the rig around the
constraint), written from the text alone, beside scalar_reference.py (sections 1-11, which it
uses for the path constraint's own law and for curves).

Plain Python floats and lists, one entity and one tick at a time, recursion along the
dependencies with a memo per (entity, tick): the opposite of the vectorized evaluator, so that
the property tests comparing the two catch mistakes in either. Matrices are 4 rows of 3 (row
vectors); 3x3 parts are 3 rows.
"""
from __future__ import annotations

import math

from maxpath.model import (LookAt, Node, PathConstraint, PositionList, PositionValue, RotationList,
                           RotationValue, SampledMatrices, SampledQuaternions, SampledVectors,
                           SceneObject, VectorCurves)
from scalar_reference import (IDENT, add, bank_angle, cross, curve_value, dot, exact_tick, fold, length,
                              local_scale_at, matmul3, matrix_samples, mul, node_world, quat_of_rows,
                              rotation_from_quat, round_half_away, sample_index, slerp, split_sample,
                              sub, transform_point, unit, world_point)

FLT_EPSILON = 1.1920929e-07


class Refused(Exception):
    """The law refuses this frame (12.3, 14.2, 15.6)."""


# --- small matrix helpers -------------------------------------------------------------------------

def ident4():
    return [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, 0.0]]


def compose(a, b):
    """a * b for Matrix3s (4 rows of 3): p * a * b."""
    out = [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]
    out.append([sum(a[3][k] * b[k][j] for k in range(3)) + b[3][j] for j in range(3)])
    return out


def vec_mat(v, m3):
    return [sum(v[k] * m3[k][j] for k in range(3)) for j in range(3)]


def det3(m):
    return dot(m[0], cross(m[1], m[2]))


def inverse3(m):
    d = det3(m)
    cof = [cross(m[1], m[2]), cross(m[2], m[0]), cross(m[0], m[1])]  # rows: columns of the inverse
    return [[cof[j][i] / d for j in range(3)] for i in range(3)]


def transpose(m):
    return [[m[j][i] for j in range(3)] for i in range(3)]


def rx(a):
    c, s = math.cos(a), math.sin(a)
    return [[1, 0, 0], [0, c, s], [0, -s, c]]


def ry(a):
    c, s = math.cos(a), math.sin(a)
    return [[c, 0, -s], [0, 1, 0], [s, 0, c]]


def rz(a):
    c, s = math.cos(a), math.sin(a)
    return [[c, s, 0], [-s, c, 0], [0, 0, 1]]


def jacobi_eigen(a):
    """(eigenvalues, eigenvectors as columns) of a symmetric 3x3, by Jacobi rotations."""
    a = [row[:] for row in a]
    v = [[1.0 if i == j else 0.0 for j in range(3)] for i in range(3)]
    for _ in range(60):
        if max(abs(a[0][1]), abs(a[0][2]), abs(a[1][2])) < 1e-300:
            break
        for p, q in ((0, 1), (0, 2), (1, 2)):
            if abs(a[p][q]) < 1e-300:
                continue
            theta = (a[q][q] - a[p][p]) / (2 * a[p][q])
            t = (1.0 if theta >= 0 else -1.0) / (abs(theta) + math.sqrt(theta * theta + 1))
            c = 1 / math.sqrt(t * t + 1)
            s = t * c
            for k in range(3):  # a = J^T a J
                akp, akq = a[k][p], a[k][q]
                a[k][p], a[k][q] = c * akp - s * akq, s * akp + c * akq
            for k in range(3):
                apk, aqk = a[p][k], a[q][k]
                a[p][k], a[q][k] = c * apk - s * aqk, s * apk + c * aqk
            for k in range(3):
                vkp, vkq = v[k][p], v[k][q]
                v[k][p], v[k][q] = c * vkp - s * vkq, s * vkp + c * vkq
    return [a[i][i] for i in range(3)], v


def jacobi_sqrt(a):
    """(A)^(1/2) of a symmetric positive semi-definite 3x3."""
    lam, v = jacobi_eigen(a)
    lam = [math.sqrt(max(x, 0.0)) for x in lam]
    return [[sum(v[i][k] * lam[k] * v[j][k] for k in range(3)) for j in range(3)] for i in range(3)]


def slerp_plain(p, q, t):
    """The great-circle interpolation without a hemisphere flip (14.2)."""
    d = min(max(sum(a * b for a, b in zip(p, q, strict=False)), -1.0), 1.0)
    w = math.acos(d)
    if math.sin(w) < 1e-9:
        out = [(1 - t) * a + t * b for a, b in zip(p, q, strict=False)]
    else:
        out = [(a * math.sin((1 - t) * w) + b * math.sin(t * w)) / math.sin(w)
               for a, b in zip(p, q, strict=False)]
    n = math.sqrt(sum(c * c for c in out))
    return [c / n for c in out]


# --- values ------------------------------------------------------------------------------------------

def tick(scene, frame):
    return round_half_away(frame * 4800.0 / scene.time.fps)


def vector_at(scene, v, t):
    if isinstance(v, VectorCurves):
        return [curve_value(scene, c, t) for c in (v.x, v.y, v.z)]
    if isinstance(v, SampledVectors):
        if len(v.vectors) == 1:
            return list(v.vectors[0])
        times = [exact_tick(scene, v.start + i * v.step) for i in range(len(v.vectors))]
        i, f = sample_index(times, t)
        return [(1 - f) * a + f * b for a, b in zip(v.vectors[i], v.vectors[i + 1], strict=False)]
    return list(v)


def rotation_value_at(scene, value, t):
    if not isinstance(value, SampledQuaternions):
        return rotation_from_quat(value)
    qs = []
    for raw in value.quaternions:
        n = math.sqrt(sum(c * c for c in raw))
        q = [c / n for c in raw]
        if qs and sum(a * b for a, b in zip(q, qs[-1], strict=False)) < 0:
            q = [-c for c in q]
        qs.append(q)
    if len(qs) == 1:
        return rotation_from_quat(qs[0])
    times = [exact_tick(scene, value.start + i * value.step) for i in range(len(qs))]
    i, f = sample_index(times, t)
    return rotation_from_quat(slerp(qs[i], qs[i + 1], f))


def local_matrix_at(scene, transform, t):
    """A local_transform at t: static, or sampled and interpolated as a rigid body (section 9)."""
    if not isinstance(transform, SampledMatrices):
        return [list(r) for r in transform]
    fixed, mats, times = matrix_samples(scene, transform)
    if fixed is not None:
        return fixed
    i, f = sample_index(times, t)
    a, b = mats[i], mats[i + 1]
    sa, ra = split_sample(a)
    sb, rb = split_sample(b)
    if ra is None or rb is None:
        return [[(1 - f) * a[r][c] + f * b[r][c] for c in range(3)] for r in range(4)]
    q = slerp(quat_of_rows(ra), quat_of_rows(rb), f)
    rot = rotation_from_quat(q)
    s = [(1 - f) * x + f * y for x, y in zip(sa, sb, strict=False)]
    out = [mul(rot[k], s[k]) for k in range(3)]
    out.append([(1 - f) * a[3][c] + f * b[3][c] for c in range(3)])
    return out


# --- 12.3: inheritance ---------------------------------------------------------------------------------

def inherit(P, flags, p):
    if all(flags.move) and all(flags.rotate) and all(flags.scale):
        return P
    t0 = [P[3][i] if flags.move[i] else 0.0 for i in range(3)]
    if all(flags.rotate) and all(flags.scale):
        return [row[:] for row in P[:3]] + [t0]
    P3 = P[:3]
    k = [length(P3[i]) for i in range(3)]
    if min(k) <= 0 or det3(P3) <= 0:
        raise Refused("mirrored or zero-scaled parent")
    Q = [[P3[i][j] / k[i] for j in range(3)] for i in range(3)]
    for i in range(3):
        for j in range(3):
            if abs(dot(Q[i], Q[j]) - (1.0 if i == j else 0.0)) > 1e-6:
                raise Refused("sheared parent")
    cy = math.sqrt(Q[0][0] ** 2 + Q[0][1] ** 2)
    if cy <= 16 * FLT_EPSILON:
        a, b, c = math.atan2(-Q[2][1], Q[1][1]), math.atan2(-Q[0][2], cy), 0.0
    else:
        a, b, c = math.atan2(Q[1][2], Q[2][2]), math.atan2(-Q[0][2], cy), math.atan2(Q[0][1], Q[0][0])
    a = a if flags.rotate[0] else 0.0
    b = b if flags.rotate[1] else 0.0
    c = c if flags.rotate[2] else 0.0
    Qp = matmul3(matmul3(rx(a), ry(b)), rz(c))
    kp = [k[i] if flags.scale[i] else 1.0 for i in range(3)]
    F = [mul(Qp[i], kp[i]) for i in range(3)]
    p = p or [0.0, 0.0, 0.0]
    dest = add(vec_mat(p, P3), t0)
    pm = list(p)
    for i in range(3):
        if not flags.move[i]:
            dest[i] = 0.0
            pm[i] = 0.0
    return [row[:] for row in F] + [sub(dest, vec_mat(pm, F))]


# --- the path constraint as a position controller (sections 3-6, reusing the scalar law) ------------

def path_value(scene, pc: PathConstraint, t, info=None):
    """(pos, R or None) of a path constraint at tick t: R with Follow (section 6), None without."""
    from scalar_reference import evaluate_frame  # the law of sections 3-7, for one object
    obj = SceneObject("probe", pc)
    pos, rows = evaluate_frame(scene, obj, t * scene.time.fps / 4800.0, info)
    return pos, (rows if pc.follow else None)


# --- 15: look-at ----------------------------------------------------------------------------------------

def projection(u, n):
    c = cross(n, u)
    fallback = length(c) < 1e-7
    if fallback:
        i = min(range(3), key=lambda k: (abs(n[k]), k))
        e = [1.0 if k == i else 0.0 for k in range(3)]
        c = unit(cross(n, cross(e, n)))
    return unit(cross(c, n)), fallback


def look_at_frame(scene, la: LookAt, s, t, world, info):
    weights = [max(curve_value(scene, tg.weight, t), 0.0) for tg in la.targets]
    total = sum(weights)
    if total <= 0:
        return [r[:] for r in IDENT]
    pts = [world(tg.node, t)[3] for tg in la.targets]
    target = mul([sum(w * p[i] for w, p in zip(weights, pts, strict=False)) for i in range(3)], 1.0 / total)
    d = sub(target, s)
    size = max([abs(x) for x in s] + [abs(x) for p in pts for x in p])
    if length(d) <= 1e-12 * size:
        return [r[:] for r in IDENT]
    if info is not None and length(d) < 1e-3 * max(size, 1.0):
        info["ill_conditioned"] = True  # the direction is a difference of nearby points
    v = unit(d)
    if la.target_axis_flip:
        v = mul(v, -1)
    world_up = la.upnode is None or (len(la.targets) == 1 and la.up_control == "look_at"
                                     and la.upnode == la.targets[0].node)
    if world_up:
        up_tm = ident4()
        s_up = unit(mul(s, -1))
    else:
        up_tm = world(la.upnode, t)
        s_up = unit(sub(up_tm[3], s))
    u = s_up if la.up_control == "look_at" else list(up_tm[la.upnode_axis])
    ta, sa = la.target_axis, la.source_up_axis
    rows = [None, None, None]
    rows[ta] = v
    if ta != sa:
        up, fallback = projection(u, v)
        if info is not None and length(u) > 0 and (0 < length(cross(unit(u), v)) < 0.02
                                                   or 0 < length(u) < 1e-6):
            info["ill_conditioned"] = True
        rows[sa] = mul(up, -1) if la.source_up_axis_flip else up
        k = 3 - ta - sa
        rows[k] = unit(cross(rows[(k + 1) % 3], rows[(k + 2) % 3]))
    elif ta == 0:
        rows[1] = unit(cross([1, 0, 0], v))
        rows[2] = unit(cross(v, rows[1]))
    elif ta == 1:
        rows[0] = unit(cross([0, 1, 0], v))
        rows[2] = unit(cross(rows[0], v))
    else:
        rows[0] = unit(cross([0, 0, 1], v))
        rows[1] = unit(cross(v, rows[0]))
    return rows


def look_at_matrix(scene, la: LookAt, T, t, world, info):
    """LA(T)3 = f * S * Rot (15.4)."""
    r = look_at_frame(scene, la, T[3], t, world, info)
    if la.relative:
        rot = matmul3(rotation_from_quat(la.relative_offset), r)
    else:
        rot = matmul3(r, rotation_from_quat(la.orientation_offset))
    T3 = T[:3]
    d = det3(T3)
    if abs(d) <= 1e-12 * length(T3[0]) * length(T3[1]) * length(T3[2]):
        raise Refused("singular")
    gram = matmul3(T3, transpose(T3))
    if max(abs(gram[i][j] - (1.0 if i == j else 0.0)) for i in range(3) for j in range(3)) <= 1e-12:
        S = [r[:] for r in IDENT]
    else:
        S = jacobi_sqrt(gram)
    f = 1.0 if d > 0 else -1.0
    return [mul(row, f) for row in matmul3(S, rot)]


# --- 14: lists ---------------------------------------------------------------------------------------------

def position_list(scene, pl: PositionList, T, t, info):
    T = [row[:] for row in T]
    w0 = None
    if pl.average:
        w0 = sum(curve_value(scene, layer.weight, 0) / 100.0 for layer in pl.layers)
    for layer in pl.layers:
        w = curve_value(scene, layer.weight, t) / 100.0
        if w == 0:
            continue
        a = w if not pl.average else (0.0 if w0 == 0 else w / w0)
        prev = T[3][:]
        ctrl = layer.controller
        if isinstance(ctrl, PathConstraint):
            pos, R = path_value(scene, ctrl, t, info)
            if R is not None:
                T[:3] = [r[:] for r in R]
            T[3] = pos
        else:
            T[3] = add(T[3], vec_mat(vector_at(scene, ctrl.value, t), T[:3]))
        T[3] = add(prev, mul(sub(T[3], prev), a))
    return T


def rotation_list(scene, rl: RotationList, T, t, world, info):
    T = [row[:] for row in T]
    entering = [row[:] for row in T[:3]]
    if rl.average:
        gram = matmul3(entering, transpose(entering))
        if max(abs(gram[i][j] - (1.0 if i == j else 0.0)) for i in range(3) for j in range(3)) > 1e-6:
            raise Refused("pose to pose on a non-rotation")
    last = [0.0, 0.0, 0.0, 1.0]
    for layer in rl.layers:
        w = curve_value(scene, layer.weight, t) / 100.0
        if w == 0:
            continue
        c = min(max(w, 0.0), 1.0)
        ctrl = layer.controller
        if isinstance(ctrl, RotationValue):
            D3 = rotation_value_at(scene, ctrl.value, t)
        else:
            # the stretch of T3 must be uniform: its singular values equal
            lam, _ = jacobi_eigen(matmul3(T[:3], transpose(T[:3])))
            svals = sorted(math.sqrt(max(x, 0.0)) for x in lam)
            if svals[-1] - svals[0] > 1e-6 * svals[-1]:
                raise Refused("look-at layer on a non-uniform stretch")
            D3 = matmul3(look_at_matrix(scene, ctrl, T, t, world, info), inverse3(T[:3]))
        q = quat_of_rows(D3)
        if 0 < c < 1 and info is not None and abs(sum(a * b for a, b in zip(q, last, strict=False))) < 1e-9:
            # a half turn from the hemisphere's reference: which way the partial slerp turns
            # depends on the sign Quat(Matrix3) gives w = 0 (its tie-breaking, rounding): the
            # spec (14.2) leaves it to the conversion, and either answer is 3ds Max's
            info["fold_boundary"] = True
        if rl.average:
            if sum(a * b for a, b in zip(q, last, strict=False)) < 0:
                q = [-x for x in q]
            last = slerp_plain(last, q, c)
            T[:3] = matmul3(rotation_from_quat(last), entering)
        else:
            if q[3] < 0:
                q = [-x for x in q]
            qq = slerp_plain([0.0, 0.0, 0.0, 1.0], q, c)
            T[:3] = matmul3(rotation_from_quat(qq), T[:3])
    return T


# --- 15.7: the legacy LookAt controller ---------------------------------------------------------------------

def legacy_look_at(scene, node: Node, t, world, info=None):
    ctrl = node.look_at_controller
    p = vector_at(scene, ctrl.position, t)
    pos = transform_point(p, world(node.parent, t)) if node.parent is not None else p
    tm = world(ctrl.target, t)
    tgt = tm[3]
    up = unit(tm[2]) if ctrl.use_target_as_up else [0.0, 0.0, 1.0]
    size = max(abs(x) for x in pos + tgt)
    d = sub(pos, tgt)
    z = [1.0, 0.0, 0.0] if length(d) <= 1e-12 * size else unit(d)
    xc = cross(up, z)
    if info is not None and (length(d) < 1e-3 * max(size, 1.0) or 0 < length(xc) < 0.02):
        info["ill_conditioned"] = True
    if length(xc) <= 1e-9:
        x = [1.0, 0.0, 0.0]
        y = cross(z, x)
        if length(y) <= 1e-9:
            y = unit(cross(z, [0.0, 1.0, 0.0]))
            x = cross(y, z)
    else:
        x = unit(xc)
        y = cross(z, x)
    if ctrl.flip:
        x, z = mul(x, -1), mul(z, -1)
    r = math.radians(curve_value(scene, ctrl.roll, t))
    x, y = add(mul(x, math.cos(r)), mul(y, math.sin(r))), sub(mul(y, math.cos(r)), mul(x, math.sin(r)))
    rows = {0: [z, y, mul(x, -1)], 1: [x, z, mul(y, -1)], 2: [x, y, z]}[ctrl.axis]
    s = vector_at(scene, ctrl.scale, t) if isinstance(ctrl.scale, SampledVectors) else list(ctrl.scale)
    return [mul(rows[k], s[k]) for k in range(3)] + [pos]


# --- the whole rig ------------------------------------------------------------------------------------------

class Rig:
    """World matrices of every entity of a scene at ticks, memoized per (entity, tick)."""

    def __init__(self, scene, info=None):
        self.scene = scene
        self.memo = {}
        self.info = info

    def world(self, name, t):
        key = (name, t)
        if key not in self.memo:
            self.memo[key] = self._world(name, t)
        return self.memo[key]

    def _parent(self, item, t):
        return ident4() if item.parent is None else self.world(item.parent, t)

    def _world(self, name, t):
        scene = self.scene
        if scene.has_object(name):
            return self._object(scene.object(name), t)
        node = scene.node(name)
        if node.local_transform is not None:
            L = local_matrix_at(scene, node.local_transform, t)
            P = self._parent(node, t)
            Pf = inherit(P, node.inherit, L[3])
            return compose(L, Pf)
        if node.look_at_controller is not None:
            return legacy_look_at(scene, node, t, self.world, self.info)
        return node_world(scene, node, t)

    def _object(self, obj: SceneObject, t):
        scene = self.scene
        T = self.entering(obj, t)
        rot = obj.rotation
        if isinstance(rot, RotationValue):
            T[:3] = matmul3(rotation_value_at(scene, rot.value, t), T[:3])
        elif isinstance(rot, RotationList):
            T = rotation_list(scene, rot, T, t, self.world, self.info)
        else:
            T[:3] = look_at_matrix(scene, rot, T, t, self.world, self.info)
        s = local_scale_at(scene, obj, t)
        return [mul(T[k], s[k]) for k in range(3)] + [T[3]]

    def entering(self, obj: SceneObject, t):
        """The matrix the rotation controller receives: the filtered parent after the position
        controller (12.1, 14.3)."""
        scene = self.scene
        P = self._parent(obj, t)
        ctrl = obj.position
        if isinstance(ctrl, PathConstraint):
            pos, R = path_value(scene, ctrl, t, self.info)
            if R is not None:
                T = [r[:] for r in R] + [pos]
            else:
                Pf = inherit(P, obj.inherit, None)
                T = [r[:] for r in Pf[:3]] + [pos]
        elif isinstance(ctrl, PositionValue):
            v = vector_at(scene, ctrl.value, t)
            Pf = inherit(P, obj.inherit, v)
            T = [r[:] for r in Pf[:3]] + [add(Pf[3], vec_mat(v, Pf[:3]))]
        else:
            T = position_list(scene, ctrl, P, t, self.info)
        return T


def world_at_frame(scene, name, frame, info=None):
    return Rig(scene, info).world(name, tick(scene, frame))


__all__ = ["Rig", "Refused", "world_at_frame", "inherit", "fold", "bank_angle", "world_point"]
