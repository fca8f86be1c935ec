"""Constants only 3ds Max knew, solved from the object's own transforms (semantics 16).

A version 4 file may give a controller constant as "anchor" (a path constraint's relative offset
or base position, a look-at's Keep Initial Offset or Set Orientation offset) and record the
object's world transform at anchor times. The reader calls :func:`solve_anchors` once per scene;
afterwards the model holds the constants exactly as if the file had given them, so nothing
downstream knows anchors existed.

The controller kinds know their unknowns and how to invert themselves (``unknowns``,
``coefficient``, ``solve``, ``with_constant`` in :mod:`maxpath.controllers`); this module only
orders the objects (section 13: an object sees the solved constants of what it depends on),
evaluates their dependencies at the anchor times, hands each kind its rows, picks the anchor
16.2 and 16.3 say, and reports what cannot be solved. Objects of one dependency level that share
their controllers' layout are solved together, as one array of (object, anchor) rows. Numpy only.
"""
from __future__ import annotations

from dataclasses import replace
from typing import Callable, Dict, List, Sequence, Set, Tuple

import numpy as np

from .controllers import RowError, Rows, Unknown, Unsolvable, position_kind, rotation_kind
from .controllers.base import anchored_position, anchored_rotation
from .errors import MaxpathError, SceneError
from .model import Scene, SceneObject, Solved
from .entity_groups import compile_group, depends_on, group_key
from .scheduler import Dependencies, Evaluator
from .timebase import Timebase

MIN_COEFFICIENT = 1e-6  # 16.2: an anchor determines X where |c(t)| is at least this


def unknowns_of(obj: SceneObject) -> Tuple[Unknown, ...]:
    """The anchored constants of an object's position and rotation controllers, as their kinds
    report them (raises :class:`Unsolvable` for a layout the solve cannot invert)."""
    out: List[Unknown] = []
    for spec, kind in ((obj.position, position_kind(obj.position)),
                       (obj.rotation, rotation_kind(obj.rotation))):
        own = getattr(kind, "unknowns", None)
        if own is not None:
            out += own(spec, "")
    return tuple(out)


def _times(obj: SceneObject) -> str:
    return "anchor times " + ", ".join(f"{a.time:g}" for a in obj.anchors)


def solve_anchors(scene: Scene, pointers: Dict[str, str], fail: Callable[[SceneError], None]) -> Scene:
    """The scene with every anchored constant solved (semantics 16). ``pointers``: each object's
    place in the file, for messages; ``fail`` reports an error (raises it, or records it in
    validate mode, where the object is left unsolved and what depends on it is not solved)."""
    todo: Dict[str, Tuple[Unknown, ...]] = {}
    failed: Set[str] = set()

    def refuse(obj: SceneObject, field: str, message: str) -> None:
        ptr = pointers.get(obj.name, "")
        fail(SceneError(f"object {obj.name!r}: {message}", f"{ptr}/{field}" if field else ptr))
        failed.add(obj.name)

    for obj in scene.objects:
        try:
            found = unknowns_of(obj)
        except Unsolvable as e:
            refuse(obj, "", str(e))
            continue
        if not found:
            continue
        for translation, what in ((True, "translation"), (False, "rotation")):
            same = [u.field for u in found if u.translation is translation]
            if len(same) > 1:  # 16.1
                refuse(obj, same[1], f"more than one {what} constant is \"anchor\" ({', '.join(same)}): "
                       f"at most one {what} unknown per object can be solved (semantics 16.1)")
        if obj.name in failed:
            continue
        if not obj.anchors:
            refuse(obj, found[0].field, f"{', '.join(u.field for u in found)} is \"anchor\" but the "
                   "object has no anchors (semantics 16: record its transform at an anchor time)")
            continue
        todo[obj.name] = found
    if not todo:
        return scene
    for level in Dependencies(scene).levels(list(todo)):
        names = [n for n in level if n in todo and n not in failed]
        blocked = [n for n in names if any(d in failed for d in depends_on(scene.object(n)))]
        failed.update(blocked)  # validate mode: what depends on an unsolved object is not solved
        names = [n for n in names if n not in failed]
        if names:
            solved = _solve_level(scene, names, todo, refuse)
            scene = replace(scene, objects=tuple(solved.get(o.name, o) for o in scene.objects))
    return scene


