"""The rotation value kind (semantics 7 and 9), by hand: the local rotation pre-rotates the
running matrix, ``T3 = R_local * T3``; sampled quaternions are slerped between samples."""
from __future__ import annotations

import math

import numpy as np

import maxpath
from helpers import scene_from_tree

ROAD = {"name": "Road", "splines": [{"knots": [{"point": [0, 0, 0]}, {"point": [100, 0, 0]}]}]}
QUARTER = [0, 0, math.sin(math.pi / 4), math.cos(math.pi / 4)]  # 90 degrees about Z


def rows(local_rotation, frame=0):
    tree = {"maxpath": 2, "time": {"fps": 30, "start": 0, "end": 10}, "shapes": [ROAD],
            "objects": [{"name": "Car", "path_constraint": {"paths": [{"shape": "Road"}]},
                         "local_rotation": local_rotation}]}
    return maxpath.evaluate(scene_from_tree(tree), frames=[frame]).motion("Car").matrices[0][:3]


def test_a_quarter_turn_about_z_turns_x_to_y():
    np.testing.assert_allclose(rows(QUARTER), [[0, 1, 0], [-1, 0, 0], [0, 0, 1]], atol=1e-12)


def test_sampled_rotations_are_slerped():
    """Identity at frame 0 and a quarter turn at frame 10: an eighth of a turn at frame 5."""
    track = {"type": "sampled", "start": 0, "step": 10, "quaternions": [[0, 0, 0, 1], QUARTER]}
    c = s = math.sqrt(0.5)
    np.testing.assert_allclose(rows(track, frame=5), [[c, s, 0], [-s, c, 0], [0, 0, 1]], atol=1e-12)
