"""Batched paths (:class:`~gatherlab.algorithms.base.BatchedPath`) for the
algorithms decided on the whole configuration at once: the centre of gravity of
the occupied points, of the robots, the centre of the smallest enclosing circle,
Pactole's ``gather-r2`` and ``gather-line``.

B runs of n robots are one array ``(B, n, 2)``; one instant of every run is a
fixed number of numpy operations, as :mod:`~gatherlab.algorithms.global_paths`
decides one run: the tolerance ``eps = rel_tol * extent`` (extent: the largest
distance from the centroid of the occupied points), the occupied points from the
n × n table of equal positions, a target snapped to an occupied point within eps
of it. A run is **unsure** at an instant (and handed back to the single engine)
where the two could decide otherwise. The centres of gravity are the single
engine's sums in another order, so they agree with it to a few roundings of the
extent, far below eps: there a distance from the centre to a robot within
``NEAR`` (10⁻⁴) of eps, relatively, or two occupied points within eps of it, is
unsure. The SEC is :func:`~gatherlab.algorithms.dieudonne_petit_batch.sec` (every
triple's circle, the largest), another formula than Welzl's, so where it is read
the band is eps/16 to 16·eps, besides its own unsure runs. Positions agree with
the single engine to rounding.
"""
from __future__ import annotations

import numpy as np

from .dieudonne_petit_batch import BAND, Occupied, configuration, sec

#: a distance within this fraction of eps of eps makes a centre of gravity's instant unsure
NEAR = 1e-4


def _to_point(P: np.ndarray, occ: Occupied, c: np.ndarray, unsure: np.ndarray,
              lo: float = 1 - NEAR, hi: float = 1 + NEAR):
    """Every robot's destination: the centre ``c`` (B, 2), or the occupied point
    within eps of it; (destinations, case codes, unsure, eps). A distance in
    (lo·eps, hi·eps) is unsure."""
    B = len(P)
    first, eps = occ.first, occ.eps
    d = np.hypot(occ.x - c[:, None, 0], occ.y - c[:, None, 1])  # (as the single engine's snapped(): no square
    # underflows on a tiny configuration)
    rows = np.arange(B)
    j = d.argmin(axis=1)
    near = d <= eps[:, None]
    target = np.where(near[rows, j][:, None], P[rows, j], c)
    unsure = unsure | ((d > eps[:, None] * lo) & (d < eps[:, None] * hi)).any(axis=1) | (
        (near & first).sum(axis=1) > 1)
    dest = np.broadcast_to(target[:, None, :], P.shape)  # (read-only: one target per run)
    return dest, np.zeros(B, dtype=np.int8), unsure, eps


class CentreOfGravityBatch:
    """Every robot to the centre of gravity of the occupied points
    (``weighted=False``) or of the robots (``weighted=True``)."""

    def __init__(self, weighted: bool, case: str):
        self.weighted = weighted
        self.CASES = (case,)

    def decide(self, P: np.ndarray, rel_tol: float):
        occ = configuration(P, rel_tol, counts=False)
        c = P.mean(axis=1) if self.weighted else occ.cen
        return _to_point(P, occ, c, np.zeros(len(P), dtype=bool))


class SecCentreBatch:
    """Every robot to the centre of the smallest enclosing circle."""

    CASES = ("sec-centre",)

    def decide(self, P: np.ndarray, rel_tol: float):
        occ = configuration(P, rel_tol, counts=False)
        B = len(P)
        c, unsure = np.empty((B, 2)), np.zeros(B, dtype=bool)
        # the SEC of the occupied points, runs of m points together (m points have C(m, 3) triples,
        # a robot repeated on a point adds none but the circles on its pairs, which sec() reads besides)
        order = np.argsort(~occ.first, axis=1, kind="stable")  # each run's points, first robots first
        for m in np.unique(occ.m).tolist():
            runs = np.flatnonzero(occ.m == m)
            Q = np.take_along_axis(P[runs], order[runs, :m, None], axis=1)
            if m < 3:  # two points: the SEC is on their segment
                c[runs] = Q.mean(axis=1)
            else:
                c[runs], _, unsure[runs] = sec(Q, occ.eps[runs], occ.ext[runs])
        return _to_point(P, occ, c, unsure, 1 / BAND, BAND)


