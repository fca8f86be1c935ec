"""The frames a bake or an evaluation samples, and the frame numbers and rate it writes
(semantics.md section 1; output.md's time codes). Numpy only."""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional, Tuple

import numpy as np

from .diagnostics import Diagnostic
from .errors import UsageError
from .model import Scene
from .options import FrameOptions
from .timebase import Timebase


def scene_range(scene: Scene, timebase: Optional[Timebase] = None) -> Tuple[float, float]:
    """time.start and time.end in frames."""
    tb = timebase or Timebase.of(scene)
    start, end = (float(x) for x in tb.unit_to_frames([scene.time.start, scene.time.end]))
    return start, end


def frame_count(start: float, end: float, step: float) -> int:
    """How many frames start, start + step, ... reach end (end kept when it falls on a step,
    up to rounding)."""
    return int(np.floor((end - start) / step + 1e-9)) + 1


def frame_range(start: float, end: float, step: float = 1.0) -> np.ndarray:
    """Frames start, start+step, ... up to end inclusive (end kept when it falls on a step)."""
    if step <= 0:
        raise ValueError("the frame step must be positive")
    count = frame_count(start, end, step)
    if count <= 0:
        return np.zeros(0)
    return start + step * np.arange(count, dtype=np.float64)


def tidy_times(values: np.ndarray) -> np.ndarray:
    """Times as they are meant: a value a few ulps from a short decimal (2.4000000000000004,
    from 3 x 0.8) is that decimal (the nearest double to 2.4); genuine fractions (1/3 of a
    frame) are left exactly as computed. Written time codes and key times go through here."""
    v = np.asarray(values, dtype=np.float64)
    small = np.abs(v) < 1e6  # below it, v x 1e9 is an exact integer count of nanoframes
    r = np.where(small, np.round(np.where(small, v, 0.0), 9), v)
    return np.where(np.abs(v - r) <= 4 * np.spacing(np.abs(v)), r, v)


def scene_frames(scene: Scene) -> np.ndarray:
    """The default baked frames: time.start .. time.end inclusive, step 1 frame (section 1)."""
    return frame_range(*scene_range(scene), 1.0)


@dataclass(frozen=True)
class Timeline:
    """The frames a bake samples (scene frames) and the frame numbers and rate it writes."""
    frames: np.ndarray       # scene frames, evaluated
    out_frames: np.ndarray   # frame numbers written (time codes), same length
    out_fps: float
    warnings: Tuple[Diagnostic, ...] = ()


def output_timeline(scene: Scene, options: FrameOptions = FrameOptions(),
                    timebase: Optional[Timebase] = None) -> Timeline:
    """Scene frames to evaluate and the output frames they are written at.

    ``options.fps`` retimes: output frame k is at k / fps seconds, so the scene is sampled at
    its frames ``k * scene_fps / fps`` over the same seconds. ``options.start_at`` shifts the
    output so that its first frame has that number. Requests past the scene's range are
    evaluated (the curves' out-of-range types apply) with a warning.
    """
    fps = scene.time.fps
    if options.fps is not None and not (1e-3 <= options.fps <= 1e6):
        raise UsageError(f"--fps: expected a frame rate from 0.001 to 1e6, got {options.fps:g}")
    warnings = []
    start, end = scene_range(scene, timebase)
    if options.range is not None:
        a, b, step = options.range
        if a > end or b < start or a < start or b > end:
            warnings.append(Diagnostic(
                "frames-outside-range", f"--frames {a:g}:{b:g} reaches past the scene's range "
                f"{start:g}..{end:g}: frames outside it are evaluated as 3ds Max would (out-of-range "
                "types, the path's ends)"))
        last = a + step * (frame_count(a, b, step) - 1)
        if abs(last - b) > 1e-9 * max(1.0, abs(b)):
            warnings.append(Diagnostic(
                "frames-off-step", f"--frames {a:g}:{b:g}:{step:g}: {b:g} is not on a step from "
                f"{a:g}; the last frame is {last:g}"))
    if options.fps is None or options.fps == fps:
        frames = sample_frames(scene, options, timebase)
        out, out_fps = frames.copy(), fps
    else:
        a, b, step = options.range if options.range is not None else (start, end, 1.0)
        ratio = options.fps / fps
        k0 = math.ceil(a * ratio - 1e-9)
        k1 = math.floor(b * ratio + 1e-9)
        out = sample_frames(scene, FrameOptions((float(k0), float(k1), step), options.substeps,
                                                options.max_frames), timebase)
        frames = out / ratio
        out_fps = float(options.fps)
    if options.start_at is not None:
        out = out - out[0] + options.start_at
    return Timeline(frames, tidy_times(out), out_fps, tuple(warnings))


def sample_frames(scene: Scene, options: FrameOptions = FrameOptions(),
                  timebase: Optional[Timebase] = None) -> np.ndarray:
    """The frames to sample: the scene's range (or ``options.range``) with ``substeps`` samples
    per step, refused before any allocation when over ``options.max_frames``."""
    if options.substeps < 1:
        raise UsageError(f"--substeps must be at least 1, got {options.substeps}")
    if options.range is None:
        start, end = scene_range(scene, timebase)
        step = 1.0
    else:
        start, end, step = options.range
    step = step / options.substeps
    count = frame_count(start, end, step)
    if count > options.max_frames:
        raise UsageError(f"{scene.file or 'scene'}: {count} samples per object is over the limit of "
                         f"{options.max_frames} (raise it with --max-frames)")
    frames = frame_range(start, end, step)
    if len(frames) == 0:
        raise UsageError("no frames to bake (the range is empty)")
    return frames


def frame_ranges_text(frames: np.ndarray, mask: np.ndarray, limit: int = 8) -> str:
    """'3-7, 12, 40-52' for the frames where mask is true (at most ``limit`` runs shown)."""
    idx = np.flatnonzero(mask)
    if len(idx) == 0:
        return ""
    breaks = np.flatnonzero(np.diff(idx) > 1)
    starts = np.concatenate([[idx[0]], idx[breaks + 1]])
    ends = np.concatenate([idx[breaks], [idx[-1]]])
    parts = []
    for s, e in zip(starts[:limit], ends[:limit], strict=True):
        a, b = _fmt(frames[s]), _fmt(frames[e])
        parts.append(a if s == e else f"{a}-{b}")
    if len(starts) > limit:
        parts.append(f"... ({len(starts) - limit} more runs)")
    return ", ".join(parts)


def _fmt(frame: float) -> str:
    return f"{frame:g}" if frame != int(frame) else str(int(frame))
