"""Point3 values that may be animated (scene format version 3: a position, an offset layer, a
legacy look-at's position): a constant, sampled vectors (linear, ends held, as a sampled local
scale: semantics 9) or three float curves (Position XYZ: semantics 2), for a group of members
evaluated on (member, tick) rows. Numpy only."""
from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from .base import PerMember
from ..curves import stack_curves
from ..sampled_tracks import LocalScale
from ..model import SampledVectors, VectorCurves
from ..timebase import Timebase


def vector_key(value: object) -> object:
    """Values with equal keys evaluate together: constants and curve triples batch (per-member
    tables), sampled vectors keep their member alone (None)."""
    if isinstance(value, SampledVectors):
        return None
    return "curves" if isinstance(value, VectorCurves) else "constant"


class VectorTrack:
    """The members' vector values at rows: ``at(member, ticks) -> (R, 3)``, in the units the
    file gives them (scene units for a position or an offset)."""

    def __init__(self, values: Sequence[Any], tb: Timebase):
        first = values[0]
        self._curves = self._sampled = self._constant = None
        if isinstance(first, VectorCurves):
            self._curves = [stack_curves([v.x if k == 0 else v.y if k == 1 else v.z for v in values], tb)
                            for k in range(3)]
            self.static = False
        elif isinstance(first, SampledVectors):
            self._sampled = LocalScale(first, tb)  # the same interpolation (section 9)
            self.static = self._sampled.static is not None
        else:
            self._constant = PerMember([tuple(v) for v in values])
            self.static = True

    @property
    def zero(self) -> bool:
        """Every member is the constant (0, 0, 0)."""
        return (self._constant is not None and self._constant.shared
                and not np.any(self._constant.values))

    def at(self, member: np.ndarray, ticks: np.ndarray) -> np.ndarray:
        n = len(ticks)
        if self._constant is not None:
            out = np.empty((n, 3))
            out[:] = self._constant.rows(member)
            return out
        if self._sampled is not None:
            return np.array(self._sampled.at(ticks))
        assert self._curves is not None
        return np.stack([c.at(member, ticks) for c in self._curves], axis=1)