class GatherLineBatch:
    """Pactole's gathering on a line (``gather-line``) for B runs: a unique tower,
    else three points' middle one, else the two extremal points stay and the
    others go to their midpoint (an occupied point within eps of it is that
    point). Unsure: a point off the line by more than eps/16 (the rules refuse a
    view off the line: the single engine says so), or the midpoint's distance to
    an occupied point between eps/16 and 16·eps."""

    CASES = ("majority", "three", "generic")

    def decide(self, P: np.ndarray, rel_tol: float):
        B, n, _ = P.shape
        rows = np.arange(B)
        x, y = P[..., 0], P[..., 1]
        occ = configuration(P, rel_tol)
        eq, cnt, first, m, eps = occ.eq, occ.cnt, occ.first, occ.m, occ.eps
        # the two ends: the lexicographically first and last points (on a line, its ends)
        big = np.inf
        lo_x, hi_x = x.min(axis=1), x.max(axis=1)
        a = np.where(x == lo_x[:, None], y, big).argmin(axis=1)
        b = np.where(x == hi_x[:, None], y, -big).argmax(axis=1)
        A, Bp = P[rows, a], P[rows, b]
        u = Bp - A
        length = np.hypot(u[:, 0], u[:, 1])
        off = np.abs(u[:, None, 0] * (y - A[:, None, 1]) - u[:, None, 1] * (x - A[:, None, 0])) / length[:, None]
        unsure = (off > eps[:, None] / BAND).any(axis=1)
        top = cnt.max(axis=1)
        towers = ((cnt == top[:, None]) & first).sum(axis=1)
        case = np.where(towers == 1, 0, np.where(m == 3, 1, 2)).astype(np.int8)
        tower = np.where(cnt == top[:, None], np.arange(n), n).min(axis=1)
        extremal = eq[rows, a] | eq[rows, b]  # the robots on the two ends
        middle = np.where(~extremal, np.arange(n), n).min(axis=1)  # (three points: a robot on the middle one)
        mid = (A + Bp) / 2
        d = np.hypot(x - mid[:, None, 0], y - mid[:, None, 1])
        j = d.argmin(axis=1)
        mid = np.where((d[rows, j] <= eps)[:, None], P[rows, j], mid)
        generic = case == 2
        unsure |= generic & (((d > eps[:, None] / BAND) & (d < eps[:, None] * BAND)).any(axis=1)
                             | (((d <= eps[:, None] * BAND) & first).sum(axis=1) > 1))
        dest = np.where(generic[:, None, None] & ~extremal[..., None], mid[:, None, :], P)
        dest = np.where((case == 0)[:, None, None], P[rows, np.minimum(tower, n - 1)][:, None, :], dest)
        dest = np.where((case == 1)[:, None, None], P[rows, np.minimum(middle, n - 1)][:, None, :], dest)
        return dest, case, unsure, eps


