"""The path shapes a bake draws: spline 0 of every shape its objects follow, in the output's
world space (output.md: USD BasisCurves, glTF line strips; the preview draws them too)."""
from __future__ import annotations

from typing import List, Optional, Sequence

import numpy as np

from .bakedata import BakedPath
from .convert import OutputBasis, points_to_output
from .model import Scene
from .spline import ShapeTransform, apply_matrix, bezier, segment_controls
from .timebase import Timebase


def sample_path(controls: np.ndarray, per_segment: int = 24) -> np.ndarray:
    """Points along Bezier segments (n, 4, 3) for line strips: ``per_segment`` per segment."""
    s = np.linspace(0.0, 1.0, per_segment + 1)[:-1]
    pts = bezier(controls[:, None], np.broadcast_to(s, (len(controls), per_segment))).reshape(-1, 3)
    return np.concatenate([pts, controls[-1:, 3]])


def prepare_paths(scene: Scene, names: Sequence[str], frames: np.ndarray,
                  basis: OutputBasis = OutputBasis(), timebase: Optional[Timebase] = None) -> List[BakedPath]:
    """World-space Bezier controls of spline 0 of every shape the named objects follow."""
    tb = timebase or Timebase.of(scene)
    used: List[str] = []
    for n in names:
        if not scene.has_object(n):
            continue  # a computed node follows no path
        for name in scene.object(n).shapes():
            if name not in used:
                used.append(name)
    out = []
    for shape_name in used:
        shape = scene.shape(shape_name)
        spline = shape.splines[0]
        ctrl = segment_controls(spline)
        if len(ctrl) == 0:
            continue  # a single-knot open spline draws nothing
        st = ShapeTransform(shape.transform, tb)
        mats = st.at(tb.frame_to_ticks(frames if st.static is None else frames[:1]))
        world = points_to_output(apply_matrix(ctrl[None], mats[:, None, None]), basis)  # (T, n, 4, 3)
        out.append(BakedPath(shape_name, spline.closed, world, sample_path(world[0]), st.static is None))
    return out
