"""A format family is a declaration (maxpath.formats.base): a write-only family registered from
outside the package bakes like the package's own, and its capabilities may follow the bake's
options (docs/architecture.md: "Where a new output format goes")."""
from __future__ import annotations

import json
import math
import os
from pathlib import Path
from dataclasses import dataclass

import pytest

from helpers import scene_from_tree
from maxpath import formats
from maxpath.atomic import atomic_outputs
from maxpath.comparison import load_tracks
from maxpath.convert import OutputBasis
from maxpath.errors import UsageError
from maxpath.formats.base import Capabilities, Family, Provides
from maxpath.formats.gltf import GltfOptions
from maxpath.options import BakeOptions, FrameOptions, opt
from maxpath.pipeline import bake

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


@dataclass(frozen=True)
class ToyOptions:
    """The toy page writer."""
    sheared: str = opt("top-level", "toy: a sheared local as one matrix or moved to the top level.",
                       cli="--toy-sheared", choices=("top-level", "matrix"))
    stream: bool = opt(False, "toy: author the nodes as they come.", cli="--toy-stream")


def toy_basis(options: ToyOptions, meters_per_unit: float):
    return OutputBasis("y", True, meters_per_unit), 1.0  # as glTF: Y up, meters


written: list = []  # what each toy bake's writer saw: (streamed, every node's (name, parent, sheared))


def toy_write(data, target, ext, options):
    """A page of the bake's nodes: the writer reads them as they come (a stream) or whole."""
    streamed = data.stream is not None
    nodes = [(n.name, None if n.parent is None else data.nodes[n.parent].name, n.sheared)
             for n in data.iter_nodes()]
    written.append((streamed, nodes))
    with atomic_outputs(target) as (tmp,), open(tmp, "w", encoding="utf-8") as f:
        f.write(f"<!doctype html><pre>{json.dumps(nodes)}</pre>")


def toy_capabilities(options: BakeOptions) -> Capabilities:
    toy = options.for_format(ToyOptions)
    return Capabilities(streams=toy.stream, sheared_local=toy.sheared)


TOY = Family(name="toy", title="toy pages (.toy)", formats=(("toy", "a toy page"),), options=ToyOptions,
             basis=toy_basis, provides=Provides(writer=toy_write), capabilities=toy_capabilities)


@pytest.fixture()
def toy():
    formats.register(TOY)
    written.clear()
    yield TOY
    formats.unregister("toy")


def sheared_rig():
    """A rotated, non-uniformly scaled parent: its follow-on child's local is sheared."""
    tree = json.loads(Path(os.path.join(ROOT, "samples", "vehicle_on_rig.json")).read_text())
    c, s = math.cos(0.6), math.sin(0.6)
    tree["nodes"] = [{"name": "Base", "transform": [[1, 0, 0], [0, 1, 0], [0, 0, 1], [10, 20, 30]]},
                     {"name": "Arm", "parent": "Base", "transform": [[3 * c, 3 * s, 0], [-s, c, 0], [0, 0, 1],
                                                                      [0, 0, 0]]}]
    for o in tree["objects"]:
        o["parent"] = "Arm"
    return scene_from_tree(tree)


FEW = FrameOptions(range=(0, 12, 1))


def test_a_write_only_family_registered_from_outside_bakes(tmp_path, toy):
    out = str(tmp_path / "shot.toy")
    report = bake(sheared_rig(), out, BakeOptions(frames=FEW))
    assert report.format == "toy" and os.path.isfile(out)
    assert Path(out).read_text(encoding="utf-8").startswith("<!doctype html>")
    (streamed, nodes), = written
    assert not streamed and [n for n, _, _ in nodes][:2] == ["Base", "Arm"]


def test_a_capability_follows_the_options(tmp_path, toy):
    scene = sheared_rig()
    for sheared in ("top-level", "matrix"):
        bake(scene, str(tmp_path / f"{sheared}.toy"), BakeOptions(frames=FEW, outputs=(ToyOptions(sheared),)))
    (_, moved), (_, kept) = written
    truck_moved = next(n for n in moved if n[0] == "Truck")
    truck_kept = next(n for n in kept if n[0] == "Truck")
    assert truck_moved[1:] == (None, False)  # under World with its world transform
    assert truck_kept[1:] == ("Arm", True)   # a sheared local under its parent


