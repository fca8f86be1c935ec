"""The Path Constraint kind (semantics 3-6), by hand: percent folding (3), the weighted position
and the base position (5), the Follow frame (6.3) and the relative offset (5). A template for a
new kind's tests: small scenes whose worlds are worked out on paper, one section each."""
from __future__ import annotations

import numpy as np

import maxpath
from helpers import scene_from_tree

ROAD = {"name": "Road", "splines": [{"knots": [{"point": [0, 0, 0]}, {"point": [100, 0, 0]}]}]}
NORTH = {"name": "North", "splines": [{"knots": [{"point": [0, 0, 0]}, {"point": [0, 100, 0]}]}]}
HIGH = {"name": "High", "splines": [{"knots": [{"point": [0, 10, 0]}, {"point": [100, 10, 0]}]}]}


def world(pc, frame=0, **obj):
    tree = {"maxpath": 1, "time": {"fps": 30, "start": 0, "end": 10}, "shapes": [ROAD, NORTH, HIGH],
            "objects": [{"name": "Car", "path_constraint": pc, **obj}]}
    return maxpath.evaluate(scene_from_tree(tree), frames=[frame]).motion("Car").matrices[0]


def test_percent_folds_with_loop_and_clamps_without():
    """3: 125 % is 25 % with Loop, the end without; -25 % is 75 % with Loop, the start without."""
    road = [{"shape": "Road"}]
    at = {p: [world({"paths": road, "percent": p, "loop": loop})[3][0] for loop in (True, False)]
          for p in (25, 125, -25)}
    assert at == {25: [25.0, 25.0], 125: [25.0, 100.0], -25: [75.0, 0.0]}


def test_the_position_is_the_weighted_mean_and_the_base_position_without_weights():
    """5: weights 50 and 150 on two parallel roads 10 apart: a quarter of the way across; every
    weight 0: the base position."""
    two = [{"shape": "Road", "weight": 50}, {"shape": "High", "weight": 150}]
    np.testing.assert_allclose(world({"paths": two, "percent": 40})[3], [40, 7.5, 0], atol=1e-12)
    none = [{"shape": "Road", "weight": 0}, {"shape": "High", "weight": 0}]
    base = world({"paths": none, "percent": 40}, base_position=[1, 2, 3])[3]
    np.testing.assert_array_equal(base, [1, 2, 3])


def test_follow_turns_x_along_the_tangent_and_keeps_z_up():
    """6.3: along +Y, X = (0, 1, 0), Y = N(Z x X) = (-1, 0, 0), Z = X x Y = (0, 0, 1)."""
    m = world({"paths": [{"shape": "North"}], "percent": 50, "follow": True})
    np.testing.assert_allclose(m[:3], [[0, 1, 0], [-1, 0, 0], [0, 0, 1]], atol=1e-9)
    np.testing.assert_allclose(m[3], [0, 50, 0], atol=1e-9)


def test_the_relative_offset_is_added_to_the_path_point():
    """5: with Relative the offset moves the object off the path, in world axes."""
    m = world({"paths": [{"shape": "Road"}], "percent": 10, "relative": True, "relative_offset": [1, 2, 3]})
    np.testing.assert_allclose(m[3], [11, 2, 3], atol=1e-12)
