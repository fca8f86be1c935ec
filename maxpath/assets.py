"""The motion onto the user's own asset (output.md: override and onto modes).

The same steps as a plain bake (:mod:`maxpath.pipeline`), with the user's asset in place of the
written hierarchy: each baked object is matched to a prim or node of the asset
(:mod:`maxpath.matching`), its world is made relative to that prim's parent as it composes in
the asset, and the format family's asset mode (``maxpath.formats.usd.over``,
``maxpath.formats.gltf.onto``) writes the result beside the asset, which is never modified.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from .atomic import check_target
from .bakedata import BakeData
from .channels import LocalChannels
from .convert import world_to_output
from .diagnostics import Diagnostic
from .errors import OutputError, UsageError
from .formats import asset_mode, check_options, family_of_mode, format_for
from .matching import Matching, resolve
from .model import Scene
from .options import BakeOptions
from .pipeline import BakeReport, Check, bake_camera, selected_objects
from .reduce import reduce_node
from .scheduler import Evaluator
from .tables import SceneTables
from .timebase import Timebase
from .text import listing, quote
from .timeline import output_timeline


@dataclass(frozen=True)
class AssetTarget:
    """Where the motion goes instead of a file of its own: ``mode`` "over" (a USD stage) or
    "onto" (a glTF model), and the ``--map`` entries."""
    mode: str
    path: str
    mapping: Tuple[Tuple[str, Union[str, int]], ...] = ()  # 3ds Max name -> prim path, node name or index


@dataclass
class DryRun:
    """What a bake onto an asset would do (``--dry-run`` prints it)."""
    mapping: List[str]
    changes: List[str]


def _match(scene: Scene, names: Sequence[str], asset, target: AssetTarget, field_name: str) -> Matching:
    known = [o.name for o in scene.objects] + [n.name for n in scene.nodes]
    unknown = [k for k, _ in target.mapping if k not in known]
    if unknown:
        raise UsageError(f"--map: {listing(unknown, show=quote)} not in the scene "
                         f"(objects and nodes: {listing(known)})")
    sources = [(n, getattr(scene.entity(n), field_name)) for n in names]
    return resolve(sources, asset.candidates(), dict(target.mapping), asset.path, asset.lookup,
                   field_name, asset.normalize, asset.prefer)


def _depth(asset, key) -> int:
    d = 0
    while (key := asset.parent_of(key)) is not None:
        d += 1
    return d


def parent_worlds(asset, key, matched: Dict, worlds: Dict, frames: np.ndarray, fps: float) -> np.ndarray:
    """(F, 4, 4) the world of a matched prim's parent **as the result composes** (output.md,
    version 3 additions): where an ancestor is matched too, its world is maxpath's (``worlds``),
    times the asset's own locals of the prims between; otherwise the asset's own composition."""
    parent = asset.parent_of(key)
    ancestor = parent
    while ancestor is not None and ancestor not in matched:
        ancestor = asset.parent_of(ancestor)
    if ancestor is None:
        return asset.parent_worlds(key, frames, fps)
    if parent == ancestor:
        return worlds[ancestor]
    chain = asset.local_chain(parent, ancestor, frames, fps)
    if chain is None:  # a prim between resets the transform stack: the ancestor does not reach it
        return asset.parent_worlds(key, frames, fps)
    return np.matmul(chain, worlds[ancestor])


def bake_onto_asset(scene: Scene, output: str, target: AssetTarget, options: BakeOptions = BakeOptions(),
                    fmt: Optional[str] = None, dry_run: bool = False, check: Check = None,
                    given: Optional[Sequence[str]] = None):
    """Bake ``scene`` onto the asset of ``target`` into ``output``, atomically. Returns a
    :class:`~maxpath.pipeline.BakeReport`, or a :class:`DryRun` with ``dry_run``."""
    mode = asset_mode(target.mode)
    family = family_of_mode(mode)
    format_ = format_for(output, fmt)
    if format_.family is not family:
        raise UsageError(f"{output}: --{target.mode} writes {mode.writes}")
    check_options(format_, options, mode, given)
    written = format_.family.written_files(output, format_.name, options)
    for file in written:
        check_target(file, [scene.file] if scene.file else [])
        check_target(file, [target.path], f"the asset {target.path}")
    asset = mode.open(target.path)
    # -o never replaces a file the asset uses: its layers, references, payloads, textures, buffers
    for file in written:
        check_target(file, sorted(asset.files()), f"a file the asset {target.path} uses")
    names = selected_objects(scene, options)
    matching = _match(scene, names, asset, target, asset.match_field)
    keys = [asset.key(m.target) for m in matching.matches]
    timebase = Timebase.of(scene)  # one per bake
    timeline = output_timeline(scene, options.frames, timebase)
    frames, out_frames, out_fps = timeline.frames, timeline.out_frames, timeline.out_fps
    if options.frames.start_at is not None and len(out_frames):
        asset.anchor(options.frames.start_at, float(out_frames[0]))
    basis = asset.basis(scene.units.meters_per_unit, options)
    evaluator = Evaluator(scene, frames, SceneTables(scene, timebase))
    nf = len(frames)
    warnings: List[Diagnostic] = list(timeline.warnings) + list(asset.diagnostics)
    # evaluate and convert: every matched entity's world in the asset's basis and units
    converted: Dict[str, np.ndarray] = {}
    bases = {n: basis.for_item(scene.entity(n).camera) for n in names}

    def hook(members, lo, hi, r):
        n = hi - lo
        for j, i in enumerate(members):
            rows = slice(j * n, (j + 1) * n)
            name = names[i]
            w = converted.get(name)
            if w is None:
                w = converted[name] = np.zeros((nf, 4, 4))
                w[:, 3, 3] = 1.0
            p, m = world_to_output(r.positions[rows], r.scales[rows][:, :, None] * r.rotations[rows],
                                   bases[name])
            w[lo:hi, :3, :3], w[lo:hi, 3, :3] = m, p
    for found in evaluator.stream(names, hook):
        warnings += found
    # relative: each matched prim against its parent as the result composes, ancestors first
    key_of = dict(zip(names, keys, strict=True))
    matched = {key: name for name, key in key_of.items()}
    worlds: Dict = {}
    nodes = {}
    for name in sorted(names, key=lambda n: _depth(asset, key_of[n])):
        key = key_of[name]
        if why := asset.moving_ancestor(key, matched):
            raise OutputError(f"{asset.path}: {name}: {why}")
        worlds[key] = converted[name]
        pw = parent_worlds(asset, key, matched, worlds, out_frames, out_fps)
        ch = LocalChannels(nf, keep_linear=True)
        w = converted[name]
        ch.local(0, nf, w[:, 3, :3], w[:, :3, :3], (pw[:, 3, :3], pw[:, :3, :3]))
        if ch.singular:
            raise OutputError(f"{name}: its parent in the asset is singular (zero scale) at some "
                              "frames: the motion cannot be written relative to it")
        kind = "object" if scene.has_object(name) else "computed"
        node = ch.assemble(name, kind, None, bake_camera(scene.entity(name).camera, frames, timebase,
                                                         basis.unit_scale, warnings, name))
        if node.sheared:
            if family.capabilities(options).sheared_local != "matrix":
                raise OutputError(f"{name}: its local transform under the asset's parent is sheared "
                                  f"(a rotated, non-uniformly scaled parent): {family.title} cannot hold it")
            warnings.append(Diagnostic("sheared-local", "its local transform under the asset's parent "
                                       "is sheared: written as one matrix op", name))
        nodes[name] = reduce_node(node, out_frames, options.reduce, basis.unit_scale)
    if check:
        check(warnings)
    # a dry run goes as far as the bake (every check, the whole output built) and writes nothing
    data = BakeData(out_frames, out_fps, scene.units.meters_per_unit / basis.unit_scale, basis.up.upper(),
                    [nodes[n] for n in names], [], warnings, scene.file, scene_frames=frames,
                    scene_fps=scene.time.fps)
    changes = asset.write([key_of[n] for n in names], data, output, format_.name, options, dry_run)
    if dry_run:
        return DryRun(matching.describe(), changes)
    return BakeReport(output, format_.name, sum(scene.has_object(n) for n in names), len(frames), warnings,
                      sum(not scene.has_object(n) for n in names))
