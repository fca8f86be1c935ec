"""glTF 2.0 (.gltf, .glb): the family's declaration and its writer's options (light: the
writer, reader and onto-mode modules import numpy)."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

from ...options import opt
from ..base import AssetMode, Family


@dataclass(frozen=True)
class GltfOptions:
    """glTF writer (.gltf, .glb)."""
    markers: bool = opt(False, "glTF: an axis tripod on each object.", cli="--markers")
    embed: bool = opt(True, ".gltf: embed buffers (or write a side .bin).", cli="--embed/--no-embed")
    local_axes: str = opt("convert", "glTF: turn non-camera nodes' local axes to Y up "
                          "(convert, as glTF exporters do) or keep 3ds Max's.",
                          cli="--local-axes", choices=("convert", "keep"))


@dataclass(frozen=True)
class OntoOptions:
    """Onto mode (--onto): the motion added to a copy of the user's glTF model."""
    animation: Optional[str] = opt(None, "--onto: the model's clip the motion joins (default: its "
                                   "first clip, which Blender and most viewers play; a name the "
                                   "model does not have makes a new clip, placed first).",
                                   cli="--animation", metavar="NAME")


def basis(options: GltfOptions, meters_per_unit: float):
    """glTF is Y up in meters, with non-camera local axes converted unless ``--local-axes
    keep`` (output.md): (basis, meters per output unit)."""
    from ...convert import OutputBasis  # numpy: off the command line's start-up path
    return OutputBasis("y", options.local_axes == "convert", meters_per_unit), 1.0


def side_bin(target: str) -> str:
    """Where a .gltf without embedded buffers puts them: ``name.bin`` beside ``name.gltf``."""
    import os
    return os.path.splitext(target)[0] + ".bin"


def side_files(target: str, fmt: str, options) -> tuple:
    """The files a bake writes beside ``target`` (Family.written_files)."""
    return () if fmt != "gltf" or options.for_format(GltfOptions).embed else (side_bin(target),)


FAMILY = Family(
    name="gltf",
    formats=(("gltf", "glTF 2.0 JSON (embedded or side .bin)"), ("glb", "glTF 2.0 binary")),
    options=GltfOptions,
    title="glTF outputs (.gltf, .glb)",
    basis=basis,
    streams=False,
    sheared_local="top-level",
    only_for=(("embed", ("gltf",)),),
    side_files=side_files,
    asset_mode=AssetMode("onto", OntoOptions, accepts=("local_axes", "embed"),
                         module="maxpath.formats.gltf.onto",
                         writes="a glTF model (.glb or .gltf)"),
)
