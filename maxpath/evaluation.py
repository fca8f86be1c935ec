"""evaluate(scene) -> per-object arrays of frames x world transforms: the evaluation step.

The scheduler (:mod:`maxpath.scheduler`) decides what is evaluated together and in which order;
this module keeps the rows as per-object motions (views of a crowd's batch rows).
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Dict, Iterable, List, Optional, Sequence, Union

import numpy as np

from .diagnostics import Diagnostic
from .model import Scene
from .scheduler import DEFAULT_CHUNK, Evaluator
from .timeline import sample_frames, scene_frames


@dataclass(slots=True)  # a crowd creates one per object
class ObjectMotion:
    """The baked motion of one object: world transforms at each frame (sections 7 and 9)."""
    name: str
    frames: np.ndarray      # (F,) frame numbers (float64; integers unless sub-frames were asked)
    positions: np.ndarray   # (F, 3) world translation
    rotations: np.ndarray   # (F, 3, 3) rows R_local * M': the object's axes in world space
    scale: np.ndarray       # (3,) or (F, 3) local scale, applied in local space on top

    def matrices_between(self, lo: int, hi: int) -> np.ndarray:
        """(hi - lo, 4, 3) world Matrix3s as 3ds Max prints ``$obj.transform`` (rows X Y Z T)."""
        out = np.empty((hi - lo, 4, 3))
        scale = self.scale if self.scale.ndim == 1 else self.scale[lo:hi]
        out[:, :3, :] = self.rotations[lo:hi] * scale[..., :, None]
        out[:, 3, :] = self.positions[lo:hi]
        return out

    @property
    def matrices(self) -> np.ndarray:
        """(F, 4, 3) world Matrix3s."""
        return self.matrices_between(0, len(self.frames))


class Motions(Mapping):
    """Names to :class:`ObjectMotion`, in evaluation order. A crowd's objects are views of their
    batch's rows, made when first asked for: evaluating 10,000 objects does not build 10,000
    Python objects nobody reads."""

    def __init__(self, names: Sequence[str]):
        self._names = list(names)
        self._slots: Dict[str, Any] = {}  # an ObjectMotion, or (batch rows, index) until read

    def _batch(self, names, frames, p, q, s, at):
        """Whole objects ``names`` of one batch: ``names[j]`` is ``p[at[j]]``, ``q[at[j]]`` and
        ``s[j]`` (arrays (objects, frames, ...))."""
        rows = (frames, p, q, s)
        self._slots.update((n, (rows, i, j)) for j, (n, i) in enumerate(zip(names, at, strict=True)))

    def __setitem__(self, name: str, motion: ObjectMotion):
        self._slots[name] = motion

    def __getitem__(self, name: str) -> ObjectMotion:
        v = self._slots[name]
        if isinstance(v, ObjectMotion):
            return v
        (frames, p, q, s), i, j = v
        motion = self._slots[name] = ObjectMotion(name, frames, p[i], q[i], s[j])
        return motion

    def __iter__(self):
        return iter(self._names)

    def __len__(self):
        return len(self._names)


@dataclass
class Evaluation:
    scene: Scene
    fps: float
    frames: np.ndarray
    objects: Mapping[str, ObjectMotion] = field(default_factory=dict)  # a Motions
    warnings: List[Diagnostic] = field(default_factory=list)
    nodes: Mapping[str, ObjectMotion] = field(default_factory=dict)    # computed nodes (version 3)

    def motion(self, name: str) -> ObjectMotion:
        """The motion of an object or a computed node."""
        return self.objects[name] if name in self.objects else self.nodes[name]

    @property
    def entities(self) -> List[str]:
        """Every evaluated name: the objects, then the computed nodes."""
        return list(self.objects) + list(self.nodes)


def check(scene: Scene, frames: Optional[Union[Sequence[float], np.ndarray]] = None) -> List[Diagnostic]:
    """Evaluate every object and computed node at the given frames (default: the scene's range)
    keeping nothing: what the evaluation refuses at a frame (a look-at on a singular matrix, a
    world transform that overflows) raises as it does in a bake, which evaluates the same rows.
    Returns the evaluation's warnings. ``maxpath validate`` runs it on each scene that reads.
    The default frames are the bake's (``timeline.sample_frames``): a range over the bake's
    limit of samples per object is refused as the bake refuses it, before any allocation."""
    at = sample_frames(scene) if frames is None else np.asarray(frames, dtype=np.float64)
    found: List[Diagnostic] = []
    for w in Evaluator(scene, at).stream(scene.computed_names(), lambda members, lo, hi, r: None):
        found += w
    return found


def evaluate(scene: Scene, frames: Optional[Union[Sequence[float], np.ndarray]] = None,
             objects: Optional[Iterable[str]] = None, chunk: int = DEFAULT_CHUNK,
             workers: Optional[int] = None) -> Evaluation:
    """Evaluate every (or the named) object and computed node at the given frames (default: the
    scene's range).

    Returns an :class:`Evaluation` whose ``objects`` (and, for version 3 scenes, ``nodes``: the
    computed nodes) map names to :class:`ObjectMotion`. Entities that share their controllers'
    kinds and parent are evaluated together as one array of (entity, frame) rows, after what
    they depend on; batches run on ``workers`` threads (default: the cores, for large jobs).
    """
    at = scene_frames(scene) if frames is None else np.asarray(frames, dtype=np.float64)
    if objects is None:
        names = scene.computed_names()  # objects first
        object_names, node_names = names[:len(scene.objects)], names[len(scene.objects):]
    else:
        names = scene.select(objects)  # an unknown name: a UsageError naming it, before any work
        object_names = [n for n in names if scene.has_object(n)]
        node_names = [n for n in names if not scene.has_object(n)]
    nf = len(at)
    motions = Motions(object_names)
    node_motions = Motions(node_names)
    long: Dict[int, ObjectMotion] = {}
    # every motion's rows in two arrays made once: the batches' results are copied in, so that
    # the memory a chunk frees is the next chunk's (kept results in between would make the
    # allocator map fresh pages for every chunk), and large arrays get huge pages
    positions = np.empty((len(names), nf, 3))
    rotations = np.empty((len(names), nf, 3, 3))

    def store(members, lo, hi, r):
        nb, n = len(members), hi - lo
        first = members[0]
        rows = slice(first, first + nb) if list(members) == list(range(first, first + nb)) else list(members)
        positions[rows, lo:hi] = r.positions.reshape(nb, n, 3)
        rotations[rows, lo:hi] = r.rotations.reshape(nb, n, 3, 3)
        if nb > 1 or (lo == 0 and hi == nf):  # whole objects
            s = r.scales.reshape(nb, nf, 3)
            batch = [names[i] for i in members]
            target = motions if scene.has_object(batch[0]) else node_motions  # groups are of one kind
            target._batch(batch, at, positions, rotations, s[:, 0].copy() if r.static_scale else s, members)
            return
        m = long.get(first)  # a long object, chunk by chunk
        if m is None:
            m = long[first] = ObjectMotion(names[first], at, positions[first], rotations[first],
                                           np.empty((nf, 3)))
        m.scale[lo:hi] = r.scales

    warnings = Evaluator(scene, at, chunk=chunk, workers=workers).stream(names, store)
    for index, m in long.items():
        if nf and (m.scale[0] == m.scale).all():
            m.scale = m.scale[0].copy()  # a constant local scale is kept once
        (motions if scene.has_object(names[index]) else node_motions)[names[index]] = m
    result = Evaluation(scene=scene, fps=scene.time.fps, frames=at, objects=motions, nodes=node_motions)
    for w in warnings:
        if w:
            result.warnings += w
    return result
