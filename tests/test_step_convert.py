"""The convert step (maxpath.steps.convert; output.md, top section): world rows of the
evaluation in the output's basis and units, factor by factor or as 3x3 rows."""
from __future__ import annotations

import numpy as np

from maxpath.convert import Z_TO_Y_UP, OutputBasis
from maxpath.rotations import quaternions_to_rows, rows_to_quaternions
from maxpath.steps import ConvertOptions, WorldRows, convert

RNG = np.random.default_rng(7)


def rigid_rows(n=16):
    q = RNG.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    return WorldRows(RNG.normal(size=(n, 3)) * 10, quaternions_to_rows(q), RNG.uniform(0.5, 2, (n, 3)),
                     rigid=True)


def test_z_up_in_scene_units_is_the_world_itself():
    w = rigid_rows()
    out = convert(w, ConvertOptions(OutputBasis()))
    np.testing.assert_array_equal(out.positions, w.positions)
    np.testing.assert_array_equal(out.linear, w.scales[:, :, None] * w.rotations)


def test_y_up_with_local_axes_is_c_transposed_w_c_in_meters():
    w = rigid_rows()
    basis = OutputBasis("y", True, 0.0254)
    out = convert(w, ConvertOptions(basis))
    c = Z_TO_Y_UP
    np.testing.assert_allclose(out.positions, w.positions @ c * 0.0254, atol=1e-12)
    np.testing.assert_allclose(out.linear, c.T @ (w.scales[:, :, None] * w.rotations) @ c, atol=1e-12)


def test_factor_by_factor_agrees_with_the_3x3_rows():
    w = rigid_rows()
    for basis in (OutputBasis(), OutputBasis("y", True, 2.0), OutputBasis("y", False, 1.0)):
        f = convert(w, ConvertOptions(basis, factored=True))
        m = convert(w, ConvertOptions(basis))
        assert f.linear is None and m.quaternions is None
        np.testing.assert_allclose(f.positions, m.positions, atol=1e-12)
        rebuilt = f.scales[:, :, None] * quaternions_to_rows(f.quaternions)
        np.testing.assert_allclose(rebuilt, m.linear, atol=1e-12)


def test_rows_that_are_not_rigid_are_never_factored():
    w = rigid_rows()
    sheared = WorldRows(w.positions, w.rotations + 0.1, w.scales, rigid=False)
    out = convert(sheared, ConvertOptions(OutputBasis(), factored=True))
    assert out.quaternions is None and out.linear is not None


def test_a_matrix_world_converts_as_its_rows():
    m = np.zeros((4, 4, 3))
    m[:, :3] = np.eye(3) * 2
    m[:, 3] = [1, 2, 3]
    out = convert(WorldRows.of_matrices(m), ConvertOptions(OutputBasis("y", False, 1.0)))
    np.testing.assert_array_equal(out.positions, np.tile([1.0, 3.0, -2.0], (4, 1)))
    turned = rows_to_quaternions(np.tile(Z_TO_Y_UP, (4, 1, 1)))
    assert np.allclose(rows_to_quaternions(out.linear / 2), turned)