def test_a_family_that_streams_for_some_options_is_handed_a_stream(tmp_path, toy):
    scene = sheared_rig()
    bake(scene, str(tmp_path / "a.toy"), BakeOptions(frames=FEW, outputs=(ToyOptions(stream=True),)),
         worker=True)
    bake(scene, str(tmp_path / "b.toy"), BakeOptions(frames=FEW), worker=True)
    (streamed, a), (whole, b) = written
    assert streamed and not whole
    assert [n for n, _, _ in a] == [n for n, _, _ in b]


def test_a_write_only_format_is_refused_where_a_reader_is_needed(tmp_path, toy):
    out = str(tmp_path / "shot.toy")
    bake(sheared_rig(), out, BakeOptions(frames=FEW))
    with pytest.raises(UsageError, match=r"shot\.toy: maxpath writes toy pages \(\.toy\) but does not read"):
        load_tracks(out)


def test_the_options_contract_covers_a_registered_family(tmp_path, toy):
    with pytest.raises(UsageError, match="--toy-sheared applies to toy pages"):
        bake(sheared_rig(), str(tmp_path / "x.usda"),
             BakeOptions(frames=FEW, outputs=(ToyOptions("matrix"),)))
    with pytest.raises(UsageError, match="--markers applies to glTF outputs"):
        bake(sheared_rig(), str(tmp_path / "x.toy"),
             BakeOptions(frames=FEW, outputs=(GltfOptions(markers=True),)))


def test_a_taken_extension_or_name_is_refused():
    clash = Family(name="clash", title="clash", formats=(("glb", "?"),), options=ToyOptions, basis=toy_basis,
                   provides=Provides(writer=toy_write))
    with pytest.raises(ValueError, match="extension 'glb' is taken"):
        formats.register(clash)
    with pytest.raises(ValueError, match="the name is taken"):
        formats.register(Family(name="usd", title="u", formats=(("u2", "?"),), options=ToyOptions,
                                basis=toy_basis, provides=Provides(writer=toy_write)))
    assert "clash" not in formats.FAMILIES and formats.FORMATS["glb"].family.name == "gltf"


def test_unregistering_leaves_the_package_families_as_they_were(toy):
    formats.unregister("toy")
    assert "toy" not in formats.FORMATS and list(formats.FAMILIES) == ["usd", "gltf", "html"]
    formats.register(TOY)  # for the fixture's own unregister


def test_outside_formats_only_batch_prune_and_view_name_a_family_module():
    """docs/architecture.md: the modules outside formats/ ask the family, never its name, but
    for batch --prune (USD's value clips folder goes with its layer), the scene walk (a clips
    folder is never searched for scenes) and maxpath view (its pages are the html family's:
    formats/html/page.py)."""
    import ast
    pkg = os.path.join(ROOT, "maxpath")
    named = []
    for folder, _, files in os.walk(pkg):
        if os.path.join(pkg, "formats") in folder:
            continue
        for f in files:
            if not f.endswith(".py"):
                continue
            path = os.path.join(folder, f)
            for node in ast.walk(ast.parse(Path(path).read_text(encoding="utf-8"))):
                if isinstance(node, ast.ImportFrom) and node.module and (
                        node.module.startswith(("formats.", "maxpath.formats."))
                        or ".formats." in node.module) \
                        and not node.module.endswith(("formats.base", "formats.protocols")):
                    named.append((os.path.relpath(path, ROOT), node.module, [a.name for a in node.names]))
    view = os.path.join("maxpath", "view", "page.py")  # maxpath view's pages are the html family's
    assert sorted(named) == sorted([
        (os.path.join("maxpath", "batch.py"), "formats.usd", ["clips_folder", "is_clips_folder"]),
        # a scene walk never enters a value-clips folder (maxpath's own files are never scenes)
        (os.path.join("maxpath", "scene_files.py"), "formats.usd.options", ["is_clips_folder"]),
        (view, "formats.html.page", ["data_page", "file_glb", "glb_of", "panel_meta", "render_page",
                                     "unit_name"])])
