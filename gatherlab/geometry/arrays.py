"""Geometry on numpy arrays of float positions, for the vectorized paths."""
from __future__ import annotations

import numpy as np


def occupied(P: np.ndarray):
    """(points (m, 2), inverse index (n,), counts (m,)) of positions P (n, 2).

    One lexicographic sort of the rows, then the runs of equal rows: the same
    work as ``np.unique(P, axis=0, return_inverse=True, return_counts=True)``."""
    x, y = P[:, 0], P[:, 1]
    order = np.lexsort((y, x))
    xs, ys = x[order], y[order]
    new = np.empty(len(P), dtype=bool)
    new[0] = True
    np.not_equal(xs[1:], xs[:-1], out=new[1:])
    new[1:] |= ys[1:] != ys[:-1]
    gid = np.cumsum(new) - 1
    inv = np.empty(len(P), dtype=np.int64)
    inv[order] = gid
    starts = np.flatnonzero(new)
    cnt = np.diff(np.append(starts, len(P)))
    return np.column_stack([xs[starts], ys[starts]]), inv, cnt


def extent(pts: np.ndarray) -> float:
    """The largest distance from the centroid (the float kernel's scale)."""
    if len(pts) < 2:
        return 0.0
    c = pts.mean(axis=0)
    return float(np.sqrt(((pts - c) ** 2).sum(axis=1)).max())