def _solve_level(scene: Scene, names: Sequence[str], todo: Dict[str, Tuple[Unknown, ...]],
                 refuse) -> Dict[str, SceneObject]:
    """Solve objects that do not depend on each other: their dependencies evaluated once at the
    anchor times, then each group of objects with the same controllers' layout and unknowns as
    one array of rows."""
    tb = Timebase.of(scene)
    objs = [scene.object(n) for n in names]
    frames_of = {o.name: np.asarray(tb.unit_to_frames([a.time for a in o.anchors]), dtype=np.float64)
                 for o in objs}
    frames = np.unique(np.concatenate(list(frames_of.values())))
    ev = Evaluator(scene, frames)
    computed = {d for o in objs for d in depends_on(o)
                if scene.has_object(d) or (scene.has_node(d) and scene.node(d).computed)}
    if computed:
        try:
            ev.stream(sorted(computed), lambda *args: None)  # memoized: they are depended on
        except MaxpathError as e:
            for o in objs:
                refuse(o, "", f"what it depends on cannot be evaluated at its anchor times: {e}")
            return {}
    groups: Dict[object, List[SceneObject]] = {}
    for o in objs:
        groups.setdefault((group_key(o), tuple((u.key, u.translation) for u in todo[o.name])), []).append(o)
    out: Dict[str, SceneObject] = {}
    for members in groups.values():
        out.update(_solve_group(ev, members, todo[members[0].name], frames_of, frames, refuse))
    return out


def _solve_group(ev: Evaluator, members: List[SceneObject], unknowns: Tuple[Unknown, ...],
                 frames_of, frames: np.ndarray, refuse) -> Dict[str, SceneObject]:
    counts = [len(o.anchors) for o in members]
    at = np.concatenate([frames_of[o.name] for o in members])
    rows = Rows(np.repeat(np.arange(len(members)), counts), ev.timebase.frame_to_ticks(at),
                np.searchsorted(frames, at))
    anchors = np.array([a.transform for o in members for a in o.anchors], dtype=np.float64)  # (R, 4, 3)
    first = np.concatenate([[0], np.cumsum(counts)])
    alive = list(range(len(members)))

    def guarded(fn, *args):
        try:
            return fn(*args)
        except RowError as e:
            j = int(rows.member[e.row])
            time = members[j].anchors[e.row - first[j]].time
            refuse(members[j], "", f"{e.message} (at anchor time {time:g})")
            return None

    for unknown in sorted(unknowns, key=lambda u: not u.translation):  # 16.1: translation first
        group = guarded(compile_group, members, ev.tables)
        running = None if group is None else guarded(group.enter, rows, ev)
        if group is None or running is None:
            return {}
        if unknown.translation:
            kind = anchored_position(position_kind(members[0].position))
            c = kind.coefficient([o.position for o in members], unknown.key, rows, ev.tables)
            for j in alive:
                lo, hi = first[j], first[j + 1]
                best = lo + int(np.argmax(np.abs(c[lo:hi])))  # the first of the largest |c|
                o = members[j]
                if not abs(c[best]) >= MIN_COEFFICIENT:
                    refuse(o, unknown.field, f"the anchors ({_times(o)}) do not determine "
                           f"{unknown.field}: record one {unknown.needs} (semantics 16.2)")
                    continue
                value = tuple(float(v) for v in (anchors[best, 3] - running.t[best]) / c[best])
                members[j] = replace(o, position=kind.with_constant(o.position, unknown.key, value),
                                     solved=o.solved + _record(o, unknown, value, best - lo))
        else:
            rkind = anchored_rotation(rotation_kind(members[0].rotation))
            scale = group.scale(rows)
            with np.errstate(divide="ignore", invalid="ignore"):
                target3 = anchors[:, :3] / scale[:, :, None]  # S_local^-1 W3: the scale divided out
            flat = ~np.all(scale != 0.0, axis=-1)
            target3[flat] = np.eye(3)
            q, ok = guarded(rkind.solve, group.rotation, [o.rotation for o in members], unknown.key,
                            rows, running, ev, target3) or (None, None)
            if q is None:
                return {}
            ok = ok & ~flat & np.isfinite(q).all(axis=-1)
            for j in alive:
                lo, hi = first[j], first[j + 1]
                o = members[j]
                good = np.flatnonzero(ok[lo:hi])
                if len(good) == 0:
                    refuse(o, unknown.field, f"the anchors ({_times(o)}) do not determine "
                           f"{unknown.field}: at none is the rotation the constraint writes a rotation "
                           "(orthonormal within 1e-6 once the scales are divided out; semantics 16.3)")
                    continue
                best = lo + int(good[0])  # the first anchor whose Rot is a rotation
                value = tuple(float(v) for v in q[best])
                members[j] = replace(o, rotation=rkind.with_constant(o.rotation, unknown.key, value),
                                     solved=o.solved + _record(o, unknown, value, best - lo))
        alive = [j for j in alive if not _unsolved(members[j], unknown)]
        if not alive:
            return {}
    return {members[j].name: members[j] for j in alive}


def _record(obj: SceneObject, unknown: Unknown, value, anchor: int) -> Tuple[Solved, ...]:
    return (Solved(unknown.field, value, obj.anchors[anchor].time),)


def _unsolved(obj: SceneObject, unknown: Unknown) -> bool:
    """The object still has the unknown (it was refused)."""
    return not any(s.field == unknown.field for s in obj.solved)