class GatherR2Batch:
    """Pactole's ``gatherR2_pgm`` (``gather-r2``) for B runs: a unique tower; else
    the target of the SEC's occupied points (three: the triangle's target by its
    sorted sides; else the SEC's centre), snapped to an occupied point within eps;
    clean: every robot to it; dirty: the robots on the SEC or at the target stay.
    Unsure: the SEC's own unsure runs (another formula than Welzl's), a distance to
    the circle or to the target between eps/16 and 16·eps, or two sides of the
    triangle whose lengths differ by that much (the classification's equalities
    within eps); fewer than three robots (the SEC of triples needs three)."""

    CASES = ("majority", "clean-diameter", "dirty-diameter", "clean-triangle", "dirty-triangle",
             "clean-generic", "dirty-generic")

    def decide(self, P: np.ndarray, rel_tol: float):
        B, n, _ = P.shape
        occ = configuration(P, rel_tol)
        cnt, first, ext, eps = occ.cnt, occ.first, occ.ext, occ.eps
        top = cnt.max(axis=1)
        towers = ((cnt == top[:, None]) & first).sum(axis=1)
        tower = np.where(cnt == top[:, None], np.arange(n), n).min(axis=1)
        dest = P.copy()
        case = np.zeros(B, dtype=np.int8)
        unsure = np.zeros(B, dtype=bool)
        if n < 3:
            return dest, case, np.ones(B, dtype=bool), eps
        maj = towers == 1
        dest[maj] = P[maj, tower[maj]][:, None, :]
        rest = np.flatnonzero(~maj)
        if not len(rest):
            return dest, case, unsure, eps
        Pl, el, fl = P[rest], eps[rest], first[rest]
        rl = np.arange(len(rest))
        e = el[:, None]
        c, r, uns = sec(Pl, el, ext[rest])
        dc = np.hypot(Pl[..., 0] - c[:, None, 0], Pl[..., 1] - c[:, None, 1])
        gap = np.abs(dc - r[:, None])
        on = gap <= e
        uns |= (fl & (gap > e / BAND) & (gap < e * BAND)).any(axis=1)
        k = (on & fl).sum(axis=1)
        target = c.copy()
        tri = np.flatnonzero(k == 3)
        if len(tri):
            # the three points on the SEC, each once; sides opposite each vertex, sorted
            idx = np.argsort(~(on & fl)[tri], axis=1, kind="stable")[:, :3]
            V = np.take_along_axis(Pl[tri], idx[..., None], axis=1)  # (T, 3, 2)
            opp = np.stack([np.hypot(*(V[:, (i + 1) % 3] - V[:, (i + 2) % 3]).T) for i in range(3)], axis=1)
            order = np.argsort(opp, axis=1, kind="stable")
            s = np.take_along_axis(opp, order, axis=1)  # a <= b <= c (lengths)
            et = el[tri]
            ab, bc, ac = s[:, 1] - s[:, 0], s[:, 2] - s[:, 1], s[:, 2] - s[:, 0]
            near = lambda d: (d > et / BAND) & (d < et * BAND)  # noqa: E731
            uns[tri] |= near(ab) | near(bc) | near(ac)
            equi = ac <= et
            low, high = ab <= et, bc <= et
            both = low & high
            low = np.where(both, ab <= bc, low)
            high = np.where(both, ~low, high)
            ti = np.arange(len(tri))
            apex = np.where(low, order[:, 2], order[:, 0])  # the vertex opposite side c, or side a
            scal = order[:, 2]  # the vertex opposite the longest side
            vert = np.where(equi, -1, np.where(low | high, apex, scal))
            mean = V.mean(axis=1)
            chosen = V[ti, np.maximum(vert, 0)]
            target[tri] = np.where((vert < 0)[:, None], mean, chosen)
        dt = np.hypot(Pl[..., 0] - target[:, None, 0], Pl[..., 1] - target[:, None, 1])
        j = dt.argmin(axis=1)
        target = np.where((dt[rl, j] <= el)[:, None], Pl[rl, j], target)
        uns |= (fl & (dt > e / BAND) & (dt < e * BAND)).any(axis=1) | (((dt <= e * BAND) & fl).sum(axis=1) > 1)
        dt = np.hypot(Pl[..., 0] - target[:, None, 0], Pl[..., 1] - target[:, None, 1])
        at = dt <= e
        clean = (on | at).all(axis=1)
        stay = at | (~clean[:, None] & on)
        dest[rest] = np.where(stay[..., None], Pl, target[:, None, :])
        shape = np.where(k == 2, 0, np.where(k == 3, 1, 2))
        case[rest] = 1 + 2 * shape + (~clean)
        unsure[rest] = uns
        return dest, case, unsure, eps
