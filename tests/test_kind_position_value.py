"""The position value kind (semantics 12.1), by hand: ``T.t = T.t + v * T3``, the value in the
parent's axes, as three curves or a constant."""
from __future__ import annotations

import numpy as np

import maxpath
from helpers import scene_from_tree

ROAD = {"name": "Road", "splines": [{"knots": [{"point": [0, 0, 0]}, {"point": [100, 0, 0]}]}]}
TURNED = [[0, 1, 0], [-1, 0, 0], [0, 0, 1], [10, 0, 0]]  # 90 degrees about Z, at (10, 0, 0)


def world(position, frame=0, parent=None):
    obj = {"name": "Box", "position": position, **({"parent": parent} if parent else {})}
    tree = {"maxpath": 3, "time": {"fps": 30, "start": 0, "end": 10}, "shapes": [ROAD],
            "nodes": [{"name": "Rig", "transform": TURNED}], "objects": [obj]}
    return maxpath.evaluate(scene_from_tree(tree), frames=[frame]).motion("Box").matrices[0]


def test_the_value_is_taken_in_the_parents_axes():
    """12.1: (1, 0, 0) under a parent turned 90 degrees about Z at (10, 0, 0) is (10, 1, 0)."""
    np.testing.assert_allclose(world([1, 0, 0], parent="Rig")[3], [10, 1, 0], atol=1e-12)
    np.testing.assert_array_equal(world([1, 0, 0])[3], [1, 0, 0])  # no parent: the world's axes


def test_three_curves_give_the_value_over_time():
    """2: x keyed 0 at frame 0 and 10 at frame 10 (linear) is 5 at frame 5; y and z constants."""
    keys = [{"time": 0, "value": 0}, {"time": 10, "value": 10}]
    xyz = {"type": "xyz", "x": {"type": "linear", "keys": keys}, "y": 2, "z": -1}
    np.testing.assert_allclose(world(xyz, frame=5)[3], [5, 2, -1], atol=1e-12)
