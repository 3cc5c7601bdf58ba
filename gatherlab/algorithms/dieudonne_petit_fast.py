"""Dieudonné and Petit's Algorithm 1 for all active robots at once.

A second implementation of :class:`~gatherlab.algorithms.dieudonne_petit.DieudonnePetit`
(which provides it as its ``vectorized`` path), in the global frame; the per-robot
rules stay the reference, and the tests check that both give the same
executions. It reads the configuration once per instant.

Float arrays (``float_decide``), per instant with m occupied points:

* multiplicities: one lexicographic sort of the positions (O(n log n));
* the SEC: Welzl's algorithm on the occupied points that are not strictly inside
  the polygon of the extreme points in 64 directions (all hull vertices survive,
  few others do), then Boundary/Inside for every point at once;
* ``move_to_carefully``: the per-robot rules' ``on_segment`` test for pairs of
  occupied points, written with dot and cross products of their offsets from
  the target (:func:`on_segments`); every pair up to 32 points, beyond that
  only the pairs the angles about the target leave possible;
* the frame-dependent tie of ``choose_closest_position`` is decided, for the
  robots at a tie point only, in each robot's own frame (the same frame the
  per-robot engine draws, see :mod:`gatherlab.model.frames`).

Tolerances are those of :class:`~gatherlab.geometry.kernel.FloatKernel`:
``eps = rel_tol * extent``, extent the largest distance from the centroid.

Exact configurations (``exact_decide``): MaxP, the SEC, Boundary and Inside are
computed once, in the global frame, and the careful-move blocking once per target
(points on one ray from the target share the primitive integer direction of their
offset); each active robot then reads its decision off those tables. Only the tie
of ``choose_closest_position`` is decided in the robot's own frame.
"""
from __future__ import annotations

import math
from math import gcd, lcm
from typing import Callable

import numpy as np

from ..geometry.arrays import extent, occupied
from ..geometry.kernel import FloatKernel
from ..geometry.sec import smallest_enclosing_circle
from .base import Decision

_DIRS = 64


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


#: up to this many occupied points the careful move tests every pair; beyond, only
#: the pairs that the angles around the target leave possible (faster from about
#: 30 points on: 0.25 ms against 110 ms at 1,000)
PAIRWISE = 32


def on_segments(vi: np.ndarray, ri: np.ndarray, vj: np.ndarray, rj: np.ndarray, eps: float) -> np.ndarray:
    """The per-robot rules' ``on_segment(r_j, q_i, target)`` (FloatKernel, within
    eps) for pairs given by their offsets from the target: ``vi``/``vj`` (k, 2)
    and their lengths. With ``vi·vj`` and ``vi × vj``: r_j is within eps of the
    line (|vi × vj| <= eps |vi|) and between the ends (-eps |vi| <= vi·vj <=
    |vi|² + eps |vi|); a q_i within eps of the target is on a segment of one point."""
    cross = np.abs(vi[:, 0] * vj[:, 1] - vi[:, 1] * vj[:, 0])
    dot = vi[:, 0] * vj[:, 0] + vi[:, 1] * vj[:, 1]
    e = eps * ri
    on = (cross <= e) & (dot >= -e) & (dot <= ri * ri + e)
    short = ri <= eps
    if short.any():
        on = np.where(short, np.hypot(vj[:, 0] - vi[:, 0], vj[:, 1] - vi[:, 1]) <= eps, on)
    return on


def free_toward(pts: np.ndarray, target: int, eps: float) -> np.ndarray:
    """For every occupied point, whether ``move_to_carefully(target)`` moves it:
    no other occupied point (the target aside) lies on its segment to the target,
    within eps, as :func:`on_segments` tests."""
    m = len(pts)
    free = np.ones(m, dtype=bool)
    others = (np.arange(m) != target).nonzero()[0]
    if len(others) < 2:
        return free
    v = pts[others] - pts[target]
    rho = np.hypot(v[:, 0], v[:, 1])
    blocked = np.zeros(len(others), dtype=bool)
    for i, j in _pairs(v, rho, eps):
        hit = on_segments(v[i], rho[i], v[j], rho[j], eps)
        blocked[i[hit]] = True
    free[others] = ~blocked
    return free


