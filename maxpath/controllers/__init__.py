"""Controller kinds by model type: the evaluator's per-type table (as Blender keeps one per
constraint type), so that a new position or rotation controller is one kind, registered once.
See :mod:`maxpath.controllers.base` for the protocol each kind follows.

maxpath's own kinds are named below by module, imported on first use, so that kinds made of
other kinds (a list's layers) can look their layers up here without an import cycle; a kind
defined outside the package is added with :func:`register_position_kind` or
:func:`register_rotation_kind` (and taken away with :func:`unregister_kind`). Every consumer —
the reader (which field holds a kind, how it is built, its XML attributes, its format version),
the scheduler and the reader's checks (its targets), ``info``, ``preview`` and the diagnostics
(its conditions) — asks these tables, never a kind's model class.
"""
from __future__ import annotations

import importlib
import threading
from typing import Any, Dict, FrozenSet, List, Tuple

from .base import (Compiled, ControllerKind, PerMember, RowError, Rows, Running, Target, Unknown,
                   Unsolvable, Worlds)

AnyKind = ControllerKind[Any]

# maxpath's own kinds: model class name -> the module of its kind, in the order the reader
# names them (the first position kind is version 1's required field)
POSITION_KINDS: Dict[str, str] = {"PathConstraint": "path", "PositionList": "position_list",
                                  "PositionValue": "position_value"}
ROTATION_KINDS: Dict[str, str] = {"RotationValue": "rotation_value", "RotationList": "rotation_list",
                                  "LookAt": "look_at"}
POSITION, ROTATION = "position", "rotation"

_of: Dict[str, Dict[type, AnyKind]] = {POSITION: {}, ROTATION: {}}  # model class -> its kind
_registered: Dict[str, List[AnyKind]] = {POSITION: [], ROTATION: []}
_all: Dict[str, Tuple[AnyKind, ...]] = {}     # role -> every kind, built in first (cached)
_reading: List[FrozenSet[type]] = []          # the model classes whose kinds read entities
_lock = threading.Lock()                      # batches compile on threads


def _builtin(role: str, name: str) -> AnyKind:
    table = POSITION_KINDS if role == POSITION else ROTATION_KINDS
    kind: AnyKind = importlib.import_module(f"{__name__}.{table[name]}").KIND
    return kind


def kinds(role: str) -> Tuple[AnyKind, ...]:
    """Every position (``"position"``) or rotation (``"rotation"``) kind: maxpath's own in the
    order of their table, then the registered ones in the order of registration."""
    found = _all.get(role)
    if found is None:
        table = POSITION_KINDS if role == POSITION else ROTATION_KINDS
        found = tuple(_builtin(role, name) for name in table) + tuple(_registered[role])
        with _lock:
            for kind in found:
                _of[role].setdefault(kind.model, kind)
            _all[role] = found
            _reading.clear()
    return found


def _missing(spec: object, role: str) -> AnyKind:
    kinds(role)  # maxpath's own kinds, loaded on first use
    kind = _of[role].get(type(spec))
    if kind is None:
        raise TypeError(f"no {role} controller kind is registered for {type(spec).__name__} "
                        "(maxpath.controllers.register_position_kind / register_rotation_kind)")
    return kind


def position_kind(spec: object) -> AnyKind:
    """The kind of a position controller spec (a model dataclass instance): one lookup by type."""
    kind = _of[POSITION].get(type(spec))
    return kind if kind is not None else _missing(spec, POSITION)


def rotation_kind(spec: object) -> AnyKind:
    """The kind of a rotation controller spec (a model dataclass instance): one lookup by type."""
    kind = _of[ROTATION].get(type(spec))
    return kind if kind is not None else _missing(spec, ROTATION)


def reading_models() -> FrozenSet[type]:
    """The model classes whose kinds may read other entities (``reads_entities``), so that a
    crowd of plain objects is told apart with one set lookup per controller."""
    if not _reading:
        models = frozenset(k.model for k in kinds(POSITION) + kinds(ROTATION) if k.reads_entities)
        with _lock:
            _reading[:] = [models]
    return _reading[0]


def _register(kind: AnyKind, role: str) -> AnyKind:
    for attribute in ("model", "field", "build", "compile"):
        if not hasattr(kind, attribute):
            raise TypeError(f"a controller kind needs {attribute!r} (maxpath.controllers.base."
                            "ControllerKind)")
    taken = {k.field: k for r in (POSITION, ROTATION) for k in kinds(r)}
    if kind.field in taken:
        raise ValueError(f"the field {kind.field!r} already holds the controller kind "
                         f"{type(taken[kind.field]).__name__}")
    if any(kind.model is k.model for r in (POSITION, ROTATION) for k in kinds(r)):
        raise ValueError(f"{kind.model.__name__} already has a controller kind")
    with _lock:
        _registered[role].append(kind)
        _of[role][kind.model] = kind
        _all.pop(role, None)
        _reading.clear()
    return kind


def register_position_kind(kind: AnyKind) -> AnyKind:
    """Add a position controller kind (an object following :class:`ControllerKind`): objects
    may then hold it in its ``field``, and every part of maxpath asks it what it needs."""
    return _register(kind, POSITION)


def register_rotation_kind(kind: AnyKind) -> AnyKind:
    """Add a rotation controller kind, as :func:`register_position_kind` does."""
    return _register(kind, ROTATION)


def unregister_kind(kind: AnyKind) -> None:
    """Take a registered kind away again (maxpath's own stay)."""
    with _lock:
        for role in (POSITION, ROTATION):
            if kind in _registered[role]:
                _registered[role].remove(kind)
                _all.pop(role, None)
                _of[role].pop(kind.model, None)
                _reading.clear()


def conditions() -> Dict[str, str]:
    """Every degenerate condition any kind reports: key -> warning text, in a fixed order."""
    out: Dict[str, str] = {}
    for kind in kinds(POSITION) + kinds(ROTATION):
        out.update(kind.conditions)
    return out


__all__ = ["Compiled", "ControllerKind", "PerMember", "RowError", "Rows", "Running", "Target",
           "Unknown", "Unsolvable", "Worlds", "POSITION_KINDS", "ROTATION_KINDS", "POSITION", "ROTATION",
           "kinds", "position_kind", "rotation_kind", "reading_models", "register_position_kind",
           "register_rotation_kind", "unregister_kind", "conditions"]
