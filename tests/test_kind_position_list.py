"""The Position List kind (semantics 14.1), by hand: each layer's translation step scaled by
its weight, ``T.t = prev + (T.t - prev) * A(w)``; with Average, ``A(w) = w / W0`` (``W0``
every layer's weight at tick 0)."""
from __future__ import annotations

import numpy as np

import maxpath
from helpers import scene_from_tree

ROAD = {"name": "Road", "splines": [{"knots": [{"point": [0, 0, 0]}, {"point": [100, 0, 0]}]}]}


def position(layers, average=False):
    tree = {"maxpath": 3, "time": {"fps": 30, "start": 0, "end": 10}, "shapes": [ROAD],
            "objects": [{"name": "Car", "position_list": {"layers": layers, "average": average}}]}
    return maxpath.evaluate(scene_from_tree(tree), frames=[0]).motion("Car").positions[0]


PATH = {"path_constraint": {"paths": [{"shape": "Road"}], "percent": 50}, "weight": 100}
UP = {"position": [0, 10, 0], "weight": 50}


def test_a_layer_at_half_weight_moves_half_way():
    """The path puts the car at (50, 0, 0); the offset layer's step (0, 10, 0) at 50 %: (50, 5, 0)."""
    np.testing.assert_allclose(position([PATH, UP]), [50, 5, 0], atol=1e-12)


def test_average_divides_by_the_weights_at_tick_0():
    """W0 = 1.5: the path's step at 1 / 1.5 of (50, 0, 0), then the offset's at 0.5 / 1.5."""
    np.testing.assert_allclose(position([PATH, UP], average=True), [100 / 3, 10 / 3, 0], atol=1e-12)


def test_a_layer_at_weight_0_is_skipped():
    np.testing.assert_allclose(position([PATH, {**UP, "weight": 0}]), [50, 0, 0], atol=1e-12)
