"""An ordinary rotation controller by its value (``local_rotation``): a static quaternion or
sampled quaternions, pre-rotating the running matrix (semantics 7 and 9; control.h
``PreRotateMatrix``: ``T3 = R_local * T3``). Numpy only."""
from __future__ import annotations

from typing import List, Optional, Sequence, Tuple

import numpy as np

from ..sampled_tracks import LocalRotation
from ..model import RotationValue, SampledQuaternions
from ..rotations import quaternions_to_rows
from .base import PerMember, Rows, Running, Worlds


class RotationValueGroup:
    """Rotation values of one group: a single member's track (static or sampled), or the static
    rotations of a crowd as one row per member."""

    def __init__(self, specs: Sequence[RotationValue], tables):
        if len(specs) == 1:
            self.single: Optional[LocalRotation] = LocalRotation(specs[0].value, tables.timebase)
            self._rows = None
        else:  # static in a group (group_key): one row per member
            self.single = None
            q = PerMember([s.value for s in specs])
            rows = quaternions_to_rows(q.values)
            identity = q.shared and np.array_equal(rows, np.eye(3))
            self._rows = None if identity else (rows, q.shared)

    has_warnings = False
    keeps_matrix = True  # it pre-rotates whatever the position controller left

    def warnings(self, member: int) -> List[Tuple[str, str]]:
        return []

    def at(self, rows: Rows) -> Optional[np.ndarray]:
        """R_local per row, or None for the identity."""
        if self.single is not None:
            return None if self.single.identity else self.single.at(rows.ticks)
        if self._rows is None:
            return None
        table, shared = self._rows
        return table if shared else table[rows.member]

    def apply(self, rows: Rows, running: Running, worlds: Worlds) -> None:
        local = self.at(rows)
        if local is None:
            return
        m3 = running.m3 if running.m3 is not None else np.broadcast_to(np.eye(3), (len(rows), 3, 3))
        running.m3 = np.matmul(local, m3)


class RotationValueKind:
    conditions: dict = {}

    @staticmethod
    def depends_on(spec: RotationValue) -> Tuple[str, ...]:
        return ()

    @staticmethod
    def group_key(spec: RotationValue):
        """Static values batch together (one row each); a sampled track keeps its object alone."""
        return None if type(spec.value) is SampledQuaternions else "static"

    @staticmethod
    def compile(specs: Sequence[RotationValue], tables) -> RotationValueGroup:
        return RotationValueGroup(specs, tables)


KIND = RotationValueKind()
