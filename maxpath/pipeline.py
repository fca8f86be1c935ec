"""The bake pipeline: load -> evaluate -> convert basis and units -> fix quaternion hemispheres
-> write. Each step is a function; writers are chosen from a table keyed by file extension."""
from __future__ import annotations

import os
from dataclasses import dataclass, field
from typing import Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np

from .convert import Z_TO_Y_UP, fix_hemispheres, quaternions_to_rows, rows_to_quaternions
from .errors import UsageError
from .evaluation import frame_range, scene_range
from .model import Scene
from .spline import ShapeTransform, apply_matrix, bezier, segment_controls
from .timebase import Timebase

FORMATS = ("usda", "usdc", "usdz", "gltf", "glb")


@dataclass(frozen=True)
class BakeOptions:
    """What to bake and how; defaults follow output.md."""
    frames: Optional[Tuple[float, float, float]] = None  # (start, end, step) in frames
    substeps: int = 1             # samples per frame step
    objects: Optional[Sequence[str]] = None
    up_axis: str = "z"            # USD: "z" (3ds Max's own) or "y"; glTF is always Y up
    xform: str = "ops"            # USD: "ops" (translate/orient/scale) or "matrix"
    paths: bool = True            # write the path shapes
    markers: bool = False         # glTF: an axis tripod mesh on each object
    embed: bool = True            # .gltf: buffers embedded as data URIs (else a side .bin)
    max_frames: int = 10_000_000  # refuse larger bakes (frames x substeps)
    reduce: bool = False          # drop samples that interpolation reproduces within tolerance
    reduce_pos: float = 0.004     # scene units (0.1 mm at the default 1 unit = 1 inch)
    reduce_rot_deg: float = 0.1


@dataclass
class BakedObject:
    """One object's samples in the output's basis and units, ready for a writer."""
    name: str
    positions: np.ndarray    # (F, 3)
    quaternions: np.ndarray  # (F, 4) [x, y, z, w], one hemisphere (dot >= 0 between samples)
    scale: np.ndarray        # (3,)
    pos_keys: Optional[np.ndarray] = None  # sample indices kept by --reduce (None: all)
    rot_keys: Optional[np.ndarray] = None

    @property
    def has_scale(self) -> bool:
        return not np.allclose(self.scale, 1.0, rtol=0, atol=0)

    def matrices4(self) -> np.ndarray:
        """(F, 4, 4) row-vector matrices (USD's GfMatrix4d convention)."""
        out = np.zeros((len(self.positions), 4, 4))
        out[:, :3, :3] = quaternions_to_rows(self.quaternions) * self.scale[None, :, None]
        out[:, 3, :3] = self.positions
        out[:, 3, 3] = 1.0
        return out


@dataclass
class BakedPath:
    """Spline 0 of a shape used by a constraint, in the output's basis and units."""
    name: str
    closed: bool
    controls: np.ndarray            # (T, n_segments, 4, 3): per time sample (T = 1 if static)
    animated: bool


@dataclass
class BakeData:
    scene: Scene
    frames: np.ndarray
    fps: float
    meters_per_unit: float          # of the output's coordinates
    up_axis: str                    # "Z" or "Y"
    objects: List[BakedObject]
    paths: List[BakedPath]
    warnings: List[str] = field(default_factory=list)
    source_file: Optional[str] = None


def bake_frames(scene: Scene, options: BakeOptions) -> np.ndarray:
    """The frames to sample: the scene range (or --frames) with ``substeps`` samples per step."""
    if options.substeps < 1:
        raise UsageError(f"--substeps must be at least 1, got {options.substeps}")
    if options.frames is None:
        start, end = scene_range(scene)  # no allocation before the limit is checked
        step = 1.0
    else:
        start, end, step = options.frames
    count = int(np.floor((end - start) / (step / options.substeps) + 1e-9)) + 1
    if count > options.max_frames:
        raise UsageError(f"{scene.file or 'scene'}: {count} samples per object is over the limit of "
                         f"{options.max_frames} (raise it with --max-frames)")
    frames = frame_range(start, end, step / options.substeps)
    if len(frames) == 0:
        raise UsageError("no frames to bake (the range is empty)")
    return frames


