"""An ordinary position controller (Position XYZ, Bezier Position, ...) by its value, relative
to the parent: it pre-translates the running matrix, ``T.t = T.t + v * T3`` (semantics 12.1;
indepos ``IndePosition::GetValue``; matrix3.h ``PreTranslate``). Numpy only."""
from __future__ import annotations

from typing import List, Sequence, Tuple

import numpy as np

from ..model import PositionValue
from .vectors import VectorTrack, vector_key
from .base import Rows, Running, Worlds


class PositionValueGroup:
    keeps_matrix = True   # it moves along the entering 3x3
    has_warnings = False

    def __init__(self, specs: Sequence[PositionValue], tables):
        self.value = VectorTrack([s.value for s in specs], tables.timebase)

    def warnings(self, member: int) -> List[Tuple[str, str]]:
        return []

    def absolute(self, rows: Rows) -> np.ndarray:
        """The controller's own value p (the ``pdelta`` of link inheritance, semantics 12.3)."""
        return self.value.at(rows.member, rows.ticks)

    def apply(self, rows: Rows, running: Running, worlds: Worlds) -> None:
        v = self.value.at(rows.member, rows.ticks)
        if running.m3 is None:
            running.t = running.t + v
        else:  # T.PreTranslate(v): v in the running matrix's axes
            running.t = running.t + np.einsum("ri,rij->rj", v, running.m3)


class PositionValueKind:
    conditions: dict = {}

    @staticmethod
    def depends_on(spec: PositionValue) -> Tuple[str, ...]:
        return ()

    @staticmethod
    def group_key(spec: PositionValue):
        key = vector_key(spec.value)
        return None if key is None else ("value", key)

    @staticmethod
    def compile(specs: Sequence[PositionValue], tables) -> PositionValueGroup:
        return PositionValueGroup(specs, tables)


KIND = PositionValueKind()
