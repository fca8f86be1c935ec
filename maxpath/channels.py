"""The convert, relative and hemispheres steps for one output node: its world transforms in
3ds Max's basis become local translation, rotation and scale channels in the output's basis.

World transforms arrive chunk by chunk from the evaluation; each chunk is converted to the
output basis and units (:mod:`maxpath.convert`), made relative to the parent's converted world
(semantics 10), split into scale and rotation, and stored; :meth:`LocalChannels.assemble` then
fixes the quaternion hemispheres and hands the writer a :class:`~maxpath.bakedata.BakedNode`.
"""
from __future__ import annotations

from typing import List, Optional, Sequence, Tuple

import numpy as np

from .bakedata import BakedCamera, BakedNode
from .convert import (SHEAR_TOLERANCE, OutputBasis, points_to_output, relative_to, rotation_to_output,
                      scale_to_output, world_to_output)
from .rotations import fix_hemispheres, rows_to_quaternions, split_rows


def convert_rigid(positions, rotations, scales, basis: OutputBasis, out=None):
    """(translations, quaternions, scales) in the output basis (semantics 10) of worlds known
    as unit rotation rows times a local scale, converted factor by factor (exactly); any rows.
    ``out``: three arrays (rows, 3), (rows, 4), (rows, 3) written instead of new ones."""
    t, q, s = out if out is not None else (np.empty(positions.shape), np.empty(positions.shape[:-1] + (4,)),
                                           np.empty(scales.shape))
    if basis.up == "y" and basis.local_axes:
        # C^T R C with C the Z-up-to-Y-up turn is a rotation of the quaternion's axis by C:
        # (x, y, z, w) -> (x, z, -y, w), on the quaternion instead of 3x3 products per row
        r = rows_to_quaternions(rotations)
        q[..., 0], q[..., 1], q[..., 3] = r[..., 0], r[..., 2], r[..., 3]
        np.negative(r[..., 1], out=q[..., 2])
    else:
        q[...] = rows_to_quaternions(rotation_to_output(rotations, basis))
    t[...] = points_to_output(positions, basis)
    s[...] = scale_to_output(scales, basis)
    return t, q, s


SCALE_NOISE = 1e-9  # relative: a local scale this close to constant (or to 1) is that value


def _settled(s: np.ndarray) -> np.ndarray:
    """(F, 3) scales, or (3,) when they are one value up to rounding noise (the inverse of a
    parent's scale times its own is 0.9999999999999999, not 1): exactly 1 where that is within
    the noise of 1, so that no writer authors a scale that is not there."""
    first = s[0]
    if (s == first).all():  # the usual case, one pass: a constant scale
        return np.where(np.abs(first - 1.0) <= SCALE_NOISE, 1.0, first)
    if not np.all(np.abs(s - first) <= SCALE_NOISE * np.maximum(np.abs(first), 1e-300)):
        return np.where(np.abs(s - 1.0) <= SCALE_NOISE, 1.0, s)  # per sample, per axis
    return np.where(np.abs(first - 1.0) <= SCALE_NOISE, 1.0, first)


def _unchanging(v: np.ndarray) -> bool:
    """Every row equals the first (the second row is looked at first: a moving channel is
    usually told by it, without a pass over all)."""
    return len(v) < 2 or bool(np.array_equal(v[1], v[0]) and (v == v[0]).all())


def relative_locals(p, m, parent_p, parent_m):
    """Relative, for any rows at once: (translations, quaternions, scales, sheared, linear,
    singular) of the locals ``W * W_parent^-1`` (section 10) of converted worlds."""
    lp, lm, singular = relative_to(p, m, parent_p, parent_m)
    s, r, ok = split_rows(lm, SHEAR_TOLERANCE)
    q = rows_to_quaternions(np.where(ok[:, None, None], r, np.eye(3)))
    return lp, q, s, ~ok, lm, singular


