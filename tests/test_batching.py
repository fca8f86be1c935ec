"""Objects evaluated together as one array of (object, frame) rows give exactly what each object
gives alone: the batching across objects (a crowd's speed) changes no result, not even a bit.

The scalar reference is matched object by object in ``test_property``; these tests hold the
batched path to the one-object path, bit for bit, on crowds whose objects share their paths,
flags and parent but differ in everything a group keeps per object (curves of every kind and
out-of-range type, weights, bank amount, smoothness, offsets, local rotation and scale, base
position).
"""
from __future__ import annotations

import copy
import json

import numpy as np
from hypothesis import given, note, settings
from hypothesis import strategies as st

import maxpath
from maxpath.entity_groups import group_key
from maxpath.curves import CurveStack, compile_curve, stack_curves
from maxpath.readers import loads_scene
from maxpath.timebase import Timebase
from strategies import curves, draw_node_values, scenes, scenes_v2, small

CROWD = settings(max_examples=max(settings.default.max_examples // 3, 10))


@st.composite
def crowds(draw):
    """A scene whose first object is copied 2 to 7 times with per-object values redrawn."""
    tree = draw(st.one_of(scenes(max_objects=1), scenes_v2(max_objects=1)))
    start, end = tree["time"]["start"], tree["time"]["end"]
    base = tree["objects"][0]
    out = [base]
    for i in range(draw(st.integers(2, 7))):
        o = copy.deepcopy(base)
        o["name"] = f"Copy{i}"
        pc = o["path_constraint"]
        if draw(st.booleans()):
            pc["percent"] = draw(curves(start, end, -150, 250))
        for p in pc["paths"]:
            if draw(st.booleans()):
                p["weight"] = draw(curves(start, end, -20, 100))
        if pc.get("bank") and draw(st.booleans()):
            pc["bank_amount"] = draw(curves(start, end, -2, 2))
        if draw(st.booleans()):
            pc["relative_offset"] = [draw(small) for _ in range(3)]
        draw_node_values(draw, o)
        out.append(o)
    tree["objects"] = out
    return tree


@CROWD
@given(crowds(), st.sampled_from([3, 40, 1 << 14]))
def test_a_crowd_evaluated_together_equals_each_object_alone(tree, chunk):
    scene = loads_scene(json.dumps(tree).encode(), "json")
    keys = {group_key(o) for o in scene.objects}
    note(f"{len(scene.objects)} objects in {len(keys)} groups, chunk {chunk}")
    together = maxpath.evaluate(scene, chunk=chunk)
    for obj in scene.objects:
        alone = maxpath.evaluate(scene, objects=[obj.name])
        a, b = together.objects[obj.name], alone.objects[obj.name]
        np.testing.assert_array_equal(a.positions, b.positions)
        np.testing.assert_array_equal(a.rotations, b.rotations)
        np.testing.assert_array_equal(np.broadcast_to(a.scale, b.positions.shape),
                                      np.broadcast_to(b.scale, b.positions.shape))
        assert ([str(w) for w in together.warnings if w.entity == obj.name]
                == [str(w) for w in alone.warnings])


def test_objects_sharing_paths_and_flags_are_one_group_and_the_rest_are_not():
    tree = {"maxpath": 1, "time": {"fps": 30, "start": 0, "end": 5},
            "shapes": [{"name": "A", "splines": [{"knots": [
                {"point": [0, 0, 0], "in": [0, 0, 0], "out": [1, 0, 0]},
                {"point": [9, 0, 0], "in": [8, 0, 0], "out": [9, 0, 0]}]}]}],
            "objects": [{"name": f"O{i}", "path_constraint": {"paths": [{"shape": "A"}],
                                                              "follow": i == 3}} for i in range(4)]}
    tree["objects"][2]["local_rotation"] = {"type": "sampled", "start": 0, "step": 5,
                                            "quaternions": [[0, 0, 0, 1], [0, 0, 1, 0]]}
    tree["maxpath"] = 2
    scene = loads_scene(json.dumps(tree).encode(), "json")
    keys = [group_key(o) for o in scene.objects]
    assert keys[0] == keys[1]           # the same paths and flags: evaluated together
    assert keys[2] not in keys[:2]      # a sampled local rotation: alone
    assert keys[3] not in keys[:2]      # follow differs


@CROWD
@given(st.data())
def test_stacked_curves_equal_each_curve_alone(data):
    """Every kind, key count and out-of-range type mixed in one stack, at ticks inside and far
    outside the keys: one value per (curve, tick) row, equal to the curve evaluated alone."""
    start, end = 0, data.draw(st.integers(0, 40))
    trees = data.draw(st.lists(curves(start, end, -100, 100), min_size=1, max_size=8))
    scene = loads_scene(json.dumps({"maxpath": 1, "time": {"fps": 30, "start": start, "end": end},
        "shapes": [{"name": "A", "splines": [{"knots": [{"point": [0, 0, 0], "in": [0, 0, 0],
                                                           "out": [0, 0, 0]}]}]}],
        "objects": [{"name": f"O{i}", "path_constraint": {"paths": [{"shape": "A"}], "percent": c}}
                    for i, c in enumerate(trees)]}).encode(), "json")
    tb = Timebase(30)
    model = [o.path_constraint.percent for o in scene.objects]
    frames = np.array(data.draw(st.lists(st.integers(-200, 240), min_size=1, max_size=30)), float)
    ticks = tb.frame_to_ticks(frames / 2.0)  # half frames: ticks between keys too
    rows_c = np.repeat(np.arange(len(model)), len(ticks))
    rows_t = np.tile(ticks, len(model))
    compiled = [compile_curve(c, tb) for c in model]
    expected = np.concatenate([c(ticks) for c in compiled])
    for stack in (stack_curves(model, tb), CurveStack.of(compiled)):
        np.testing.assert_array_equal(stack.at(rows_c, rows_t), expected)
        # rows in any order: the stack does not rely on them being sorted or grouped
        perm = np.random.default_rng(0).permutation(len(rows_c))
        np.testing.assert_array_equal(stack.at(rows_c[perm], rows_t[perm]), expected[perm])
