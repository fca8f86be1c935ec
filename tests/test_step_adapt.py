"""The adapt step (maxpath.steps.adapt): a local the output cannot hold (sheared, where the
family declares sheared_local="top-level") or that cannot be made (a singular parent) becomes
the node's world under World, from the world its tracks kept: no entity is evaluated twice."""
from __future__ import annotations

import numpy as np

from maxpath.rotations import quaternions_to_rows
from maxpath.steps import AdaptOptions, NodeBake, NodeTracks, OutputRows, adapt, relative

NF = 6
C, S = np.cos(0.6), np.sin(0.6)
SHEARING = np.tile([[3 * C, 3 * S, 0], [-S, C, 0], [0, 0, 1]], (NF, 1, 1))  # rotated, scaled unevenly


def child_world():
    q = np.tile([0.0, 0.0, np.sin(0.1), np.cos(0.1)], (NF, 1))
    return OutputRows(np.arange(NF * 3.0).reshape(NF, 3), linear=quaternions_to_rows(q))


def node(parent_linear):
    parent = OutputRows(np.zeros((NF, 3)), linear=parent_linear)
    world = child_world()
    tracks = NodeTracks(NF, may_shear=True, keep_world=True)
    tracks.store(0, NF, relative(world, parent), world)
    return NodeBake("Truck", "object", 0, "Arm", tracks, parent_world=lambda: parent)


def test_a_sheared_local_moves_to_the_top_level_with_its_world():
    out = adapt(node(SHEARING), AdaptOptions("top-level"))
    assert out.parent is None and [w.code for w in out.warnings] == ["sheared-local"]
    np.testing.assert_array_equal(out.tracks.t, child_world().positions)
    assert out.tracks.linear is None  # written as translation, rotation, scale


def test_a_sheared_local_stays_as_matrices_where_the_family_holds_them():
    n = node(SHEARING)
    out = adapt(n, AdaptOptions("matrix"))
    assert out.parent == 0 and [w.code for w in out.warnings] == ["sheared-local"]
    np.testing.assert_allclose(out.tracks.linear @ SHEARING, child_world().linear, atol=1e-12)


def test_a_singular_parent_puts_the_node_at_the_top_level():
    out = adapt(node(np.zeros((NF, 3, 3))), AdaptOptions("matrix"))
    assert out.parent is None and out.warnings[0].code == "singular-parent"
    assert "'Arm'" in out.warnings[0].message
    np.testing.assert_array_equal(out.tracks.t, child_world().positions)


def test_a_local_the_output_holds_is_left_as_it_is():
    n = node(np.tile(np.eye(3) * 2, (NF, 1, 1)))
    out = adapt(n, AdaptOptions("top-level"))
    assert out.parent == 0 and out.warnings == [] and out.tracks is n.tracks


def test_a_bake_evaluates_each_entity_once_fallbacks_included(tmp_path, monkeypatch):
    from test_formats_declared import sheared_rig

    from maxpath.pipeline import bake
    from maxpath.scheduler import Evaluator
    asked = []
    stream = Evaluator.stream

    def counted(self, names, on_chunk):
        asked.extend(names)
        return stream(self, names, on_chunk)
    monkeypatch.setattr(Evaluator, "stream", counted)
    scene = sheared_rig()
    report = bake(scene, str(tmp_path / "s.glb"))  # glTF: the sheared Truck moves to the top level
    assert any(w.code == "sheared-local" and w.entity == "Truck" for w in report.warnings)
    assert sorted(asked) == sorted(o.name for o in scene.objects)