class LocalChannels:
    """One output node's local translation, rotation and scale, filled chunk by chunk."""

    def __init__(self, nf: int, keep_linear: bool, block: Optional[Tuple[np.ndarray, ...]] = None):
        """``block``: this node's rows (t, q, s) of arrays shared with others (:meth:`many`)."""
        if block is None:
            block = (np.empty((nf, 3)), np.empty((nf, 4)), np.empty((nf, 3)))
        self.t: np.ndarray = block[0]
        self.q: np.ndarray = block[1]
        self.s: np.ndarray = block[2]
        self.linear = np.empty((nf, 3, 3)) if keep_linear else None
        self.sheared = np.zeros(nf, dtype=bool)
        self.singular = False

    @classmethod
    def many(cls, nf: int, keep_linear: Sequence[bool]) -> List["LocalChannels"]:
        """Channels for several nodes, their rows in three arrays: one allocation each (large
        ones get huge pages: a crowd's channels are not faulted in page by page)."""
        t, q, s = (np.empty((len(keep_linear), nf, 3)), np.empty((len(keep_linear), nf, 4)),
                   np.empty((len(keep_linear), nf, 3)))
        return [cls(nf, keep, (t[k], q[k], s[k])) for k, keep in enumerate(keep_linear)]

    def rigid(self, lo, hi, positions, rotations, scales, basis: OutputBasis) -> None:
        """Convert: a top-level node whose world is unit rotation rows times a local scale,
        converted factor by factor, exactly (every version 1 object)."""
        convert_rigid(positions, rotations, scales, basis, (self.t[lo:hi], self.q[lo:hi], self.s[lo:hi]))

    def store(self, lo, hi, t, q, s) -> None:
        """Channels already converted (``convert_rigid`` over a whole crowd batch)."""
        self.t[lo:hi], self.q[lo:hi], self.s[lo:hi] = t, q, s

    def world(self, lo, hi, positions, linear, basis: OutputBasis,
              parent: Optional[Tuple[np.ndarray, np.ndarray]] = None) -> None:
        """Convert, then relative: any world (positions, 3x3) in the output basis, made relative
        to the converted parent world ``parent = (positions, linear)`` (section 10), then split
        as scale and rotation (a local that is not is sheared)."""
        p, m = world_to_output(positions, linear, basis)
        self.local(lo, hi, p, m, parent)

    def store_local(self, lo, hi, t, q, s, sheared, linear, singular: bool) -> None:
        """Channels made relative already (``relative_locals`` over a whole crowd batch)."""
        self.t[lo:hi], self.q[lo:hi], self.s[lo:hi], self.sheared[lo:hi] = t, q, s, sheared
        if self.linear is not None:
            self.linear[lo:hi] = linear
        self.singular |= singular

    def local(self, lo, hi, p, m, parent: Optional[Tuple[np.ndarray, np.ndarray]] = None) -> None:
        """Relative: a world already in the output basis, made relative to the parent world."""
        if parent is not None:
            p, m, singular = relative_to(p, m, *parent)
            self.singular |= bool(singular.any())
        s, r, ok = split_rows(m, SHEAR_TOLERANCE)
        self.t[lo:hi] = p
        self.q[lo:hi] = rows_to_quaternions(np.where(ok[:, None, None], r, np.eye(3)))
        self.s[lo:hi] = s
        self.sheared[lo:hi] = ~ok
        if self.linear is not None:
            self.linear[lo:hi] = m

    def assemble(self, name: str, kind: str, parent: Optional[int],
                 camera: Optional[BakedCamera]) -> BakedNode:
        """Hemispheres: the quaternions made continuous (output.md); then the node as a writer
        takes it (constant channels marked, a scale of 1 dropped, a sheared local's matrices)."""
        q = fix_hemispheres(self.q, in_place=True)  # the channel's own array
        scales = _settled(self.s)
        constant = scales.ndim == 1 and _unchanging(self.t) and _unchanging(q)
        node = BakedNode(name, kind, parent, self.t, q, None if np.all(scales == 1.0) else scales,
                         constant=constant, camera=camera)
        if self.sheared.any() and self.linear is not None:
            m = np.zeros((len(self.t), 4, 4))
            m[:, :3, :3] = self.linear
            m[:, 3, :3] = self.t
            m[:, 3, 3] = 1.0
            node.matrices = m
        return node
