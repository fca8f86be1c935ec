"""Tracks: per-object world transforms at frames, whatever they came from (a scene evaluated on
the fly, a USD file, a glTF file), in 3ds Max's axes (Z up) with known units, for comparison."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Dict

import numpy as np


@dataclass
class Track:
    frames: np.ndarray      # (F,)
    positions: np.ndarray   # (F, 3) Z up, in ``meters_per_unit`` units
    rotations: np.ndarray   # (F, 3, 3) row-vector rotations, scale removed


@dataclass
class TrackSet:
    label: str
    meters_per_unit: float
    tracks: Dict[str, Track]
    fps: float | None = None
    frame_tolerance: float = 1e-6  # frames this close are one frame (glTF stores float32 times)

    def in_units(self, meters_per_unit: float) -> "TrackSet":
        f = self.meters_per_unit / meters_per_unit
        if f == 1.0:
            return self
        return TrackSet(self.label, meters_per_unit,
                        {n: Track(t.frames, t.positions * f, t.rotations) for n, t in self.tracks.items()},
                        self.fps, self.frame_tolerance)


def split_scale(m3: np.ndarray):
    """(F, 3, 3) rows with scale -> (unit rotation rows, (F, 3) row norms)."""
    s = np.linalg.norm(m3, axis=2)
    return m3 / np.where(s > 0, s, 1.0)[:, :, None], s


def from_evaluation(ev, label: str) -> TrackSet:
    tracks = {n: Track(m.frames, m.positions, m.rotations) for n, m in ev.objects.items()}
    return TrackSet(label, ev.scene.units.meters_per_unit, tracks, ev.fps)


def load_tracks(path: str, frames=None, lenient: bool = False, limits=None) -> TrackSet:
    """A scene (.json/.xml, evaluated), a USD file or a glTF file as tracks.

    With ``frames``, every source is sampled at those frames (files interpolate between their
    samples as their players do); otherwise at its own frames (a scene: its time range).
    """
    import os
    ext = os.path.splitext(path)[1].lower()
    if ext in (".usda", ".usdc", ".usdz", ".usd"):
        from .writers.usd import read_tracks
        return read_tracks(path, frames)
    if ext in (".gltf", ".glb"):
        from .writers.gltf import read_tracks
        return read_tracks(path, frames)
    from .evaluation import evaluate
    from .readers import Limits, load_scene
    scene = load_scene(path, strict=not lenient, limits=limits or Limits())
    return from_evaluation(evaluate(scene, frames=frames), path)
