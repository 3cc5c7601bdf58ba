"""The vectorized careful move is the per-robot rules' ``on_segment``, for every
pair (small n) and for the pairs the angles leave possible (large n)."""
from __future__ import annotations

import numpy as np
from hypothesis import given, settings, strategies as st

import gatherlab.algorithms.dieudonne_petit_fast as fast
from gatherlab.geometry.kernel import FloatKernel

COORD = st.one_of(st.integers(-6, 6).map(lambda k: k / 3), st.floats(-2, 2, allow_nan=False),
                  st.integers(-3, 3).map(lambda k: k * 1e-8))


def _reference(pts, target, eps):
    k = FloatKernel(1e-9, eps)
    T = tuple(pts[target])
    out = []
    for i, q in enumerate(pts):
        if i == target:
            out.append(True)
            continue
        out.append(not any(k.on_segment(tuple(r), tuple(q), T) for j, r in enumerate(pts) if j not in (i, target)))
    return np.array(out)


@settings(max_examples=300, deadline=None)
@given(st.lists(st.tuples(COORD, COORD), min_size=2, max_size=14, unique=True), st.data())
def test_free_toward_is_the_reference(points, data):
    pts = np.array(points, dtype=float)
    pts = pts[np.unique(pts, axis=0, return_index=True)[1]]
    target = data.draw(st.integers(0, len(pts) - 1))
    eps = 4.1e-9  # not a round number: no exact tie with the grid of the coordinates
    ref = _reference(pts, target, eps)
    assert np.array_equal(fast.free_toward(pts, target, eps), ref)
    old = fast.PAIRWISE
    try:
        fast.PAIRWISE = 1  # the windowed search over the sorted angles
        assert np.array_equal(fast.free_toward(pts, target, eps), ref)
    finally:
        fast.PAIRWISE = old
