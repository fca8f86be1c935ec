"""glTF's options and the rules that follow from them alone (light: no numpy): the writer's
and onto mode's typed options, the basis rule, the side .bin of a .gltf."""
from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Optional, Tuple

from ...options import opt

if TYPE_CHECKING:  # types only: this module stays light
    from ...convert import OutputBasis
    from ...options import BakeOptions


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


def basis(options: GltfOptions, meters_per_unit: float) -> Tuple[OutputBasis, float]:
    """glTF is Y up in meters, with non-camera local axes converted unless ``--local-axes
    keep`` (output.md): (basis, meters per output unit)."""
    from ...convert import OutputBasis  # numpy: off the command line's start-up path
    return OutputBasis("y", options.local_axes == "convert", meters_per_unit), 1.0


def side_bin(target: str) -> str:
    """Where a .gltf without embedded buffers puts them: ``name.bin`` beside ``name.gltf``."""
    import os
    return os.path.splitext(target)[0] + ".bin"


def side_files(target: str, ext: str, options: BakeOptions) -> Tuple[str, ...]:
    """The files a bake writes beside ``target`` (Family.written_files)."""
    return () if ext != "gltf" or options.for_format(GltfOptions).embed else (side_bin(target),)
