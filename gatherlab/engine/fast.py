"""The fast engine: one instant of Algorithm 1 for all active robots at once.

A second implementation of ``dieudonne-petit``, in the global frame and the float
kernel, vectorized with numpy; the per-robot engine stays the reference, and the
tests check that both give the same executions. Per instant, with m occupied
points:

* multiplicities: ``np.unique`` on the positions as complex numbers (a sort,
  O(n log n));
* the SEC: Welzl's algorithm on the occupied points that are not strictly inside
  the polygon of the extreme points in 64 directions (all hull vertices survive,
  few others do), then Boundary/Inside for every point at once;
* ``move_to_carefully``: the occupied points are sorted by angle around the
  target; points on one ray (within the tolerance) form a run, and only the
  nearest of a run is free to move;
* the frame-dependent tie of ``choose_closest_position`` is decided, for the
  robots at a tie point only, in each robot's own frame (the same frame the
  faithful engine draws, see :mod:`gatherlab.engine.streams`);
* the moves, the σ floor and the random stops, vectorized.

Tolerances are those of :class:`~gatherlab.geometry.kernel.FloatKernel`:
``eps = rel_tol * extent``, extent the largest distance from the centroid.
"""
from __future__ import annotations

import math

import numpy as np

from ..geometry.kernel import FloatKernel
from ..geometry.sec import smallest_enclosing_circle
from .simulation import FaithfulBackend, Summary

_DIRS = 64
_U_GRID = 1 << 16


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
    if len(pts) < 2:
        return 0.0
    c = pts.mean(axis=0)
    return float(np.sqrt(((pts - c) ** 2).sum(axis=1)).max())


def _outside_polygon(pts: np.ndarray, idx: np.ndarray, directions: int, eps: float) -> np.ndarray:
    """The indices ``idx`` of points not strictly inside the polygon of the
    extreme points of ``pts[idx]`` in ``directions`` directions."""
    x, y = pts[idx, 0], pts[idx, 1]
    ext = []
    for a in np.linspace(0, 2 * np.pi, directions, endpoint=False):
        ext.append(int(np.argmax(x * math.cos(a) + y * math.sin(a))))
    poly = pts[idx[np.unique(ext)]]
    if len(poly) < 3:
        return idx
    c = poly.mean(axis=0)
    poly = poly[np.argsort(np.arctan2(poly[:, 1] - c[1], poly[:, 0] - c[0]))]
    inside = np.ones(len(idx), dtype=bool)
    cross = np.empty(len(idx))
    tmp = np.empty(len(idx))
    for a, b in zip(poly, np.roll(poly, -1, axis=0)):
        e0, e1 = b[0] - a[0], b[1] - a[1]
        length = math.hypot(e0, e1)
        if length == 0:
            continue
        np.subtract(y, a[1], out=cross)
        cross *= e0
        np.subtract(x, a[0], out=tmp)
        tmp *= e1
        cross -= tmp
        inside &= cross > eps * length
    return idx[~inside]


def hull_candidates(pts: np.ndarray, eps: float) -> np.ndarray:
    """Indices of the points not strictly inside the polygon of extreme points:
    a superset of the convex hull's vertices (16 directions over every point,
    then 64 over the survivors)."""
    idx = np.arange(len(pts))
    for directions in (16, _DIRS):
        if len(idx) <= 4 * directions:
            break
        idx = _outside_polygon(pts, idx, directions, eps)
    return idx


def free_toward(pts: np.ndarray, target: int, eps: float) -> np.ndarray:
    """For every occupied point, whether ``move_to_carefully(target)`` moves it:
    no other occupied point lies on its segment to the target."""
    m = len(pts)
    free = np.ones(m, dtype=bool)
    others = np.flatnonzero(np.arange(m) != target)
    if len(others) < 2:
        return free
    v = pts[others] - pts[target]
    rho = np.hypot(v[:, 0], v[:, 1])
    th = np.arctan2(v[:, 1], v[:, 0])
    order = np.lexsort((rho, th))
    rho, th = rho[order], th[order]
    near = np.minimum(rho[:-1], rho[1:])
    dth = np.diff(th)
    same = (dth < np.pi / 2) & (near * np.abs(np.sin(dth)) <= eps)
    group = np.concatenate([[0], np.cumsum(~same)])
    wrap = th[0] + 2 * np.pi - th[-1]
    if group[-1] != 0 and wrap < np.pi / 2 and min(rho[0], rho[-1]) * abs(math.sin(wrap)) <= eps:
        group[group == group[-1]] = 0  # the run straddles the angle ±π
    nearest = np.full(group[-1] + 1, np.inf)
    np.minimum.at(nearest, group, rho)
    free[others[order]] = rho <= nearest[group]
    return free


