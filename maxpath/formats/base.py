"""What a format family declares (one light package per family: ``maxpath.formats.usd``,
``maxpath.formats.gltf``): its extensions, its writer's typed options and which options apply,
its basis rule, whether it streams, what it cannot hold, and where its writer, reader and asset
mode live. Nothing here imports numpy or pxr: the command line reads these declarations."""
from __future__ import annotations

import importlib
from typing import Callable, Optional, Tuple

# Plain classes, not dataclasses: these are built when the command line starts, and a
# dataclass costs a compile of its generated methods (maxpath --help stays as fast as it was).


class ChunksDisagree(Exception):
    """A chunked writer (USD value clips) met two chunks that need different structures (a
    node's ops): the bake is written whole instead."""


class AssetMode:
    """The motion onto the user's own file of the family (output.md: override and onto modes)."""
    __slots__ = ("name", "options", "accepts", "module", "writes", "contradictions")

    def __init__(self, name: str, options: type, accepts: Tuple[str, ...], module: str, writes: str,
                 contradictions: Optional[Callable] = None):
        self.name = name            # "over" or "onto": the command line's --over / --onto
        self.options = options      # its typed options
        self.accepts = accepts      # the family writer's options (field names) that apply here too
        self.module = module        # the module with ``open_asset(path)`` and ``write_asset(...)``
        self.writes = writes        # what it writes, for messages: "a USD layer (.usda, ...)"
        # (extension, its options) -> a message when a value cannot go with that output
        self.contradictions = contradictions

    def load(self):
        return importlib.import_module(self.module)


class Family:
    """One format family: USD or glTF."""
    __slots__ = ("name", "formats", "options", "title", "basis", "streams", "sheared_local",
                 "asset_mode", "only_for", "_side_files", "_chunking")

    def __init__(self, name: str, formats: Tuple[Tuple[str, str], ...], options: type, title: str,
                 basis: Callable, streams: bool, sheared_local: str,
                 asset_mode: Optional[AssetMode] = None,
                 only_for: Tuple[Tuple[str, Tuple[str, ...]], ...] = (),
                 side_files: Optional[Callable] = None, chunking: Optional[Callable] = None):
        self.name = name                    # "usd": the package maxpath.formats.usd
        self.formats = formats              # (extension, description)
        self.options = options              # the writer's typed options (a frozen dataclass)
        self.title = title                  # "USD outputs (.usda, .usdc, .usdz)", for messages
        self.basis = basis                  # (options, meters_per_unit) -> (OutputBasis, output mpu)
        self.streams = streams              # the writer authors nodes as they come (BakeData.stream)
        self.sheared_local = sheared_local  # "matrix": one matrix op; "top-level": moved under
        #                                     World with its world transform (semantics 10)
        self.asset_mode = asset_mode
        self.only_for = only_for            # option field -> the extensions it applies to
        self._side_files = side_files       # (target, fmt, options) -> the other files written
        self._chunking = chunking           # (options, nodes, frames) -> frames per chunk, or None
        #                                     its writer: maxpath.formats.<name>.clips.write_chunks

    def chunk_frames(self, options, nodes: int, frames: int) -> Optional[int]:
        """Frames per chunk when the writer takes the bake in chunks of frames (its module's
        ``write_chunks``), or None for one piece."""
        return self._chunking(options, nodes, frames) if self._chunking else None

    def written_files(self, target: str, fmt: str, options) -> Tuple[str, ...]:
        """Every file a bake to ``target`` writes: the target, and any side file (a .gltf's
        .bin), so that none of them can land on an input."""
        return (target,) + (tuple(self._side_files(target, fmt, options)) if self._side_files else ())

    def writer(self):
        """The module with ``write(data, target, fmt, options)``."""
        return importlib.import_module(f"maxpath.formats.{self.name}.write")

    def chunk_writer(self):
        """The module with ``write_chunks(chunks, target, fmt, options, frames)``."""
        return importlib.import_module(f"maxpath.formats.{self.name}.clips")

    def reader(self):
        """The module with ``read_tracks(path, frames)``."""
        return importlib.import_module(f"maxpath.formats.{self.name}.read")
