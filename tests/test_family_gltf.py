"""The glTF family as it declares itself (maxpath.formats.gltf); a copy of the template in
tests/test_family_usd.py, one test per line of the declaration."""
from __future__ import annotations

import os

import numpy as np
import pytest

from maxpath.comparison import load_tracks
from maxpath.convert import OutputBasis
from maxpath.evaluation import evaluate
from maxpath.formats import FORMATS, format_for
from maxpath.formats.gltf import FAMILY, GltfOptions
from maxpath.options import BakeOptions, FrameOptions
from maxpath.pipeline import bake
from maxpath.readers import load_scene

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
FEW = BakeOptions(frames=FrameOptions(range=(0, 10, 1)))


@pytest.fixture(scope="module")
def scene():
    return load_scene(os.path.join(ROOT, "samples", "quickstart.json"))


def test_extensions():
    assert [ext for ext, _ in FAMILY.formats] == ["gltf", "glb"]
    assert all(FORMATS[ext].family is FAMILY for ext, _ in FAMILY.formats)
    assert FAMILY.provides.reads == ()


def test_provides_a_writer_a_reader_side_files_and_onto_mode():
    p = FAMILY.provides
    assert callable(p.writer) and callable(p.reader) and p.chunk_writer is None
    assert p.asset_mode is not None and p.asset_mode.name == "onto"
    assert FAMILY.written_files("a/x.gltf", "gltf", BakeOptions(outputs=(GltfOptions(embed=False),))) == (
        "a/x.gltf", os.path.join("a", "x.bin"))
    assert FAMILY.written_files("a/x.glb", "glb", BakeOptions(outputs=(GltfOptions(embed=False),))) == \
        ("a/x.glb",)


def test_basis_is_y_up_in_meters():
    assert FAMILY.basis(GltfOptions(), 0.0254) == (OutputBasis("y", True, 0.0254), 1.0)
    assert FAMILY.basis(GltfOptions(local_axes="keep"), 0.0254) == (OutputBasis("y", False, 0.0254), 1.0)


def test_capabilities_whole_nodes_sheared_locals_moved_embed_for_gltf_only():
    c = FAMILY.capabilities(BakeOptions())
    assert not c.streams and c.sheared_local == "top-level" and c.chunking is None
    assert dict(c.only_for) == {"embed": ("gltf",)}
    assert FAMILY.chunk_frames(BakeOptions(), 10**4, 10**4) is None


@pytest.mark.parametrize("ext", ["gltf", "glb"])
def test_writes_what_its_reader_reads_back_as_evaluated(tmp_path, scene, ext):
    out = str(tmp_path / f"shot.{ext}")
    assert format_for(out).family is FAMILY
    bake(scene, out, FEW)
    got = load_tracks(out).in_units(scene.units.meters_per_unit)
    want = evaluate(scene, frames=np.arange(0, 11))
    for name, m in want.objects.items():
        np.testing.assert_allclose(got.tracks[name].positions, m.positions,
                                   atol=1e-5 * (1 + np.abs(m.positions).max()))