def analyse(P: np.ndarray, rel_tol: float):
    pts, inv, cnt = occupied(P)
    eps = rel_tol * extent(pts)
    m = cnt.max()
    maxp = np.flatnonzero(cnt == m)
    a = {"pts": pts, "inv": inv, "cnt": cnt, "eps": eps, "maxp": maxp}
    if len(maxp) == 1:
        a["case"] = "maxp1"
        return a
    if len(maxp) == 2:
        a["case"] = "maxp2"
        return a
    k = FloatKernel(rel_tol, eps)
    cand = hull_candidates(pts, eps)
    circle = smallest_enclosing_circle([(float(x), float(y)) for x, y in pts[cand]], k)
    c = np.array(circle.centre)
    r = math.sqrt(max(circle.r2, 0.0))
    dc = np.hypot(pts[:, 0] - c[0], pts[:, 1] - c[1])
    on = np.abs(dc - r) <= eps
    inside = ~on
    if not inside.any():
        case = "sec-no-inside"
    elif (dc[inside] <= eps).all():
        case = "sec-inside-at-centre"
    else:
        case = "sec-inside-off-centre"
    # a centre within eps of an occupied point is that point (as the engine snaps)
    j = int(np.argmin(dc))
    if dc[j] <= eps:
        c = pts[j].copy()
    a.update(case=case, c=c, on=on, inside=inside)
    return a


class FastBackend:
    """The vectorized ``dieudonne-petit`` for the float kernel."""

    name = "fast"

    def __init__(self, sim):
        self.sim = sim
        self.rel_tol = sim.kernel.rel_tol
        self.sigma = np.array([float(s) for s in sim.movement.sigma])

    # -- the run loop's interface ------------------------------------------
    def start(self, config):
        if isinstance(config, np.ndarray):
            return config.astype(np.float64, copy=True), []
        return np.array(config.positions, dtype=np.float64).reshape(-1, 2), []

    def step(self, P: np.ndarray, t: int, active: np.ndarray):
        if self.gathered(P):  # |MaxP| = 1 and every robot on p_max: everyone stays
            return P, Summary(active, False, 0.0, "maxp1")
        a = analyse(P, self.rel_tol)
        dest, tie = self.destinations(P, t, active, a)
        new, distance, moved = self.move(P, t, active, dest, a)
        return new, Summary(active, moved, distance, a["case"], tie)

    @staticmethod
    def gathered(P) -> bool:
        return bool((P == P[0]).all())

    @staticmethod
    def bivalent(P) -> bool:
        _, _, cnt = occupied(P)
        return len(cnt) == 2 and cnt[0] == cnt[1]

    @staticmethod
    def key(P):
        return P.tobytes()

    @staticmethod
    def size(P):
        return None

    @staticmethod
    def positions(P) -> list:
        return [tuple(p) for p in P.tolist()]

    @staticmethod
    def points(P):
        return P

    def case(self, P) -> str:
        return analyse(P, self.rel_tol)["case"]

    @staticmethod
    def configuration(P):
        from ..model.configuration import Configuration

        return Configuration(tuple(map(tuple, P.tolist())))

    # -- Compute -------------------------------------------------------------
    def destinations(self, P, t, active, a):
        pts, inv, eps, maxp = a["pts"], a["inv"], a["eps"], a["maxp"]
        own = inv[active]
        dest = P[active].copy()
        tie = False
        if a["case"] == "maxp1":
            target = maxp[0]
            go = (own != target) & free_toward(pts, target, eps)[own]
            dest[go] = pts[target]
            return dest, tie
        if a["case"] == "maxp2":
            i1, i2 = maxp
            d1 = np.hypot(*(pts[own] - pts[i1]).T)
            d2 = np.hypot(*(pts[own] - pts[i2]).T)
            target = np.where(d1 < d2, i1, i2)
            at_max = (own == i1) | (own == i2)
            even = (np.abs(d1 - d2) <= eps) & ~at_max
            if even.any():
                tie = True
                target[even] = self.first_in_own_frame(P, t, active[even], pts[i1], pts[i2], i1, i2)
            free1, free2 = free_toward(pts, i1, eps), free_toward(pts, i2, eps)
            go = ~at_max & np.where(target == i1, free1[own], free2[own])
            dest[go] = pts[target[go]]
            return dest, tie
        c = a["c"]
        if a["case"] == "sec-no-inside":
            dest[:] = c
        elif a["case"] == "sec-inside-at-centre":
            ismax = np.zeros(len(pts), dtype=bool)
            ismax[maxp] = True
            go = a["on"][own] & ismax[own]
            dest[go] = c
        else:
            dest[a["inside"][own]] = c
        return dest, tie

    def first_in_own_frame(self, P, t, robots, p1, p2, i1, i2):
        """choose_closest_position's tie: the first of the two maximal points in
        each robot's own frame (lexicographic order of local coordinates)."""
        frames = self.sim.frames
        if frames.policy == "global":
            first1 = (p1[0], p1[1]) < (p2[0], p2[1])
            return np.full(len(robots), i1 if first1 else i2)
        num_c, num_s, den, k16, mirror = frames.parameters(t, robots)
        cos, sin, scale = num_c / den, num_s / den, k16 / 16
        q = P[robots]

        def local(p):
            dx, dy = p[0] - q[:, 0], p[1] - q[:, 1]
            dy = np.where(mirror, -dy, dy)
            return scale * (cos * dx - sin * dy), scale * (sin * dx + cos * dy)

        x1, y1 = local(p1)
        x2, y2 = local(p2)
        first1 = (x1 < x2) | ((x1 == x2) & (y1 <= y2))
        return np.where(first1, i1, i2)

    # -- Move ----------------------------------------------------------------
    def move(self, P, t, active, dest, a):
        q = P[active]
        delta = dest - q
        dist = np.hypot(delta[:, 0], delta[:, 1])
        moving = dist > 0
        lam = np.ones(len(active))
        mv = self.sim.movement
        if mv.name != "rigid":
            sig = self.sigma[active]
            partial = moving & (dist > sig)
            with np.errstate(divide="ignore", invalid="ignore"):
                lam = np.where(partial, sig / np.where(dist > 0, dist, 1), 1.0)
            if mv.name == "random" and partial.any():
                u = mv.u(t, active[partial]) / _U_GRID
                lam[partial] = lam[partial] + u * (1 - lam[partial])
        stop = np.where((lam == 1)[:, None], dest, q + lam[:, None] * delta)
        # a stop within eps of its destination is the destination
        eps = a["eps"]
        close = (lam != 1) & (np.hypot(*(stop - dest).T) <= eps)
        stop[close] = dest[close]
        new = P.copy()
        new[active] = stop
        travelled = np.hypot(*(stop - q).T)
        return new, float(travelled.sum()), bool(moving.any())


