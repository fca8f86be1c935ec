"""The reduce step (maxpath.steps.reduce; --reduce): the keys interpolation cannot drop."""
from __future__ import annotations

import numpy as np

from maxpath.bakedata import BakedNode
from maxpath.options import ReduceOptions
from maxpath.steps import ReduceStep, reduce

FRAMES = np.arange(0.0, 21.0)


def node(constant=False):
    t = np.zeros((21, 3))
    t[:, 0] = np.where(FRAMES < 10, FRAMES, 10.0)  # a line, then still
    q = np.tile([0.0, 0.0, 0.0, 1.0], (21, 1))
    return BakedNode("O", "object", None, t, q, constant=constant)


def test_off_keeps_every_sample():
    n = reduce(node(), ReduceStep(ReduceOptions(), FRAMES))
    assert n.pos_keys is None and n.rot_keys is None


def test_on_keeps_the_corners_and_the_ends():
    n = reduce(node(), ReduceStep(ReduceOptions(enabled=True), FRAMES))
    assert n.pos_keys.tolist() == [0, 10, 20] and n.rot_keys.tolist() == [0, 20]


def test_the_tolerance_is_in_scene_units():
    # 1 output unit per 100 scene units: a 0.004-unit wiggle in output units is 0.4 scene units
    n = node()
    n.translations[5, 1] = 0.004
    kept = reduce(n, ReduceStep(ReduceOptions(enabled=True, position_tolerance=1.0), FRAMES, unit_scale=0.01))
    assert 5 not in kept.pos_keys.tolist()


def test_a_constant_node_is_left_as_it_is():
    n = reduce(node(constant=True), ReduceStep(ReduceOptions(enabled=True), FRAMES))
    assert n.pos_keys is None
