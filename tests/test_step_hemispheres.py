"""The hemispheres step (maxpath.steps.hemispheres; output.md): continuous quaternions, constant
tracks marked, a scale of 1 dropped, a sheared local's matrices."""
from __future__ import annotations

import numpy as np

from maxpath.steps import LocalRows, NodeBake, NodeTracks, hemispheres

NF = 5


def tracks(q, s=None, sheared=None, may_shear=False):
    t = NodeTracks(NF, may_shear)
    lin = np.tile(np.eye(3), (NF, 1, 1)) if may_shear else None
    t.store(0, NF, LocalRows(np.zeros((NF, 3)), q, np.ones((NF, 3)) if s is None else s,
                             None if sheared is None else np.asarray(sheared), lin))
    return t


def test_each_quaternion_in_the_hemisphere_of_the_one_before():
    q = np.tile([0.0, 0.0, 0.0, 1.0], (NF, 1))
    q[1::2] *= -1
    node = hemispheres(NodeBake("O", "object", None, None, tracks(q)))
    assert (np.einsum("ij,ij->i", node.quaternions[1:], node.quaternions[:-1]) >= 0).all()


def test_constant_tracks_are_marked_and_a_scale_of_one_dropped():
    node = hemispheres(NodeBake("O", "object", None, None, tracks(np.tile([0.0, 0, 0, 1], (NF, 1)))))
    assert node.constant and node.scales is None and node.matrices is None


def test_a_moving_scale_is_kept_per_sample():
    s = np.ones((NF, 3))
    s[:, 2] = np.arange(1.0, 1.0 + NF)
    node = hemispheres(NodeBake("O", "object", None, None, tracks(np.tile([0.0, 0, 0, 1], (NF, 1)), s)))
    assert not node.constant and node.scales.shape == (NF, 3)


def test_a_sheared_local_is_handed_over_as_matrices():
    q = np.tile([0.0, 0, 0, 1], (NF, 1))
    node = hemispheres(NodeBake("O", "object", 0, "P", tracks(q, sheared=[False, True] + [False] * 3,
                                                            may_shear=True)))
    assert node.sheared and node.matrices.shape == (NF, 4, 4)
    np.testing.assert_array_equal(node.matrices[:, 3, 3], 1.0)
