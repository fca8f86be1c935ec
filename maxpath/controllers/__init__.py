"""Controller kinds by model type: the evaluator's per-type table (as Blender keeps one per
constraint type), so that a new position or rotation controller is one module here and one entry
below. See :mod:`maxpath.controllers.base` for the protocol each kind follows.

The tables name modules, imported on first use, so that kinds made of other kinds (a list's
layers) can look their layers up here without an import cycle.
"""
from __future__ import annotations

import importlib
from typing import Dict

from .base import (Compiled, ControllerKind, PerMember, RowError, Rows, Running, Unknown, Unsolvable,
                   Worlds)

# model class name -> the module of its kind
POSITION_KINDS: Dict[str, str] = {"PathConstraint": "path", "PositionList": "position_list",
                                  "PositionValue": "position_value"}
ROTATION_KINDS: Dict[str, str] = {"RotationValue": "rotation_value", "RotationList": "rotation_list",
                                  "LookAt": "look_at"}
_loaded: Dict[type, ControllerKind] = {}


def _kind(spec, table: Dict[str, str]) -> ControllerKind:
    kind = _loaded.get(type(spec))
    if kind is None:
        kind = _loaded[type(spec)] = importlib.import_module(
            f"{__name__}.{table[type(spec).__name__]}").KIND
    return kind


def position_kind(spec) -> ControllerKind:
    return _kind(spec, POSITION_KINDS)


def rotation_kind(spec) -> ControllerKind:
    return _kind(spec, ROTATION_KINDS)


def conditions() -> Dict[str, str]:
    """Every degenerate condition any kind reports: key -> warning text, in a fixed order."""
    out: Dict[str, str] = {}
    for module in list(POSITION_KINDS.values()) + list(ROTATION_KINDS.values()):
        out.update(importlib.import_module(f"{__name__}.{module}").KIND.conditions)
    return out


__all__ = ["Compiled", "ControllerKind", "PerMember", "RowError", "Rows", "Running", "Unknown",
           "Unsolvable", "Worlds",
           "POSITION_KINDS", "ROTATION_KINDS", "position_kind", "rotation_kind", "conditions"]
