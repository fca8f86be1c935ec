"""evaluate(scene) -> per-object arrays of frames x transforms: the pipeline's evaluation step.

Frames are evaluated in chunks so that memory stays linear in the number of frames with a small
constant, whatever the scene.
"""
from __future__ import annotations

import os

from dataclasses import dataclass, field
from typing import Dict, Iterable, List, Optional, Sequence

import numpy as np

from .constraint import CONDITIONS, ObjectEvaluator
from .model import Scene
from .timebase import Timebase

DEFAULT_CHUNK = 1 << 14  # measured: temporaries stay in cache


@dataclass(frozen=True)
class EvalWarning:
    """One condition of one object, with the frames it happened at (collected once per object)."""
    object: str
    message: str
    frames: Optional[str] = None  # "12-40, 97" or None for a warning not tied to frames

    def __str__(self) -> str:
        where = f" (frames {self.frames})" if self.frames else ""
        return f"{self.object}: {self.message}{where}"


@dataclass
class ObjectMotion:
    """The baked motion of one object: world transforms at each frame (semantics.md section 7)."""
    name: str
    frames: np.ndarray      # (F,) frame numbers (float64; integers unless sub-frames were asked)
    positions: np.ndarray   # (F, 3) world translation
    rotations: np.ndarray   # (F, 3, 3) rows: the object's unit axes in world space (R_local * R)
    scale: np.ndarray       # (3,) local scale, applied in local space on top of the rotation

    @property
    def matrices(self) -> np.ndarray:
        """(F, 4, 3) world Matrix3s as 3ds Max prints ``$obj.transform`` (row convention)."""
        out = np.empty((len(self.frames), 4, 3))
        out[:, :3, :] = self.rotations * self.scale[None, :, None]
        out[:, 3, :] = self.positions
        return out


@dataclass
class Evaluation:
    scene: Scene
    fps: float
    frames: np.ndarray
    objects: Dict[str, ObjectMotion] = field(default_factory=dict)
    warnings: List[EvalWarning] = field(default_factory=list)


def scene_range(scene: Scene):
    """time.start and time.end in frames."""
    tb = Timebase(scene.time.fps, scene.time.unit)
    start, end = (float(x) for x in tb.unit_to_frames([scene.time.start, scene.time.end]))
    return start, end


def scene_frames(scene: Scene) -> np.ndarray:
    """The default baked frames: time.start .. time.end inclusive, step 1 frame (section 1)."""
    return frame_range(*scene_range(scene), 1.0)


def frame_range(start: float, end: float, step: float = 1.0) -> np.ndarray:
    """Frames start, start+step, ... up to end inclusive (end kept when it falls on a step)."""
    if step <= 0:
        raise ValueError("the frame step must be positive")
    count = int(np.floor((end - start) / step + 1e-9)) + 1
    if count <= 0:
        return np.zeros(0)
    return start + step * np.arange(count, dtype=np.float64)


def frame_ranges_text(frames: np.ndarray, mask: np.ndarray, limit: int = 8) -> str:
    """'3-7, 12, 40-52' for the frames where mask is true (at most ``limit`` runs shown)."""
    idx = np.flatnonzero(mask)
    if len(idx) == 0:
        return ""
    breaks = np.flatnonzero(np.diff(idx) > 1)
    starts = np.concatenate([[idx[0]], idx[breaks + 1]])
    ends = np.concatenate([idx[breaks], [idx[-1]]])
    parts = []
    for s, e in zip(starts[:limit], ends[:limit]):
        a, b = _fmt(frames[s]), _fmt(frames[e])
        parts.append(a if s == e else f"{a}-{b}")
    if len(starts) > limit:
        parts.append(f"... ({len(starts) - limit} more runs)")
    return ", ".join(parts)


def _fmt(frame: float) -> str:
    return f"{frame:g}" if frame != int(frame) else str(int(frame))


