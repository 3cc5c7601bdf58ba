"""Geometry on numpy arrays of float positions, for the vectorized paths."""
from __future__ import annotations

import math

import numpy as np


def occupied(P: np.ndarray):
    """(points (m, 2), inverse index (n,), counts (m,)) of positions P (n, 2).

    One lexicographic sort of the rows, then the runs of equal rows: the same
    work as ``np.unique(P, axis=0, return_inverse=True, return_counts=True)``."""
    n = len(P)
    order = np.lexsort((P[:, 1], P[:, 0]))
    S = P.take(order, axis=0)  # (take: a fifth of fancy indexing's time on small arrays)
    new = np.empty(n, dtype=bool)
    new[0] = True
    np.not_equal(S[1:, 0], S[:-1, 0], out=new[1:])
    new[1:] |= S[1:, 1] != S[:-1, 1]
    gid = np.cumsum(new) - 1
    inv = np.empty(n, dtype=np.int64)
    inv[order] = gid
    starts = new.nonzero()[0]
    counts = np.empty(len(starts), dtype=np.int64)
    np.subtract(starts[1:], starts[:-1], out=counts[:-1])
    counts[-1] = n - starts[-1]
    return S.take(starts, axis=0), inv, counts


def extent(pts: np.ndarray) -> float:
    """The largest distance from the centroid (the float kernel's scale)."""
    if len(pts) < 2:
        return 0.0
    g = pts - pts.sum(axis=0) / len(pts)  # (np.mean's own sum and division)
    return math.sqrt((g[:, 0] * g[:, 0] + g[:, 1] * g[:, 1]).max())  # (the root of the largest square: the same)