class ExactGlobalBackend(FaithfulBackend):
    """Exact arithmetic, the configuration analysed once per instant.

    MaxP, the SEC, Boundary and Inside are computed once, in the global frame,
    and the careful-move blocking once per target (points on one ray from the
    target share the primitive integer direction of their offset); each active
    robot then reads its decision off those tables. Only the tie of
    ``choose_closest_position`` is decided in the robot's own frame. The moves
    are the faithful engine's (same σ floor, same stops).
    """

    name = "fast"

    def decide(self, config, t: int, active):
        from ..algorithms.base import Decision
        from ..algorithms.dieudonne_petit import analyse as dp_analyse

        k = self.sim.kernel
        pts = config.points
        counts = [config.counts[p] for p in pts]
        case, maxp, circle, boundary, inside = dp_analyse(pts, counts, k)
        index = {p: i for i, p in enumerate(pts)}
        decided = []
        if case in ("maxp1", "maxp2"):
            free = {j: _free_exact(pts, j) for j in maxp}
            for r in active:
                q = config.positions[r]
                i = index[q]
                if i in maxp:
                    decided.append((int(r), Decision(q, case, "at-pmax"), q))
                    continue
                tie = False
                target = maxp[0]
                if case == "maxp2":
                    a, b = maxp
                    cmp = k.compare_sq(k.sq_dist(q, pts[a]), k.sq_dist(q, pts[b]))
                    if cmp == 0:
                        tie = True
                        f = self.sim.frames.frame(int(r), q, t)
                        target = a if f.to_local(pts[a]) <= f.to_local(pts[b]) else b
                    else:
                        target = a if cmp < 0 else b
                if free[target][i]:
                    decided.append((int(r), Decision(pts[target], case, "move-carefully", tie), pts[target]))
                else:
                    decided.append((int(r), Decision(q, case, "blocked", tie), q))
            return decided
        c = circle.centre
        on, ins, ismax = set(boundary), set(inside), set(maxp)
        for r in active:
            q = config.positions[r]
            i = index[q]
            if case == "sec-no-inside" or (case == "sec-inside-at-centre" and i in on and i in ismax) or (
                    case == "sec-inside-off-centre" and i in ins):
                decided.append((int(r), Decision(c, case, "move-to-centre"), c))
            else:
                decided.append((int(r), Decision(q, case, "stay"), q))
        return decided


def _free_exact(pts, target: int) -> list[bool]:
    """Exact ``move_to_carefully(target)`` for every occupied point: on each ray
    from the target only the nearest point is free."""
    from math import gcd, lcm

    t = pts[target]
    rays: dict = {}
    for i, p in enumerate(pts):
        if i == target:
            continue
        dx, dy = p[0] - t[0], p[1] - t[1]
        den = lcm(dx.denominator, dy.denominator)
        a, b = int(dx * den), int(dy * den)
        g = gcd(a, b)
        rays.setdefault((a // g, b // g), []).append((dx * dx + dy * dy, i))
    free = [True] * len(pts)
    for members in rays.values():
        nearest = min(members)[0]
        for d2, i in members:
            free[i] = d2 == nearest
    return free