def convert_basis(positions, rotations, up_axis: str, unit_scale: float = 1.0):
    """Positions and row rotations in the output basis ("z": unchanged; "y": p C, C^T R C)."""
    if up_axis == "y":
        c = Z_TO_Y_UP
        positions = positions @ c
        rotations = np.matmul(np.matmul(c.T, rotations), c)
    if unit_scale != 1.0:
        positions = positions * unit_scale
    return positions, rotations


def convert_scale(scale: np.ndarray, up_axis: str) -> np.ndarray:
    """A local scale under the basis change: C^T diag(s) C = diag(sx, sz, sy) for Y up."""
    return scale[[0, 2, 1]] if up_axis == "y" else scale


def _prepare_object(scene: Scene, name: str, frames: np.ndarray, up_axis: str, unit_scale: float):
    """Evaluate one object chunk by chunk, converting each chunk to the output basis and to
    quaternions at once: a bake never holds a 3x3 matrix per frame."""
    from .evaluation import ObjectStream
    tb = Timebase(scene.time.fps, scene.time.unit)
    stream = ObjectStream(scene, name, frames, tb)
    nf = len(frames)
    pos = np.empty((nf, 3))
    quats = np.empty((nf, 4))
    for lo, hi, r in stream.chunks():
        p, rot = convert_basis(r.positions, r.rotations, up_axis, unit_scale)
        pos[lo:hi] = p
        quats[lo:hi] = rows_to_quaternions(rot)
    scale = convert_scale(np.asarray(stream.obj.local_scale, dtype=np.float64), up_axis)
    return BakedObject(name, pos, fix_hemispheres(quats), scale), stream.warnings()


Progress = Optional[Callable[[str, int, int], None]]  # (stage, done, total)


def prepare_objects(scene: Scene, names: Sequence[str], frames: np.ndarray, up_axis: str,
                    unit_scale: float, progress: Progress = None):
    """(baked objects, warnings) for ``names``, evaluated on threads for large jobs."""
    from .evaluation import map_objects
    count = [0]

    def work(n):
        out = _prepare_object(scene, n, frames, up_axis, unit_scale)
        count[0] += 1
        if progress:
            progress("evaluating", count[0], len(names))
        return out

    done = map_objects(work, names, len(frames))
    return [d[0] for d in done], [w for d in done for w in d[1]]


def prepare_paths(scene: Scene, names: Sequence[str], frames: np.ndarray, up_axis: str,
                  unit_scale: float) -> List[BakedPath]:
    """World-space Bezier controls of spline 0 of every shape the baked objects follow."""
    tb = Timebase(scene.time.fps, scene.time.unit)
    used: List[str] = []
    for n in names:
        for p in scene.object(n).path_constraint.paths:
            if p.shape not in used:
                used.append(p.shape)
    out = []
    for shape_name in used:
        shape = scene.shape(shape_name)
        spline = shape.splines[0]
        ctrl = segment_controls(spline)
        if len(ctrl) == 0:
            continue  # a single-knot open spline draws nothing
        st = ShapeTransform(shape.transform, tb)
        mats = st.at(tb.frame_to_ticks(frames if st.static is None else frames[:1]))
        world = apply_matrix(ctrl[None], mats[:, None, None])  # (T, n, 4, 3)
        if up_axis == "y":
            world = world @ Z_TO_Y_UP
        out.append(BakedPath(shape_name, spline.closed, world * unit_scale, st.static is None))
    return out


