"""Camera lenses (scene format version 2): semantics.md section 11. Numpy only."""
from __future__ import annotations

import numpy as np

from .curves import compile_curve
from .model import Camera
from .timebase import Timebase


def horizontal_fov(fov_deg: np.ndarray, fov_type: str, aspect: float) -> np.ndarray:
    """The horizontal field of view h in radians from 3ds Max's ``fov`` and ``fovType``."""
    f = np.radians(np.asarray(fov_deg, dtype=np.float64))
    if fov_type == "horizontal":
        return f
    if fov_type == "vertical":
        return 2.0 * np.arctan(aspect * np.tan(f / 2.0))
    return 2.0 * np.arctan(aspect * np.tan(f / 2.0) / np.sqrt(1.0 + aspect * aspect))


def vertical_fov(h: np.ndarray, aspect: float) -> np.ndarray:
    """v = 2 atan(tan(h/2) / a)."""
    return 2.0 * np.arctan(np.tan(h / 2.0) / aspect)


def focal_length(h: np.ndarray, film_width_mm: float) -> np.ndarray:
    """f = (W / 2) / tan(h/2), millimetres."""
    return (film_width_mm / 2.0) / np.tan(h / 2.0)


# A field of view the outputs can hold (a maxpath rule: 3ds Max's own limits are its UI's): an
# fov curve that overshoots or extrapolates past (0, 180) degrees at a baked frame, or a key
# of 1e-300, is clamped here, with a warning, rather than written as an infinite focal length.
FOV_MIN_DEG, FOV_MAX_DEG = 1e-3, 179.999


def lens(camera: Camera, frames: np.ndarray, tb: Timebase):
    """(horizontal fov (F,), vertical fov (F,), focal length (F,), clamped (F,) bool) at the
    frames' ticks; ``clamped`` marks the frames whose fov was brought into range."""
    fov = compile_curve(camera.fov, tb)(tb.frame_to_ticks(frames))
    clamped = ~((fov >= FOV_MIN_DEG) & (fov <= FOV_MAX_DEG))
    fov = np.clip(np.nan_to_num(fov, nan=FOV_MIN_DEG), FOV_MIN_DEG, FOV_MAX_DEG)
    h = horizontal_fov(fov, camera.fov_type, camera.aspect)
    return h, vertical_fov(h, camera.aspect), focal_length(h, camera.film_width_mm), clamped
