"""The evaluator's fast lookups give exactly the numbers of the plain ones they replace."""
from __future__ import annotations

import math

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from maxpath.spline import _PieceGrid

LENGTHS = st.lists(st.one_of(st.just(0.0), st.floats(1e-9, 1e3), st.floats(1e-3, 10.0)),
                   min_size=1, max_size=300)


def searchsorted_piece(cum, length):
    """What constant velocity looked up before the grid: the last j with cum_j <= L, at most
    the last piece."""
    return np.clip(np.searchsorted(cum, length, side="right") - 1, 0, len(cum) - 2)


def targets(cum, extra):
    """Every knot of the table, a few ulps either side of each, and random lengths in range."""
    total = cum[-1]
    edges = np.concatenate([cum, np.nextafter(cum, -np.inf), np.nextafter(cum, np.inf),
                            np.nextafter(np.nextafter(cum, np.inf), np.inf)])
    edges = edges[(edges >= 0.0) & (edges <= total)]
    return np.concatenate([edges, np.asarray(extra) * total, [0.0, -0.0, total]])


@given(LENGTHS, st.lists(st.floats(0.0, 1.0), max_size=50), st.floats(1e-6, 1e6))
def test_the_piece_grid_finds_searchsorteds_piece(pieces, extra, unit):
    cum = np.concatenate([[0.0], np.cumsum(np.asarray(pieces) * unit)])
    if not cum[-1] > 0.0:
        return  # a zero-length spline is never looked up (its first knot)
    grid = _PieceGrid(cum)
    length = targets(cum, extra)
    np.testing.assert_array_equal(grid.piece(length), searchsorted_piece(cum, length))
    # as rows of a (samples, frames) array, as the constraint looks them up
    block = np.broadcast_to(length, (3, len(length)))
    np.testing.assert_array_equal(grid.piece(block), searchsorted_piece(cum, block))


def test_the_grid_of_a_constant_velocity_polyline_needs_one_step():
    """100 pieces per Bezier segment of similar lengths: at most one step past a cell's first."""
    s = np.linspace(0.0, 1.0, 101)
    quarter = np.stack([np.cos(s * math.pi / 2), np.sin(s * math.pi / 2)], axis=1) * 100.0
    cum = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(quarter, axis=0), axis=1))])
    grid = _PieceGrid(cum)
    assert grid.steps == 1
    assert grid.cells >= 100


def test_a_tiny_segment_among_long_ones_keeps_the_binary_search():
    """100 pieces of 1e-6 among pieces of 100 would need ~100 steps per lookup: searchsorted."""
    pieces = np.concatenate([np.full(200, 100.0), np.full(100, 1e-6), np.full(200, 100.0)])
    cum = np.concatenate([[0.0], np.cumsum(pieces)])
    grid = _PieceGrid(cum)
    assert grid.search and grid.cells <= _PieceGrid.MAX_CELLS_PER_PIECE * len(pieces)
    length = targets(cum, np.linspace(0.0, 1.0, 1001))
    np.testing.assert_array_equal(grid.piece(length), searchsorted_piece(cum, length))


def test_the_table_stays_bounded_for_a_huge_polyline():
    cum = np.concatenate([[0.0], np.cumsum(np.random.default_rng(3).uniform(0.5, 1.5, 3_000_000))])
    grid = _PieceGrid(cum)
    assert grid.cells <= len(cum)  # one cell per piece at most, past a million
    length = np.random.default_rng(4).uniform(0.0, cum[-1], 10_000)
    np.testing.assert_array_equal(grid.piece(length), searchsorted_piece(cum, length))


@given(st.lists(st.floats(-1e6, 1e6), min_size=1, max_size=100))
def test_x_minus_trunc_x_is_c_fmod_by_one(values):
    """The bank window's parameters wrap as C's fmod(u, 1) (semantics 6.5), computed as
    x - trunc(x): the same value, zero's sign aside."""
    x = np.asarray(values)
    wrapped = x - np.trunc(x)
    expected = np.fmod(x, 1.0)
    np.testing.assert_array_equal(wrapped, expected)
    assert all(math.copysign(1.0, a) == math.copysign(1.0, b) or a == 0.0
               for a, b in zip(wrapped, expected, strict=True))
