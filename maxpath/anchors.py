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
    dependencies = Dependencies(scene)
    for level in dependencies.levels(list(todo)):
        names = [n for n in level if n in todo and n not in failed]
        if failed:  # validate mode: what depends on an unsolved object is not solved
            failed.update(n for n in names if any(d in failed for d in depends_on(scene.object(n))))
            names = [n for n in names if n not in failed]
        if names:
            solved = _solve_level(scene, names, todo, dependencies.of, refuse)
            scene = replace(scene, objects=tuple(solved.get(o.name, o) for o in scene.objects))
    return scene


def _solve_level(scene: Scene, names: Sequence[str], todo: Dict[str, Tuple[Unknown, ...]],
                 depends: Dict[str, Tuple[str, ...]], refuse) -> Dict[str, SceneObject]:
    """Solve objects that do not depend on each other: their dependencies (``depends``: among
    the computed entities, section 13) evaluated once at the anchor times, then each group of
    objects with the same controllers' layout and unknowns as one array of rows."""
    objs = [scene.object(n) for n in names]
    frames = np.unique(np.asarray(Timebase.of(scene).unit_to_frames(
        [a.time for o in objs for a in o.anchors]), dtype=np.float64))
    ev = Evaluator(scene, frames)
    computed = {d for n in names for d in depends.get(n, ())}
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
        out.update(_solve_group(ev, members, todo[members[0].name], frames, refuse))
    return out


def _first_best(member: np.ndarray, score: np.ndarray, starts: np.ndarray) -> np.ndarray:
    """Per member (rows grouped by member, member-major), the row of the largest score, the
    first in file order on a tie."""
    order = np.lexsort((np.arange(len(score)), -score, member))
    return order[starts]


def _solve_group(ev: Evaluator, members: List[SceneObject], unknowns: Tuple[Unknown, ...],
                 frames: np.ndarray, refuse) -> Dict[str, SceneObject]:
    counts = np.array([len(o.anchors) for o in members])
    times = [a.time for o in members for a in o.anchors]
    at = np.asarray(ev.timebase.unit_to_frames(times), dtype=np.float64)
    member = np.repeat(np.arange(len(members)), counts)
    rows = Rows(member, ev.timebase.frame_to_ticks(at), np.searchsorted(frames, at))
    anchors = np.array([a.transform for o in members for a in o.anchors], dtype=np.float64)  # (R, 4, 3)
    starts = np.concatenate([[0], np.cumsum(counts)[:-1]])
    positions = [o.position for o in members]
    rotations = [o.rotation for o in members]
    records: List[List[Solved]] = [[] for _ in members]
    alive = np.ones(len(members), dtype=bool)

    def guarded(fn, *args):
        try:
            return fn(*args)
        except RowError as e:
            j = int(rows.member[e.row])
            time = members[j].anchors[e.row - starts[j]].time
            refuse(members[j], "", f"{e.message} (at anchor time {time:g})")
            return None

    group = guarded(compile_group, members, ev.tables)
    if group is None:
        return {}
    for unknown in sorted(unknowns, key=lambda u: not u.translation):  # 16.1: translation first
        running = guarded(group.enter, rows, ev)
        if running is None:
            return {}
        if unknown.translation:
            kind = anchored_position(position_kind(positions[0]))
            c = kind.coefficient(positions, unknown.key, rows, ev.tables)
            best = _first_best(member, np.abs(c), starts)  # 16.2: the largest |c|
            ok = np.abs(c[best]) >= MIN_COEFFICIENT
            with np.errstate(divide="ignore", invalid="ignore"):
                values = ((anchors[best, 3] - running.t[best]) / c[best][:, None]).tolist()
            for j in np.flatnonzero(alive).tolist():
                if not ok[j]:
                    refuse(members[j], unknown.field, f"the anchors ({_times(members[j])}) do not "
                           f"determine {unknown.field}: record one {unknown.needs} (semantics 16.2)")
                    alive[j] = False
                    continue
                positions[j] = kind.with_constant(positions[j], unknown.key, values[j])
                records[j].append(Solved(unknown.field, tuple(values[j]), times[best[j]]))
            # the rotation controller receives the solved position: the group's own, compiled again
            group.position = position_kind(positions[0]).compile(positions, ev.tables)
        else:
            rkind = anchored_rotation(rotation_kind(rotations[0]))
            scale = group.scale(rows)
            with np.errstate(divide="ignore", invalid="ignore"):
                target3 = anchors[:, :3] / scale[:, :, None]  # S_local^-1 W3: the scale divided out
            flat = ~np.all(scale != 0.0, axis=-1)
            target3[flat] = np.eye(3)
            solved = guarded(rkind.solve, group.rotation, rotations, unknown.key, rows, running, ev, target3)
            if solved is None:
                return {}
            q, ok = solved
            ok = ok & ~flat & np.isfinite(q).all(axis=-1)
            best = _first_best(member, ok.astype(np.float64), starts)  # 16.3: the first rotation
            values = q[best].tolist()
            for j in np.flatnonzero(alive).tolist():
                if not ok[best[j]]:
                    refuse(members[j], unknown.field, f"the anchors ({_times(members[j])}) do not "
                           f"determine {unknown.field}: at none is the rotation the constraint writes "
                           "a rotation (orthonormal within 1e-6 once the scales are divided out; "
                           "semantics 16.3)")
                    alive[j] = False
                    continue
                rotations[j] = rkind.with_constant(rotations[j], unknown.key, values[j])
                records[j].append(Solved(unknown.field, tuple(values[j]), times[best[j]]))
    return {members[j].name: replace(members[j], position=positions[j], rotation=rotations[j],
                                     solved=members[j].solved + tuple(records[j]))
            for j in np.flatnonzero(alive).tolist()}
