"""The USD family as it declares itself (maxpath.formats.usd): a template for a family's tests.

Each test holds one line of the declaration: the extensions, what the family provides (writer,
reader, chunk writer, asset mode), its basis rule and its capabilities for given options. A new
family's test file copies this one (docs/architecture.md: "Where a new output format goes")."""
from __future__ import annotations

import os

import numpy as np
import pytest

from maxpath.comparison import load_tracks
from maxpath.convert import OutputBasis
from maxpath.evaluation import evaluate
from maxpath.formats import FORMATS, READ_ONLY, format_for, reader_for
from maxpath.formats.usd import FAMILY, UsdOptions
from maxpath.options import BakeOptions, FrameOptions
from maxpath.pipeline import bake
from maxpath.readers import load_scene

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
FEW = BakeOptions(frames=FrameOptions(range=(0, 10, 1)))


@pytest.fixture(scope="module")
def scene():
    return load_scene(os.path.join(ROOT, "samples", "quickstart.json"))


def test_extensions_and_what_it_reads():
    # .usd is written as crate, as pxr writes a new .usd layer
    assert [ext for ext, _ in FAMILY.formats] == ["usd", "usda", "usdc", "usdz"]
    assert all(FORMATS[ext].family is FAMILY for ext, _ in FAMILY.formats)
    assert "usd" not in READ_ONLY and reader_for("x.usd") is FAMILY.reader


def test_provides_a_writer_a_reader_a_chunk_writer_and_override_mode():
    p = FAMILY.provides
    assert callable(p.writer) and callable(p.reader) and callable(p.chunk_writer)
    assert p.asset_mode is not None and p.asset_mode.name == "over" and p.side_files is None


def test_basis_keeps_units_and_turns_only_the_world():
    assert FAMILY.basis(UsdOptions(), 0.0254) == (OutputBasis("z", False, 1.0), 0.0254)
    assert FAMILY.basis(UsdOptions(up_axis="y"), 0.0254) == (OutputBasis("y", False, 1.0), 0.0254)


def test_capabilities_stream_hold_a_sheared_local_and_chunk_long_bakes():
    c = FAMILY.capabilities(BakeOptions())
    assert c.streams and c.sheared_local == "matrix"
    long = BakeOptions(outputs=(UsdOptions(clip_frames=50),))
    assert FAMILY.chunk_frames(long, 3, 1000) == 50
    assert FAMILY.chunk_frames(BakeOptions(), 3, 1000) is None  # small: one layer


@pytest.mark.parametrize("ext", ["usda", "usdc", "usdz"])
def test_writes_what_its_reader_reads_back_as_evaluated(tmp_path, scene, ext):
    out = str(tmp_path / f"shot.{ext}")
    assert format_for(out).family is FAMILY
    bake(scene, out, FEW)
    got = load_tracks(out)
    want = evaluate(scene, frames=np.arange(0, 11))
    for name, m in want.objects.items():
        np.testing.assert_allclose(got.tracks[name].positions, m.positions,
                                   atol=1e-6 * (1 + np.abs(m.positions).max()))
