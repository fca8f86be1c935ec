"""The relative step (maxpath.steps.relative; semantics 10): converted world rows made local to
their parent's, split as translation, rotation and scale."""
from __future__ import annotations

import numpy as np
import pytest

from maxpath.rotations import quaternions_to_rows
from maxpath.steps import OutputRows, relative

RNG = np.random.default_rng(11)


def world(n=8, scale=(1.0, 1.0, 1.0)):
    q = RNG.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    return OutputRows(RNG.normal(size=(n, 3)), linear=np.asarray(scale)[:, None] * quaternions_to_rows(q))


def test_the_local_times_the_parent_is_the_world():
    child, parent = world(), world(scale=(2.0, 2.0, 2.0))
    local = relative(child, parent)
    lin = local.scales[:, :, None] * quaternions_to_rows(local.quaternions)
    np.testing.assert_allclose(lin @ parent.linear, child.linear, atol=1e-12)
    back = np.einsum("ni,nij->nj", local.translations, parent.linear) + parent.positions
    np.testing.assert_allclose(back, child.positions, atol=1e-12)
    assert not local.sheared.any() and not local.singular.any()


def test_under_world_the_local_is_the_world():
    child = world()
    local = relative(child)
    np.testing.assert_allclose(local.translations, child.positions)
    assert local.singular is None


def test_rows_converted_factor_by_factor_pass_through():
    t, q, s = np.zeros((3, 3)), np.tile([0.0, 0, 0, 1], (3, 1)), np.ones((3, 3))
    local = relative(OutputRows(t, quaternions=q, scales=s))
    assert local.quaternions is q and local.sheared is None and local.linear is None
    with pytest.raises(ValueError):
        relative(OutputRows(t, quaternions=q, scales=s), world(3))


def test_a_rotated_non_uniformly_scaled_parent_shears_the_local():
    child = world(4)
    c, s = np.cos(0.6), np.sin(0.6)
    shearing = np.tile([[3 * c, 3 * s, 0], [-s, c, 0], [0, 0, 1]], (4, 1, 1))
    parent = OutputRows(np.zeros((4, 3)), linear=shearing)
    local = relative(child, parent)
    assert local.sheared.all()
    np.testing.assert_allclose(local.linear @ parent.linear, child.linear, atol=1e-12)


def test_a_singular_parent_is_marked():
    child = world(3)
    parent = OutputRows(np.zeros((3, 3)), linear=np.zeros((3, 3, 3)))
    assert relative(child, parent).singular.all()
