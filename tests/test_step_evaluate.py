"""The evaluate step as the composition runs it (maxpath.pipeline._Bake.evaluated): the
scheduler makes world rows chunk by chunk and convert and relative run on each chunk as it
comes, a crowd's rows at once; the tracks are the evaluation's, whatever the chunking."""
from __future__ import annotations

import os

import numpy as np
import pytest

from maxpath.evaluation import evaluate
from maxpath.formats import FORMATS
from maxpath.options import BakeOptions, FrameOptions
from maxpath.pipeline import _Bake, scope
from maxpath.readers import load_scene
from maxpath.steps import NodeTracks

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
OPTIONS = BakeOptions(frames=FrameOptions(range=(0, 40, 1)))


def worlds_of(sample, chunk):
    scene = load_scene(os.path.join(ROOT, "samples", sample))
    sc = scope(scene, OPTIONS, FORMATS["usda"])  # Z up, scene units: the basis changes nothing
    bake_ = _Bake(scene, sc, chunk=chunk)
    part = [entry for entry in sc.layout if entry[1] != "node"]
    tracks = NodeTracks.many(len(sc.timeline.frames), [(True, True)] * len(part))
    warnings = bake_.evaluated(part, tracks)
    assert len(warnings) == len(part)
    return scene, part, tracks


@pytest.mark.parametrize("sample", ["car_with_wheels.json", "quickstart.json"])
@pytest.mark.parametrize("chunk", [7, 1 << 14])
def test_tracks_keep_the_evaluated_worlds_whatever_the_chunks(sample, chunk):
    scene, part, tracks = worlds_of(sample, chunk)
    ev = evaluate(scene, frames=np.arange(0, 41))
    for (name, _, _), t in zip(part, tracks, strict=True):
        m = ev.objects[name].matrices if name in ev.objects else ev.nodes[name].matrices
        np.testing.assert_allclose(t.world[0], m[:, 3], atol=1e-9, err_msg=name)
        np.testing.assert_allclose(t.world[1], m[:, :3], atol=1e-9, err_msg=name)