def reduce_objects(objects: List[BakedObject], frames: np.ndarray, pos_tol: float,
                   rot_tol_deg: float) -> None:
    """Key reduction step: choose the samples each channel keeps (first and last always)."""
    from .reduce import reduce_keys
    for o in objects:
        o.pos_keys = reduce_keys(frames, o.positions, pos_tol, "lerp")
        o.rot_keys = reduce_keys(frames, o.quaternions, rot_tol_deg, "slerp")


def sample_path(path: BakedPath, time_index: int = 0, per_segment: int = 24) -> np.ndarray:
    """Points along a baked path (for line strips): ``per_segment`` per Bezier segment."""
    ctrl = path.controls[time_index]
    s = np.linspace(0.0, 1.0, per_segment + 1)[:-1]
    pts = bezier(ctrl[:, None], np.broadcast_to(s, (len(ctrl), per_segment))).reshape(-1, 3)
    return np.concatenate([pts, ctrl[-1:, 3]])


def prepare(scene: Scene, options: BakeOptions, fmt: str, progress: Progress = None) -> BakeData:
    """Evaluate and convert for one output format ("usd" or "gltf")."""
    frames = bake_frames(scene, options)
    names = [o.name for o in scene.objects] if options.objects is None else list(options.objects)
    for n in names:
        scene.object(n)
    if fmt == "gltf":
        up, unit_scale, mpu = "y", scene.units.meters_per_unit, 1.0
    else:
        up, unit_scale, mpu = options.up_axis, 1.0, scene.units.meters_per_unit
    objects, warnings = prepare_objects(scene, names, frames, up, unit_scale, progress)
    if options.reduce:
        reduce_objects(objects, frames, options.reduce_pos * unit_scale, options.reduce_rot_deg)
    paths = prepare_paths(scene, names, frames, up, unit_scale) if options.paths else []
    return BakeData(scene, frames, scene.time.fps, mpu, up.upper(), objects, paths,
                    [str(w) for w in warnings], scene.file)


# --- writers, by extension --------------------------------------------------------------------

def _usd(data, path, fmt, options):
    from .writers import usd  # lazy: pxr costs ~0.2 s to import
    usd.write(data, path, fmt, options)


def _gltf(data, path, fmt, options):
    from .writers import gltf
    gltf.write(data, path, fmt, options)


WRITERS: Dict[str, Tuple[str, Callable]] = {
    "usda": ("usd", _usd), "usdc": ("usd", _usd), "usdz": ("usd", _usd),
    "gltf": ("gltf", _gltf), "glb": ("gltf", _gltf),
}


def format_of(path: str, override: Optional[str] = None) -> str:
    fmt = (override or os.path.splitext(path)[1].lstrip(".")).lower()
    if fmt not in WRITERS:
        raise UsageError(f"{path}: cannot tell the output format from the extension "
                         f"(expected one of: {', '.join('.' + f for f in FORMATS)}; or use --format)")
    return fmt


@dataclass
class BakeReport:
    output: str
    format: str
    objects: int
    samples: int
    warnings: List[str]


def bake(scene: Scene, output: str, options: BakeOptions = BakeOptions(),
         fmt: Optional[str] = None, progress: Progress = None) -> BakeReport:
    """Bake ``scene`` into ``output`` (format from its extension unless ``fmt``), atomically.

    ``progress(stage, done, total)``, if given, is told as objects are evaluated and when the
    file is being written.
    """
    from .atomic import check_target
    fmt = format_of(output, fmt)
    check_target(output, [scene.file] if scene.file else [])
    family, writer = WRITERS[fmt]
    data = prepare(scene, options, family, progress)
    if progress:
        progress("writing", 0, 1)
    try:
        writer(data, output, fmt, options)
    except OSError as e:
        from .errors import OutputError
        raise OutputError(f"{output}: cannot write: {e.strerror or e}") from None
    return BakeReport(output, fmt, len(data.objects), len(data.frames), data.warnings)


__all__ = ["BakeOptions", "BakeData", "BakedObject", "BakedPath", "bake", "prepare",
           "format_of", "sample_path"]