class ObjectStream:
    """One object's evaluation as a stream of chunks, for consumers that need not hold every
    frame's 3x3 matrix (the bake pipeline converts each chunk as it comes)."""

    def __init__(self, scene: Scene, name: str, frames: np.ndarray, tb: Timebase,
                 chunk: int = DEFAULT_CHUNK):
        self.name = name
        self.obj = scene.object(name)
        self.frames = frames
        self.tb = tb
        self.chunk = chunk
        self.evaluator = ObjectEvaluator(scene, self.obj, tb)
        self._masks: Dict[str, np.ndarray] = {}

    def chunks(self):
        """Yield (lo, hi, ChunkResult) over the frames, in order."""
        nf = len(self.frames)
        for lo in range(0, nf, self.chunk):
            hi = min(lo + self.chunk, nf)
            r = self.evaluator.evaluate(self.tb.frame_to_ticks(self.frames[lo:hi]))
            for key, m in r.conditions.items():
                if key not in self._masks:
                    self._masks[key] = np.zeros(nf, dtype=bool)
                self._masks[key][lo:hi] |= m
            yield lo, hi, r

    def warnings(self) -> List[EvalWarning]:
        """The object's warnings, once per condition with frame ranges (after ``chunks``)."""
        out = [EvalWarning(self.name, w) for w in self.evaluator.curve_warnings]
        for key in CONDITIONS:
            m = self._masks.get(key)
            if m is not None and m.any():
                out.append(EvalWarning(self.name, CONDITIONS[key], frame_ranges_text(self.frames, m)))
        return out


def _evaluate_object(scene: Scene, name: str, frames: np.ndarray, tb: Timebase, chunk: int):
    stream = ObjectStream(scene, name, frames, tb, chunk)
    nf = len(frames)
    pos = np.empty((nf, 3))
    rot = np.empty((nf, 3, 3))
    for lo, hi, r in stream.chunks():
        pos[lo:hi] = r.positions
        rot[lo:hi] = r.rotations
    motion = ObjectMotion(name, frames, pos, rot, np.asarray(stream.obj.local_scale, dtype=np.float64))
    return motion, stream.warnings()


# Below this many object-frames a thread pool costs more than it saves.
PARALLEL_MIN_WORK = 200_000


def map_objects(fn, names: Sequence[str], n_frames: int, workers: Optional[int] = None) -> list:
    """``[fn(name) for name in names]``, on threads when the job is large enough to gain:
    numpy releases the GIL in its array loops, and every object is independent."""
    if workers is None:
        big = len(names) * n_frames >= PARALLEL_MIN_WORK
        workers = min(os.cpu_count() or 1, len(names)) if big else 1
    if workers > 1 and len(names) > 1:
        from concurrent.futures import ThreadPoolExecutor
        with ThreadPoolExecutor(workers) as pool:
            return list(pool.map(fn, names))
    return [fn(n) for n in names]


def evaluate(scene: Scene, frames: Optional[Sequence[float]] = None,
             objects: Optional[Iterable[str]] = None, chunk: int = DEFAULT_CHUNK,
             workers: Optional[int] = None) -> Evaluation:
    """Evaluate every (or the named) object at the given frames (default: the scene's range).

    Returns an :class:`Evaluation` whose ``objects`` map names to :class:`ObjectMotion`.
    Objects are evaluated on ``workers`` threads (default: the cores, for large jobs): numpy
    releases the GIL in its array loops, and every object is independent.
    """
    tb = Timebase(scene.time.fps, scene.time.unit)
    frames = scene_frames(scene) if frames is None else np.asarray(frames, dtype=np.float64)
    names = [o.name for o in scene.objects] if objects is None else list(objects)
    for n in names:
        scene.object(n)  # a KeyError for an unknown name, before any work
    done = map_objects(lambda n: _evaluate_object(scene, n, frames, tb, chunk), names,
                       len(frames), workers)
    result = Evaluation(scene=scene, fps=scene.time.fps, frames=frames)
    for name, (motion, warnings) in zip(names, done):
        result.objects[name] = motion
        result.warnings += warnings
    return result
