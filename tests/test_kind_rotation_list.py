"""The Rotation List kind (semantics 14.2), by hand: each layer's rotation weighted by
``clamp(w, 0, 1)``, additively or (Average, "Pose to Pose") from the last pose, never normalized
by the total weight."""
from __future__ import annotations

import math

import numpy as np

import maxpath
from helpers import scene_from_tree

QUARTER = [0, 0, math.sin(math.pi / 4), math.cos(math.pi / 4)]  # 90 degrees about Z


def angle(layers, average=False):
    """The object's turn about Z, in degrees."""
    tree = {"maxpath": 3, "time": {"fps": 30, "start": 0, "end": 10},
            "shapes": [{"name": "Unused", "splines": [{"knots": [{"point": [0, 0, 0]}]}]}],
            "objects": [{"name": "Box", "position": [0, 0, 0],
                         "rotation_list": {"layers": layers, "average": average}}]}
    m = maxpath.evaluate(scene_from_tree(tree), frames=[0]).motion("Box").matrices[0]
    np.testing.assert_allclose(m[2], [0, 0, 1], atol=1e-12)
    return math.degrees(math.atan2(m[0][1], m[0][0]))


def test_a_layer_at_half_weight_turns_half_way():
    assert math.isclose(angle([{"rotation": QUARTER, "weight": 50}]), 45.0, abs_tol=1e-9)


def test_weights_clamp_at_full_and_add_up_without_normalizing():
    """150 % is 100 %; two quarter turns at 100 % and 50 % add to 135 degrees."""
    assert math.isclose(angle([{"rotation": QUARTER, "weight": 150}]), 90.0, abs_tol=1e-9)
    two = [{"rotation": QUARTER, "weight": 100}, {"rotation": QUARTER, "weight": 50}]
    assert math.isclose(angle(two), 135.0, abs_tol=1e-9)


def test_pose_to_pose_slerps_from_the_last_pose():
    """Average: the second layer at 50 % goes half way from the first pose (90) to its own (90)."""
    two = [{"rotation": QUARTER, "weight": 100}, {"rotation": QUARTER, "weight": 50}]
    assert math.isclose(angle(two, average=True), 90.0, abs_tol=1e-9)
