"""An offline HTML page (.html): the page ``maxpath view`` writes, as an output of ``bake`` and
``batch`` (``bake scene.json -o shot.html``). A write-only family (formats.base): the page embeds
the .glb the glTF writer makes from the same bake (glTF's basis and what glTF can hold), so its
basis and capabilities are glTF's defaults; it has no options of its own and no reader."""
from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Tuple

from ..base import Capabilities, Family, Provides
from ..gltf.options import GltfOptions
from ..gltf.options import basis as gltf_basis

if TYPE_CHECKING:  # types only: this module stays light
    from ...bakedata import BakeData
    from ...convert import OutputBasis
    from ...options import BakeOptions


@dataclass(frozen=True)
class HtmlOptions:
    """The page (.html): the .glb it embeds is written with glTF's default options."""


def basis(options: HtmlOptions, meters_per_unit: float) -> Tuple[OutputBasis, float]:
    """glTF's: the page holds a .glb (Y up, metres, non-camera local axes converted)."""
    return gltf_basis(GltfOptions(), meters_per_unit)


def write_page(data: BakeData, target: str, ext: str, options: BakeOptions) -> None:
    from ...atomic import write_bytes_atomic
    from .page import data_page  # lazy: numpy
    write_bytes_atomic(target, data_page(data, options))


FAMILY = Family(
    name="html",
    title="HTML pages (.html)",
    formats=(("html", "an offline page that plays the bake (maxpath view; three.js, embedded .glb)"),),
    options=HtmlOptions,
    basis=basis,
    provides=Provides(writer=write_page),
    capabilities=Capabilities(streams=False, sheared_local="top-level"),
)

__all__ = ["HtmlOptions", "FAMILY"]