def _pairs(v: np.ndarray, rho: np.ndarray, eps: float, chunk: int = 1 << 22):
    """Chunks (i, j) of ordered pairs, i != j, among which are all pairs where
    point j may lie on point i's segment: every pair up to :data:`PAIRWISE`
    points; beyond, the pairs with a point j within 4 eps of the target and the
    pairs whose angles about the target differ by at most asin(eps / |vj|) (with
    a margin for rounding), found in the sorted angles."""
    k = len(v)
    if k <= PAIRWISE:
        rows = max(1, chunk // k)
        for a in range(0, k, rows):
            i = np.repeat(np.arange(a, min(k, a + rows)), k)
            j = np.tile(np.arange(k), min(k, a + rows) - a)
            keep = i != j
            yield i[keep], j[keep]
        return
    near = (rho <= 4 * eps).nonzero()[0]
    for a in range(0, len(near), max(1, chunk // k)):
        j = np.repeat(near[a:a + max(1, chunk // k)], k)
        i = np.tile(np.arange(k), len(j) // k)
        keep = i != j
        yield i[keep], j[keep]
    th = np.arctan2(v[:, 1], v[:, 0])
    order = np.argsort(th, kind="stable")
    ts = th[order]
    ext = np.concatenate([ts - 2 * np.pi, ts, ts + 2 * np.pi])  # windows across ±π
    idx = np.concatenate([order, order, order])
    far = order[rho[order] > 4 * eps]  # in angle order: the searches below read ext in order
    w = np.arcsin(np.minimum(1.0, eps / rho[far])) * 1.01 + 1e-12
    lo = np.searchsorted(ext, th[far] - w, side="left")
    hi = np.searchsorted(ext, th[far] + w, side="right")
    counts = hi - lo
    ends = np.cumsum(counts)
    cuts = [0, *np.searchsorted(ends, np.arange(chunk, int(ends[-1]) if len(ends) else 0, chunk)).tolist(), len(far)]
    for start, stop in zip(cuts[:-1], cuts[1:]):
        if stop <= start:
            continue
        c = counts[start:stop]
        j = np.repeat(far[start:stop], c)
        offs = np.arange(c.sum()) - np.repeat(np.cumsum(c) - c, c)
        i = idx[np.repeat(lo[start:stop], c) + offs]
        keep = i != j
        yield i[keep], j[keep]


def analyse_float(P: np.ndarray, rel_tol: float) -> dict:
    """Algorithm 1's case analysis of a float array of positions, in the global frame."""
    pts, inv, cnt = occupied(P)
    eps = rel_tol * extent(pts)
    m = cnt.max()
    maxp = (cnt == m).nonzero()[0]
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



class DieudonnePetitPath:
    """The ``vectorized`` path of Algorithm 1 (see the module docstring).

    ``analyse`` is the per-robot rules' own case analysis, used on the exact
    configuration so that both implementations classify with the same code.
    """

    def __init__(self, analyse: Callable):
        self.analyse = analyse

    @staticmethod
    def unsupported(detection: str) -> str | None:
        return None if detection == "strong" else "the vectorized path reads strong multiplicity"

    @staticmethod
    def float_case(P, rel_tol: float) -> str:
        if (P == P[0]).all():
            return "maxp1"
        return analyse_float(P, rel_tol)["case"]

    def float_decide(self, P, t, active, frames, rel_tol):
        """Destinations (global, one row per active robot), the case, whether a
        frame-dependent tie was taken, and the tolerance eps of the instant.
        Destinations None: every active robot stays (nothing to move)."""
        if (P == P[0]).all():  # gathered: |MaxP| = 1 and every robot on p_max stays
            return None, "maxp1", False, 0.0
        a = analyse_float(P, rel_tol)
        dest, tie = self._destinations(P, t, active, a, frames)
        return dest, a["case"], tie, a["eps"]

    def _destinations(self, P, t, active, a, frames):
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
                target[even] = _first_in_own_frame(frames, P, t, active[even], pts[i1], pts[i2], i1, i2)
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

    def exact_decide(self, config, t: int, active, frames, kernel):
        k = kernel
        pts = config.points
        counts = [config.counts[p] for p in pts]
        case, maxp, circle, boundary, inside = self.analyse(pts, counts, k)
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
                        f = frames.frame(int(r), q, t)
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



def _first_in_own_frame(frames, P, t, robots, p1, p2, i1, i2):
    """choose_closest_position's tie: the first of the two maximal points in
    each robot's own frame (lexicographic order of local coordinates)."""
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



def _free_exact(pts, target: int) -> list[bool]:
    """Exact ``move_to_carefully(target)`` for every occupied point: on each ray
    from the target only the nearest point is free."""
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
