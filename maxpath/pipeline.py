"""The bake pipeline, one named step each:

    load -> scope -> evaluate -> convert -> relative -> hemispheres -> reduce -> adapt -> write

- :func:`scope`: what a bake writes, decided before any work: the frames (``timeline``), the
  objects and the nodes around them in output order (``output_layout``), the output basis.
- :func:`bake_nodes`: *evaluate* (:class:`~maxpath.scheduler.Evaluator`), then per node
  *convert* and *relative* (:class:`~maxpath.channels.LocalChannels`), *hemispheres*
  (``LocalChannels.assemble``) and *reduce* (:func:`~maxpath.reduce.reduce_node`), node by node
  in output order, so that a streaming writer authors while the rest is evaluated.
- :func:`adapt`: what the format declared it cannot hold (a sheared local in glTF, an animated
  field of view), handled the same way for every format that declares it.
- *write*: the format's writer, chosen from the registry (:mod:`maxpath.formats`) by extension.

The asset modes (:mod:`maxpath.assets`) run the same steps with the user's asset as the parent.
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Callable, Iterator, List, Optional, Sequence, Tuple, Union

import numpy as np

from .atomic import check_target
from .bakedata import BakeData, BakedCamera, BakedNode
from .camera import lens
from .channels import LocalChannels, convert_rigid, relative_locals
from .controllers import Rows
from .convert import OutputBasis, world_to_output
from .diagnostics import Diagnostic
from .errors import OutputError
from .formats import Format, check_options, format_for
from .formats.base import ChunksDisagree
from .hierarchy import sheared_samples_text
from .text import quote
from .model import Camera, Node, Scene, SceneObject
from .options import BakeOptions
from .paths import prepare_paths
from .reduce import reduce_node
from .scheduler import DEFAULT_CHUNK, Evaluator
from .tables import SceneTables
from .timebase import Timebase
from .timeline import Timeline, output_timeline
from .worker import available as worker_available
from .worker import made_in_worker

Progress = Optional[Callable[[str, int, int], None]]  # (stage, done, total)
Check = Optional[Callable[[List[Diagnostic]], None]]  # sees the warnings before writing; may raise


# --- scope: which nodes are written, in which order, at which frames, in which basis ----------

def output_layout(scene: Scene, objects: Sequence[str]) -> List[Tuple[str, str, Optional[str]]]:
    """(name, kind, parent) of every prim to write, parents first (output.md: nested as the
    ``parent`` links say); kind is "object", "computed" (a version 3 node maxpath evaluates) or
    "node" (a node whose world the file gives). Every node of the scene is written when every
    object is; with a selection, the selected entities and their ancestors. Nodes come first,
    then objects (as in version 2), each in file order, a child after its parent."""
    wanted = set()
    everything = set(objects) >= {o.name for o in scene.objects}
    for n in scene.nodes if everything else ():
        wanted.add(n.name)
    for name in objects:
        wanted.add(name)
        p = scene.entity(name).parent
        while p is not None and p not in wanted:
            wanted.add(p)
            p = scene.entity(p).parent
    out: List[Tuple[str, str, Optional[str]]] = []
    placed: set = set()
    nodes: List[Union[Node, SceneObject]] = [n for n in scene.nodes if n.name in wanted]
    objs: List[Union[Node, SceneObject]] = [o for o in scene.objects if o.name in wanted]
    while nodes or objs:  # the readers refuse cycles: each round places at least one item
        progress = False
        for items in (nodes, objs):
            while True:  # passes over one kind, until none of it can be placed
                rest = []
                for item in items:
                    if item.parent is None or item.parent in placed:
                        kind = ("object" if isinstance(item, SceneObject)
                                else "computed" if item.computed else "node")
                        out.append((item.name, kind, item.parent))
                        placed.add(item.name)
                        progress = True
                    else:
                        rest.append(item)
                if len(rest) == len(items):
                    break
                items[:] = rest
        if not progress:
            raise ValueError("cycle in the node hierarchy")
    return out


def selected_objects(scene: Scene, options: BakeOptions) -> List[str]:
    """The entities a bake evaluates: every object and computed node, or the ones named."""
    return scene.select(options.objects)  # an unknown name: a UsageError naming it, before any work


@dataclass(frozen=True)
class BakeScope:
    """What a bake writes, decided before any evaluation."""
    timeline: Timeline
    names: List[str]                      # the objects baked
    layout: List[Tuple[str, str, Optional[str]]]  # every prim: (name, kind, parent), parents first
    basis: OutputBasis
    meters_per_unit: float                # of the output's coordinates
    tables: SceneTables                   # the scene's shared tables (one timebase per bake)

    @property
    def samples(self) -> int:
        return len(self.names) * len(self.timeline.frames)


def scope(scene: Scene, options: BakeOptions, fmt: Format) -> BakeScope:
    timebase = Timebase.of(scene)
    basis, mpu = fmt.family.basis(options.for_format(fmt.family.options), scene.units.meters_per_unit)
    names = selected_objects(scene, options)
    return BakeScope(output_timeline(scene, options.frames, timebase), names, output_layout(scene, names),
                     basis, mpu, SceneTables(scene, timebase))


# --- evaluate -> convert -> relative -> hemispheres -> reduce --------------------------------

def bake_camera(camera: Optional[Camera], frames: np.ndarray, tb: Timebase,
                unit_scale: float, warnings: Optional[List[Diagnostic]] = None,
                name: Optional[str] = None) -> Optional[BakedCamera]:
    """A camera's lens over the bake (section 11), clipping planes in output units; an fov out
    of range at some frames is clamped, with a warning into ``warnings``."""
    if camera is None:
        return None
    _, v, f, clamped = lens(camera, frames, tb)
    if clamped.any() and warnings is not None:
        from .camera import FOV_MAX_DEG, FOV_MIN_DEG
        from .timeline import frame_ranges_text
        warnings.append(Diagnostic("camera-fov-clamped", f"its field of view leaves {FOV_MIN_DEG:g} to "
                                   f"{FOV_MAX_DEG:g} degrees (the fov curve overshoots or extrapolates "
                                   "there): clamped to that range", name,
                                   frames=frame_ranges_text(frames, clamped)))
    return BakedCamera(camera.film_width_mm, camera.film_width_mm / camera.aspect, camera.aspect, f, v,
                       None if camera.near is None else camera.near * unit_scale,
                       None if camera.far is None else camera.far * unit_scale)


class _Bake:
    """One bake's evaluation and conversion state: the evaluator (each entity once), the frames,
    the basis; the steps below use it."""

    def __init__(self, scene: Scene, sc: BakeScope, workers: Optional[int] = None,
                 chunk: int = DEFAULT_CHUNK):
        self.scene, self.scope, self.chunk = scene, sc, chunk
        self.frames = sc.timeline.frames
        self.evaluator = Evaluator(scene, self.frames, sc.tables, chunk, workers)
        self.ticks = self.evaluator.ticks

    def rows(self, lo: int, hi: int) -> Rows:
        return Rows(np.zeros(hi - lo, dtype=np.intp), self.ticks[lo:hi], np.arange(lo, hi))

    def converted(self, name: Optional[str], lo: int, hi: int):
        """Convert: the world of ``name`` (a parent) at frames lo..hi in the output basis."""
        if name is None:
            return None
        m = self.evaluator.at(name, self.rows(lo, hi))
        basis = self.scope.basis.for_item(self.scene.entity(name).camera)
        return world_to_output(m[:, 3], m[:, :3], basis)

    def converted_many(self, parents: Sequence[str], lo: int, hi: int):
        """Convert: the worlds of ``parents[j]`` at frames lo..hi, rows j-major, in the output
        basis (one gather for a crowd's parents)."""
        n = hi - lo
        member = np.repeat(np.arange(len(parents)), n)
        count = len(parents)
        rows = Rows(member, np.tile(self.ticks[lo:hi], count), np.tile(np.arange(lo, hi), count))
        m = self.evaluator.gather(parents, member, rows)
        cams = [self.scene.entity(p).camera is not None for p in parents]
        p, lin = world_to_output(m[:, 3], m[:, :3], self.scope.basis)
        if any(cams):  # a camera parent's local axes are not converted (section 11)
            sel = np.repeat(np.array(cams), n)
            p[sel], lin[sel] = world_to_output(m[sel, 3], m[sel, :3], self.scope.basis.for_camera())
        return p, lin

    def node_world(self, ch: LocalChannels, name: str, parent: Optional[str]) -> None:
        """Evaluate (a version 2 node's given world), convert and relative, chunk by chunk."""
        nb = self.scope.basis.for_item(self.scene.node(name).camera)
        for lo in range(0, len(self.frames), self.chunk):
            hi = min(lo + self.chunk, len(self.frames))
            m = self.evaluator.at(name, self.rows(lo, hi))
            ch.world(lo, hi, m[:, 3], m[:, :3], nb, self.converted(parent, lo, hi))

    def objects(self, part, channels) -> List[Sequence[Diagnostic]]:
        """Evaluate the objects and computed nodes of ``part`` (output layout entries),
        converting their rows into ``channels`` as they come: a top-level crowd at once, factor
        by factor."""
        objects = [k for k, (_, kind, _) in enumerate(part) if kind in ("object", "computed")]
        if not objects:
            return []
        basis = self.scope.basis
        bases = {k: basis.for_item(self.scene.entity(part[k][0]).camera) for k in objects}

        def hook(members, lo, hi, r):
            n = hi - lo
            ks = [objects[m] for m in members]
            shared = {id(bases[k]) for k in ks}
            if len(ks) > 1 and len(shared) == 1 and r.rigid and all(part[k][2] is None for k in ks):
                # a crowd at the top level: the whole batch converted at once
                t, q, sc = convert_rigid(r.positions, r.rotations, r.scales, bases[ks[0]])
                for j, k in enumerate(ks):
                    rows = slice(j * n, (j + 1) * n)
                    channels[k].store(lo, hi, t[rows], q[rows], sc[rows])
                return
            if len(ks) > 1 and len(shared) == 1 and all(part[k][2] is not None for k in ks):
                # a crowd under parents (a crowd's wheels): converted and made relative at once
                p, m = world_to_output(r.positions, r.scales[:, :, None] * r.rotations, bases[ks[0]])
                pp, pm = self.converted_many([part[k][2] for k in ks], lo, hi)
                lp, q, sc, sheared, lm, singular = relative_locals(p, m, pp, pm)
                for j, k in enumerate(ks):
                    rows = slice(j * n, (j + 1) * n)
                    channels[k].store_local(lo, hi, lp[rows], q[rows], sc[rows], sheared[rows], lm[rows],
                                            bool(singular[rows].any()))
                return
            for j, k in enumerate(ks):
                rows = slice(j * n, (j + 1) * n)
                pos, rot, sc = r.positions[rows], r.rotations[rows], r.scales[rows]
                parent = part[k][2]
                if parent is None and r.rigid:  # R_local * R has unit rows: factor by factor
                    channels[k].rigid(lo, hi, pos, rot, sc, bases[k])
                else:
                    channels[k].world(lo, hi, pos, sc[:, :, None] * rot, bases[k],
                                      self.converted(parent, lo, hi))
        found = self.evaluator.stream([part[k][0] for k in objects], hook)
        out: List[Sequence[Diagnostic]] = [()] * len(part)
        for k, w in zip(objects, found, strict=True):
            out[k] = w
        return out

    def top_level(self, name: str, kind: str, camera: Optional[BakedCamera]) -> BakedNode:
        """A node baked with its converted world transform, under World (the fallback for a
        singular parent, and for a sheared local in formats that cannot hold one)."""
        ch = LocalChannels(len(self.frames), keep_linear=True)
        if kind in ("object", "computed"):
            nb = self.scope.basis.for_item(self.scene.entity(name).camera)

            def hook(members, lo, hi, r):
                ch.world(lo, hi, r.positions, r.scales[:, :, None] * r.rotations, nb)
            self.evaluator.stream([name], hook)
        else:
            self.node_world(ch, name, None)
        return ch.assemble(name, kind, None, camera)


# objects evaluated per step of bake_nodes: about this many samples, so that a streamed bake
# has its first nodes early and a crowd of short objects is still one batch
STEP_SAMPLES = 1 << 17
# a bake that hands its nodes to the writer at the end (glTF) takes larger steps, so that each
# step is enough work for the evaluation's thread pool (scheduler.PARALLEL_MIN_WORK), as in
# evaluate(); memory stays bounded by the step
WHOLE_STEP_SAMPLES = 1 << 21


def bake_nodes(scene: Scene, sc: BakeScope, options: BakeOptions, progress: Progress = None,
               workers: Optional[int] = None, chunk: int = DEFAULT_CHUNK,
               state: Optional[_Bake] = None,
               step_samples: int = STEP_SAMPLES) -> Iterator[Tuple[BakedNode, List[Diagnostic]]]:
    """(baked node, its warnings) for every prim of the layout, in order (parents first), made
    step by step: evaluate, convert, relative, hemispheres, reduce."""
    bake_ = state or _Bake(scene, sc, workers, chunk)
    layout, frames, basis = sc.layout, sc.timeline.frames, sc.basis
    index = {name: i for i, (name, _, _) in enumerate(layout)}
    nf = len(frames)
    step = max(1, step_samples // max(nf, 1))
    # the first step is small, so that a writer consuming the nodes starts early
    bounds = [0, min(len(layout), max(1, step // 8 if step_samples <= STEP_SAMPLES else step))]
    while bounds[-1] < len(layout):
        bounds.append(min(len(layout), bounds[-1] + step))
    done = 0
    for s, e in zip(bounds[:-1], bounds[1:], strict=True):
        part = layout[s:e]
        made = LocalChannels.many(nf, [parent is not None or kind == "node" for _, kind, parent in part])
        warnings = [list(w) for w in bake_.objects(part, made)] or [[] for _ in part]
        channels: List[Optional[LocalChannels]] = list(made)
        del made
        for k, (name, kind, parent) in enumerate(part):
            if kind == "node":
                sheared = sc.tables.node_world(name).sheared_samples
                if sheared:
                    warnings[k].append(Diagnostic("sheared-samples", sheared_samples_text(sheared), name))
                bake_.node_world(channels[k], name, parent)  # type: ignore[arg-type]
        for k, (name, kind, parent) in enumerate(part):
            ch = channels[k]
            assert ch is not None
            channels[k] = None  # the node below holds what it needs
            w = warnings[k]
            cam = bake_camera(scene.entity(name).camera, frames, sc.tables.timebase, basis.unit_scale,
                              w, name)
            node = ch.assemble(name, kind, None if parent is None else index[parent], cam)
            if ch.singular:
                w.append(Diagnostic("singular-parent", f"its parent {quote(parent)} is singular (zero "
                                    "scale) at some frames: written at the top level with its world "
                                    "transform", name))
                node = bake_.top_level(name, kind, cam)
            if node.sheared:
                w.append(Diagnostic("sheared-local", "its local transform is sheared (a rotated, "
                                    "non-uniformly scaled parent): USD writes one matrix op, glTF "
                                    "places it at the top level", name))
            node = reduce_node(node, sc.timeline.out_frames, options.reduce, basis.unit_scale)
            done += 1
            if progress:
                progress("evaluating", done, len(layout))
            yield node, w


# --- adapt: what the format cannot hold ---------------------------------------------------------

def adapt(data: BakeData, fmt: Format, state: _Bake, options: BakeOptions) -> None:
    """Apply the format's declared limits (:class:`~maxpath.formats.base.Family`): a sheared
    local moves to the top level with its world transform (semantics 10; its children keep
    their locals relative to it), an animated field of view is written at its first value."""
    if fmt.family.capabilities(options).sheared_local == "top-level":
        for i, node in enumerate(data.nodes):
            if node.sheared and node.parent is not None:
                moved = state.top_level(node.name, node.kind, node.camera)
                moved.matrices = None
                data.nodes[i] = reduce_node(moved, data.frames, options.reduce, state.scope.basis.unit_scale)


# --- the whole bake ----------------------------------------------------------------------------

def _data(scene: Scene, options: BakeOptions, sc: BakeScope) -> BakeData:
    """The BakeData of a scope with its paths and the timeline's warnings; nodes to come."""
    t = sc.timeline
    paths = (prepare_paths(scene, sc.names, t.frames, sc.basis, sc.tables.timebase)
             if options.paths else [])
    return BakeData(t.out_frames, t.out_fps, sc.meters_per_unit, sc.basis.up.upper(), [], paths,
                    list(t.warnings), scene.file, scene_frames=t.frames, scene_fps=scene.time.fps)


def prepare(scene: Scene, options: BakeOptions, fmt: Format, progress: Progress = None,
            sc: Optional[BakeScope] = None, workers: Optional[int] = None) -> BakeData:
    """Every step but write, for one output format: everything its writer needs.
    ``workers``: evaluation threads (1 in a forked worker: the parent's thread pool is not
    there)."""
    sc = sc or scope(scene, options, fmt)
    data = _data(scene, options, sc)
    state = _Bake(scene, sc, workers)
    for node, warnings in bake_nodes(scene, sc, options, progress, state=state,
                                     step_samples=WHOLE_STEP_SAMPLES):
        data.nodes.append(node)
        data.warnings += warnings
    adapt(data, fmt, state, options)
    return data


def prepare_streamed(scene: Scene, options: BakeOptions, fmt: Format, progress: Progress = None,
                     check: Check = None, sc: Optional[BakeScope] = None) -> BakeData:
    """``prepare`` with the nodes still to come: a worker process evaluates them while the
    writer authors the ones it has. The warnings are complete, and ``check`` has seen them, when
    the writer has read the last node (before it saves). For formats that stream and need no
    adaptation."""
    sc = sc or scope(scene, options, fmt)
    data = _data(scene, options, sc)
    total = len(sc.layout)

    def produce():  # in the worker: one thread, the other core authors
        return bake_nodes(scene, sc, options, None, workers=1)

    def nodes():
        for done, (node, warnings) in enumerate(made_in_worker(produce), 1):
            data.warnings += warnings
            if progress:
                progress("evaluating", done, total)
            yield node
        if check:
            check(data.warnings)
        if progress:
            progress("writing", 0, 1)
    data.stream = nodes()
    return data


@dataclass
class BakeReport:
    output: str
    format: str
    objects: int                  # constrained objects baked
    samples: int
    warnings: List[Diagnostic]
    nodes: int = 0                # computed nodes baked (version 3)

    def summary(self) -> str:
        """'3 objects and 5 computed nodes x 101 samples', with the right plurals."""
        from .text import plural
        what = plural(self.objects, "object")
        if self.nodes:
            what += f" and {plural(self.nodes, 'computed node')}"
        return f"{what} x {plural(self.samples, 'sample')}"


# a bake of at least this many samples evaluates in a worker process while a streaming writer
# authors (below it, starting the worker costs more than the overlap saves)
WORKER_MIN_SAMPLES = 200_000


def bake(scene: Scene, output: str, options: BakeOptions = BakeOptions(),
         fmt: Optional[str] = None, progress: Progress = None, check: Check = None,
         worker: Optional[bool] = None, given: Optional[Sequence[str]] = None) -> BakeReport:
    """Bake ``scene`` into ``output`` (format from its extension unless ``fmt``), atomically.

    ``progress(stage, done, total)``, if given, is told as objects are evaluated and when the
    file is being written. ``check(warnings)``, if given, runs before the file is saved (a
    ``--warnings-as-errors`` raises there, and nothing is written). ``worker``: evaluate in a
    worker process while the writer authors (None: when the bake is large, the format streams
    and the platform forks). ``given``: the option fields the user named (the options contract).
    """
    format_ = format_for(output, fmt)
    check_options(format_, options, None, given)
    for written in format_.family.written_files(output, format_.name, options):
        check_target(written, [scene.file] if scene.file else [])
    sc = scope(scene, options, format_)
    chunk = format_.family.chunk_frames(options, len(sc.layout), len(sc.timeline.frames))
    if chunk:
        report = _bake_in_chunks(scene, output, options, format_, sc, chunk, progress, check, worker)
        if report is not None:
            return report
    if worker is None:
        worker = sc.samples >= WORKER_MIN_SAMPLES
    if format_.family.capabilities(options).streams and worker and worker_available():
        data = prepare_streamed(scene, options, format_, progress, check, sc)
    else:
        data = prepare(scene, options, format_, progress, sc)
        if check:
            check(data.warnings)
        if progress:
            progress("writing", 0, 1)
    write(data, output, format_, options)
    return BakeReport(output, format_.name, len(data.objects), len(data.frames), data.warnings,
                      sum(n.kind == "computed" for n in data.nodes))


def _merged(warnings: List[Diagnostic]) -> List[Diagnostic]:
    """One warning per (code, entity, message) across chunks, their frames joined."""
    out: dict = {}
    for w in warnings:
        key = (w.code, w.entity, w.message, w.file)
        if key in out:
            prev = out[key]
            frames = ", ".join(f for f in (prev.frames, w.frames) if f)
            out[key] = Diagnostic(w.code, w.message, w.entity, frames or None, w.file)
        else:
            out[key] = w
    return list(out.values())


def _bake_in_chunks(scene: Scene, output: str, options: BakeOptions, format_: Format, sc: BakeScope,
                    chunk: int, progress: Progress, check: Check,
                    worker: Optional[bool] = None) -> Optional[BakeReport]:
    """A writer that takes the bake in chunks of frames (USD value clips): each chunk is made
    (every step but write) and handed over, then released, so memory is that of one chunk.
    Each chunk holds the first frame of the next as well (the writer's clips interpolate to
    it). None when the writer cannot take this bake in chunks (it is then written whole)."""
    t = sc.timeline
    n = len(t.frames)
    starts = list(range(0, n - 1, chunk))
    found: List[Diagnostic] = []
    counts = {"objects": 0, "nodes": 0}

    if worker is None:
        worker = sc.samples >= WORKER_MIN_SAMPLES
    worker = worker and worker_available()

    def made():
        for k, lo in enumerate(starts):
            hi = min(lo + chunk, n - 1) + 1
            part = replace(sc, timeline=Timeline(t.frames[lo:hi], t.out_frames[lo:hi], t.out_fps,
                                                 t.warnings if k == 0 else ()))
            yield prepare(scene, options, format_, None, part, workers=1 if worker else None)

    # the next chunk is evaluated in a worker process (one thread: a fork has no thread pool)
    # while this one is authored and saved, one chunk ahead at most: memory stays bounded
    source = made_in_worker(made, ahead=1) if worker else made()

    def chunks():
        for k, data in enumerate(source):
            found.extend(data.warnings)
            counts["objects"] = len(data.objects)
            counts["nodes"] = sum(node.kind == "computed" for node in data.nodes)
            if progress:
                progress("evaluating", k + 1, len(starts))
            yield data
        if check:
            check(_merged(found))
        if progress:
            progress("writing", 0, 1)
    try:
        chunk_writer = format_.family.provides.chunk_writer
        assert chunk_writer is not None  # chunk_frames is None without one
        chunk_writer(chunks(), output, format_.name, options, t.out_frames)
    except ChunksDisagree:
        return None
    except OSError as e:
        raise OutputError(f"{output}: cannot write: {e.strerror or e}") from None
    return BakeReport(output, format_.name, counts["objects"], n, _merged(found), counts["nodes"])


def write(data: BakeData, output: str, fmt: Format, options: BakeOptions) -> None:
    """The write step: the format's writer, atomically (it reads a stream to its end)."""
    try:
        fmt.family.writer(data, output, fmt.name, options)
    except OSError as e:
        raise OutputError(f"{output}: cannot write: {e.strerror or e}") from None
    data.complete()


__all__ = ["BakeOptions", "BakeReport", "BakeScope", "bake", "prepare", "scope", "bake_nodes",
           "output_layout", "adapt", "write"]
