"""Pipeline steps after evaluation: basis and unit conversion, quaternions, hemispheres.

Everything here is numpy only. Rotation matrices follow the row-vector convention of the rest of
maxpath (rows are the object's axes in world space); quaternions are standard [x, y, z, w]
rotating column vectors, as USD and glTF expect.
"""
from __future__ import annotations

import numpy as np

# 3ds Max (Z up) to Y up: (x, y, z) -> (x, z, -y), as a row-vector matrix (output.md).
Z_TO_Y_UP = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])


def rows_to_quaternions(rot: np.ndarray) -> np.ndarray:
    """(F, 3, 3) row-vector rotations -> (F, 4) unit quaternions [x, y, z, w].

    The column-vector matrix is the transpose; Shepperd's method picks the largest pivot per
    frame so the result is accurate everywhere.
    """
    m = np.swapaxes(rot, -1, -2)  # column convention
    m00, m11, m22 = m[..., 0, 0], m[..., 1, 1], m[..., 2, 2]
    trace = m00 + m11 + m22
    q = np.empty(rot.shape[:-2] + (4,))
    cands = np.stack([trace, m00, m11, m22], axis=-1)
    pick = np.argmax(cands, axis=-1)
    with np.errstate(invalid="ignore", divide="ignore"):
        # w largest
        s = np.sqrt(np.maximum(1.0 + trace, 0.0)) * 2.0
        qw = np.stack([(m[..., 2, 1] - m[..., 1, 2]) / s, (m[..., 0, 2] - m[..., 2, 0]) / s,
                       (m[..., 1, 0] - m[..., 0, 1]) / s, 0.25 * s], axis=-1)
        s = np.sqrt(np.maximum(1.0 + m00 - m11 - m22, 0.0)) * 2.0
        qx = np.stack([0.25 * s, (m[..., 0, 1] + m[..., 1, 0]) / s, (m[..., 0, 2] + m[..., 2, 0]) / s,
                       (m[..., 2, 1] - m[..., 1, 2]) / s], axis=-1)
        s = np.sqrt(np.maximum(1.0 - m00 + m11 - m22, 0.0)) * 2.0
        qy = np.stack([(m[..., 0, 1] + m[..., 1, 0]) / s, 0.25 * s, (m[..., 1, 2] + m[..., 2, 1]) / s,
                       (m[..., 0, 2] - m[..., 2, 0]) / s], axis=-1)
        s = np.sqrt(np.maximum(1.0 - m00 - m11 + m22, 0.0)) * 2.0
        qz = np.stack([(m[..., 0, 2] + m[..., 2, 0]) / s, (m[..., 1, 2] + m[..., 2, 1]) / s,
                       0.25 * s, (m[..., 1, 0] - m[..., 0, 1]) / s], axis=-1)
    for i, cand in enumerate((qw, qx, qy, qz)):
        sel = pick == i
        q[sel] = cand[sel]
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def quaternions_to_rows(q: np.ndarray) -> np.ndarray:
    """(F, 4) quaternions [x, y, z, w] -> (F, 3, 3) row-vector rotation matrices."""
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    x, y, z, w = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    col = np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
        np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
        np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1),
    ], -2)
    return np.swapaxes(col, -1, -2)


def fix_hemispheres(q: np.ndarray) -> np.ndarray:
    """Flip signs so that dot(q_i, q_{i-1}) >= 0: interpolation takes the short way (output.md)."""
    q = q.copy()
    if len(q) < 2:
        return q
    dots = np.einsum("ij,ij->i", q[1:], q[:-1])
    # a flip at i flips every later sample too: cumulative parity of sign changes
    flips = np.concatenate([[False], np.logical_xor.accumulate(dots < 0)])
    q[flips] = -q[flips]
    return q


def to_y_up(positions: np.ndarray, rotations: np.ndarray):
    """Z-up 3ds Max positions and row rotations to Y up: p C and C^T R C (output.md)."""
    c = Z_TO_Y_UP
    return positions @ c, np.matmul(np.matmul(c.T, rotations), c)


def rotation_angle_deg(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Angle in degrees between rotation matrices a and b, per frame (q and -q alike).

    From the relative quaternion conj(qa) qb as 2 atan2(|xyz|, |w|): accurate near zero, where
    2 acos(|dot|) loses half the digits.
    """
    qa, qb = rows_to_quaternions(a), rows_to_quaternions(b)
    xa, wa = qa[..., :3], qa[..., 3:]
    xb, wb = qb[..., :3], qb[..., 3:]
    w = np.abs(np.einsum("...i,...i->...", qa, qb))
    v = wa * xb - wb * xa - np.cross(xa, xb)
    return np.degrees(2.0 * np.arctan2(np.linalg.norm(v, axis=-1), w))
