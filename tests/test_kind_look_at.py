"""The Look-At kind (semantics 15.1-15.6), by hand: the target axis aims at the target, the
up axis towards world Z (axis alignment), the third row completes a right-handed frame; with no
direction, the identity and a warning."""
from __future__ import annotations

import numpy as np

import maxpath
from helpers import scene_from_tree

UNUSED = {"name": "Unused", "splines": [{"knots": [{"point": [0, 0, 0]}]}]}


def looking(at, weight=50, **look):
    tree = {"maxpath": 3, "time": {"fps": 30, "start": 0, "end": 10}, "shapes": [UNUSED],
            "nodes": [{"name": "T", "transform": [[1, 0, 0], [0, 1, 0], [0, 0, 1], list(at)]}],
            "objects": [{"name": "Eye", "position": [0, 0, 0],
                         "look_at": {"targets": [{"node": "T", "weight": weight}], **look}}]}
    ev = maxpath.evaluate(scene_from_tree(tree), frames=[0])
    return ev.motion("Eye").matrices[0][:3], [w.code for w in ev.warnings]


def test_x_aims_at_the_target_with_z_up():
    """15.3: target along +Y: X = (0, 1, 0), Z = (0, 0, 1), Y = Z x X = (-1, 0, 0)."""
    m, warnings = looking((0, 10, 0))
    np.testing.assert_allclose(m, [[0, 1, 0], [-1, 0, 0], [0, 0, 1]], atol=1e-12)
    assert warnings == []


def test_another_target_axis_and_its_flip():
    """15.3: the target axis Y flipped: -Y aims at the target along +X."""
    m, _ = looking((10, 0, 0), target_axis="y", target_axis_flip=True)
    np.testing.assert_allclose(m[1], [-1, 0, 0], atol=1e-12)
    np.testing.assert_allclose(m[2], [0, 0, 1], atol=1e-12)


def test_no_direction_is_the_identity_with_a_warning():
    """15.6: the target at the object, or every weight 0."""
    for at, weight, code in (((0, 0, 0), 50, "look-at-target-at-source"),
                             ((0, 10, 0), 0, "look-at-zero-weights")):
        m, warnings = looking(at, weight)
        np.testing.assert_array_equal(m, np.eye(3))
        assert code in warnings
