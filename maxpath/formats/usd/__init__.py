"""USD (.usda, .usdc, .usdz): the family's declaration and its writer's options (light: the
writer, reader and override-mode modules import pxr)."""
from __future__ import annotations

from dataclasses import dataclass

from ...options import opt
from ..base import AssetMode, Family


@dataclass(frozen=True)
class UsdOptions:
    """USD writer (.usda, .usdc, .usdz)."""
    up_axis: str = opt("z", "USD up axis: a world-only change (glTF is always Y up).",
                       cli="--up-axis", choices=("z", "y"))
    xform: str = opt("ops", "USD: translate/orient/scale ops, or one matrix op.", cli="--xform",
                     choices=("ops", "matrix"))


@dataclass(frozen=True)
class OverOptions:
    """Override mode (--over): a layer of overs on the user's USD stage."""
    include: bool = opt(True, "--over: list the asset as the layer's sublayer (--no-include: "
                        "leave it out, for users who assemble layers themselves).",
                        cli="--include/--no-include")


def basis(options: UsdOptions, meters_per_unit: float):
    """USD keeps the scene's units and 3ds Max's up axis unless ``--up-axis y``, a world-only
    change (output.md): (basis, meters per output unit)."""
    from ...convert import OutputBasis  # numpy: off the command line's start-up path
    return OutputBasis(options.up_axis, False, 1.0), meters_per_unit


def contradictions(fmt: str, options: OverOptions):
    """A package holds everything it uses: a .usdz layer always contains its asset."""
    if fmt == "usdz" and not options.include:
        return ("--no-include: a .usdz package must contain the asset it overrides (a package "
                "cannot refer to files beside it); write .usda or .usdc to leave the asset out")
    return None


FAMILY = Family(
    name="usd",
    formats=(("usda", "USD text"), ("usdc", "USD crate (binary)"), ("usdz", "USD package")),
    options=UsdOptions,
    title="USD outputs (.usda, .usdc, .usdz)",
    basis=basis,
    streams=True,
    sheared_local="matrix",
    asset_mode=AssetMode("over", OverOptions, accepts=(), module="maxpath.formats.usd.over",
                         writes="a USD layer (.usda, .usdc or .usdz)",
                         contradictions=contradictions),
)
