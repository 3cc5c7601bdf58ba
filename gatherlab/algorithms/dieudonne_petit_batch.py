"""Dieudonné and Petit's Algorithm 1 for B independent executions at once.

A third implementation of the rules (after the per-robot reference and the
``vectorized`` path of :mod:`~gatherlab.algorithms.dieudonne_petit_fast`), for the
batched engine (:mod:`gatherlab.engine.batched`): the positions of B runs of n
robots are one array ``(B, n, 2)``, and one instant of every run is a fixed
number of numpy operations on it — no Python loop over runs or robots.

It decides what the vectorized path decides, with the same tolerance
``eps = rel_tol * extent`` (extent: the largest distance from the centroid of the
occupied points), but computes some things another way, for arrays of fixed
shape:

* multiplicities from the n × n table of equal positions (not a sort);
* the SEC as the largest of the smallest enclosing circles of all triples of
  robots (the SEC of a set is the SEC of two or three of its points, and no
  subset has a larger one), not Welzl's algorithm;
* the careful move's blocking for every pair of robots at once, the per-robot
  rules' ``on_segment`` test with cross and dot products (the vectorized path
  tests only the pairs the angles leave possible, for large n).

Both agree wherever no quantity the rules compare with eps lies near eps. A run
is **unsure** at an instant when one does: a distance to the SEC's circle or
centre, a bound of the segment test or a difference of the two distances of
``maxp2`` between eps/16 and 16·eps; another circle through two or three robots
that holds every robot within 16·eps and has another centre (near-cocircular
points, or a robot just outside a diameter's circle, where Welzl with a
tolerance may stop at either); a robot within 16·eps of its target; a tie of
``maxp2`` (which is decided in the robot's own frame). The engine hands an unsure run to the single-run
engine, from its start, so that every answer it gives is the single engine's.
The centres of circles are computed by other formulas than Welzl's, so
positions agree with the single engine to rounding, not bit for bit.
"""
from __future__ import annotations

from functools import lru_cache
from typing import NamedTuple

import numpy as np

#: The cases, in the order of their codes in :func:`decide` (as ``CASES`` of the rules).
CASES = ("maxp1", "maxp2", "sec-no-inside", "sec-inside-at-centre", "sec-inside-off-centre")
MAXP1, MAXP2, NO_INSIDE, AT_CENTRE, OFF_CENTRE = range(5)
#: A compared quantity within [eps / BAND, eps * BAND] makes the instant unsure.
BAND = 16.0
#: Two circles are one circle if their centres are closer than SAME_CENTRE times
#: the extent (rounding apart; else the SEC is near-degenerate).
SAME_CENTRE = 1e-12
#: the SEC of triples is sure only for runs whose extent is within these: its circumcentres are sums of
#: products of three coordinates' differences, which underflow (quietly) below about 1e-102 and overflow
#: above about 1e102 (the single engine decides those runs)
SEC_SCALE = (1e-90, 1e90)


@lru_cache(maxsize=None)
def _triples(n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    i, j, k = np.array([(a, b, c) for a in range(n) for b in range(a + 1, n) for c in range(b + 1, n)],
                       dtype=np.intp).reshape(-1, 3).T
    return i, j, k


@lru_cache(maxsize=None)
def _pairs(n: int) -> tuple[np.ndarray, np.ndarray]:
    i, j = np.triu_indices(n, 1)
    return i.astype(np.intp), j.astype(np.intp)


def in_band(x: np.ndarray, eps: np.ndarray) -> np.ndarray:
    """Where ``x`` lies within a factor :data:`BAND` of its bound ``eps`` (an unsure comparison)."""
    return (x > eps / BAND) & (x < eps * BAND)


def blocked(P: np.ndarray, T: np.ndarray, at: np.ndarray, eps: np.ndarray, same: np.ndarray):
    """``move_to_carefully(T)`` for every robot of L runs: (blocked (L, n), unsure (L,)).

    ``P`` (L, n, 2), ``T`` (L, 2) the targets, ``at`` (L, n) the robots on the
    target, ``eps`` (L,), ``same`` (L, n, n) the pairs of robots on one point. Robot i is blocked when another occupied point j (not
    the target) is on its segment to the target, as the per-robot rules'
    ``on_segment`` tests it (see :func:`~gatherlab.algorithms.dieudonne_petit_fast.on_segments`):
    ``|vi × vj| <= eps ρi`` and ``-eps ρi <= vi·vj <= ρi² + eps ρi``, v the
    offsets from the target. Unsure: one of these within a factor 16 of its
    bound, or a robot within 16 eps of the target."""
    vx, vy = P[..., 0] - T[:, None, 0], P[..., 1] - T[:, None, 1]
    rho = np.hypot(vx, vy)
    cross = np.abs(vx[:, :, None] * vy[:, None, :] - vy[:, :, None] * vx[:, None, :])
    away = ~at
    e = eps[:, None] * rho                            # eps |vi|, per robot i
    # j near i's line (and both off the target, j not at i's point): only these can block or be unsure
    run, i, j = np.nonzero((cross < BAND * e[:, :, None]) & away[:, :, None] & away[:, None, :] & ~same)
    ei, ri, c = e[run, i], rho[run, i], cross[run, i, j]
    dot = vx[run, i] * vx[run, j] + vy[run, i] * vy[run, j]
    on = (c <= ei) & (dot >= -ei) & (dot <= ri * ri + ei)
    out = np.zeros(at.shape, dtype=bool)
    out[run[on], i[on]] = True
    unsure = np.zeros(len(P), dtype=bool)
    unsure[run[(c > ei / BAND) | (np.abs(dot) < BAND * ei) | (np.abs(dot - ri * ri) < BAND * ei)]] = True
    unsure |= (away & (rho <= BAND * eps[:, None])).any(axis=1)
    return out, unsure


#: runs per pass of :func:`sec`: its arrays (runs × triples) then stay in the processor's cache
#: (measured: 2,048 runs of 11 robots take 40 ms in one pass, 13 ms in passes of 256)
SEC_CHUNK = 256


def sec(P: np.ndarray, eps: np.ndarray, ext: np.ndarray):
    """The SEC of each of L runs: (centre (L, 2), radius (L,), unsure (L,));
    ``ext`` the extent of each run (the scale of the tolerance).

    The circle of every triple of robots: on its longest side where an angle is
    90° or more (collinear and repeated points included), else its circumcircle;
    the SEC is the largest. A triple whose circle cannot be within BAND·eps of the
    SEC is left out before its circle is computed (an acute triangle's
    circumradius is at most its longest side over √3, and the SEC's radius at
    least half the diameter): the same circles win, the same candidates are
    compared. A run whose extent is outside :data:`SEC_SCALE` is unsure (its
    sums of degree three underflow or overflow). Each run's answer is its own: the
    runs are taken :data:`SEC_CHUNK` at a time."""
    if len(P) <= SEC_CHUNK:
        return _sec(P, eps, ext)
    parts = [_sec(P[a:a + SEC_CHUNK], eps[a:a + SEC_CHUNK], ext[a:a + SEC_CHUNK])
             for a in range(0, len(P), SEC_CHUNK)]
    cen, r, unsure = zip(*parts)
    return np.concatenate(cen), np.concatenate(r), np.concatenate(unsure)


@lru_cache(maxsize=None)
def _triple_sides(n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """For every triple (i, j, k) of :func:`_triples`, the indices of its pairs ij,
    jk and ik among :func:`_pairs`."""
    i, j, k = _triples(n)
    pi, pj = _pairs(n)
    index = np.full((n, n), -1, dtype=np.intp)
    index[pi, pj] = np.arange(len(pi))
    return index[i, j], index[j, k], index[i, k]


def _sec(P: np.ndarray, eps: np.ndarray, ext: np.ndarray):
    L, n = P.shape[:2]
    i, j, k = _triples(n)
    X, Y = np.ascontiguousarray(P[..., 0]), np.ascontiguousarray(P[..., 1])
    pi, pj = _pairs(n)
    gx, gy = X[:, pi] - X[:, pj], Y[:, pi] - Y[:, pj]
    sq = gx * gx + gy * gy  # (L, pairs): the squared distances
    half = sq / 4
    sij, sjk, sik = _triple_sides(n)
    longest = np.maximum(np.maximum(sq[:, sij], sq[:, sjk]), sq[:, sik])
    # a triple's circle: on its longest side (radius half of it) or an acute triangle's circumcircle (at most the
    # longest side over sqrt 3); the SEC's radius is at least half the diameter: a triple whose longest side is
    # below sqrt(3)/2 times (the diameter less 2 BAND eps) is neither the SEC nor within BAND eps of it
    low_d = np.maximum(np.sqrt(sq.max(axis=1)) / 2 - BAND * eps, 0.0)
    rs, ts = np.nonzero(longest >= (3 * (1 - 1e-6)) * (low_d * low_d)[:, None])
    ti, tj, tk = i[ts], j[ts], k[ts]
    ax, ay = X[rs, ti], Y[rs, ti]
    bx, by = X[rs, tj] - ax, Y[rs, tj] - ay  # b - a
    cx, cy = X[rs, tk] - ax, Y[rs, tk] - ay  # c - a
    ab2, ca2 = bx * bx + by * by, cx * cx + cy * cy
    dx, dy = cx - bx, cy - by  # c - b
    bc2 = dx * dx + dy * dy
    at_a, at_b, at_c = ab2 + ca2 <= bc2, ab2 + bc2 <= ca2, bc2 + ca2 <= ab2
    acute = ~(at_a | at_b | at_c)
    d = 2 * (bx * cy - by * cx)
    d = np.where(acute, d, 1.0)
    ux, uy = (cy * ab2 - by * ca2) / d, (bx * ca2 - cx * ab2) / d
    r2 = np.where(acute, ux * ux + uy * uy, np.where(at_a, bc2, np.where(at_b, ca2, ab2)) / 4)
    starts = np.searchsorted(rs, np.arange(L))
    top = np.maximum.reduceat(r2, starts)
    first_max = np.flatnonzero(r2 == top[rs])
    best = first_max[np.searchsorted(rs[first_max], np.arange(L))]  # each run's first largest (a flat index)

    def centres(sel):
        """The centres of the candidate triples ``sel`` (each coordinate on its own: the same sums)."""
        out = []
        for A, V, W, U in ((ax, bx, cx, ux), (ay, by, cy, uy)):
            a = A[sel]
            b, c = a + V[sel], a + W[sel]
            out.append(np.where(acute[sel], a + U[sel],
                                np.where(at_a[sel], (b + c) / 2, np.where(at_b[sel], (c + a) / 2, (a + b) / 2))))
        return np.stack(out, axis=-1)

    r = np.sqrt(r2[best])
    # Welzl with a tolerance may stop at any circle through two or three robots that
    # holds every robot within eps: another such circle, of another centre, is unsure
    low = np.maximum(r - BAND * eps, 0.0)
    same = np.maximum(ext * SAME_CENTRE, 0.0)
    cand = np.flatnonzero(r2 >= (low * low)[rs])  # (every run's largest among them: best is in cand)
    around = centres(cand)
    cen = around[np.searchsorted(cand, best)]
    cands = [(rs[cand], around, np.sqrt(r2[cand]))]
    rs2, ps = np.nonzero(half >= (low * low)[:, None])
    mids = np.stack([(X[rs2, pi[ps]] + X[rs2, pj[ps]]) / 2, (Y[rs2, pi[ps]] + Y[rs2, pj[ps]]) / 2], axis=-1)
    cands.append((rs2, mids, np.sqrt(half[rs2, ps])))
    unsure = ~((ext >= SEC_SCALE[0]) & (ext <= SEC_SCALE[1]))
    for rr, cc, rad in cands:
        other = np.hypot(*(cc - cen[rr]).T) > same[rr]
        if not other.any():
            continue
        rr, cc, rad = rr[other], cc[other], rad[other]
        reach = np.hypot(X[rr] - cc[:, None, 0], Y[rr] - cc[:, None, 1]).max(axis=1) - rad
        unsure[rr[reach <= BAND * eps[rr]]] = True
    return cen, r, unsure


class Occupied(NamedTuple):
    """The occupied points of B runs (:func:`configuration`)."""

    eq: np.ndarray           # (B, n, n) the pairs of robots on one point
    cnt: np.ndarray | None   # (B, n) each robot's multiplicity (None unless asked)
    first: np.ndarray        # (B, n) the first robot of each point
    m: np.ndarray            # (B,) the number of occupied points
    cen: np.ndarray          # (B, 2) the centroid of the occupied points
    ext: np.ndarray          # (B,) the extent: the largest distance from cen, the single engine's
    eps: np.ndarray          # (B,) the tolerance, rel_tol * ext
    x: np.ndarray            # (B, n) the coordinates, each array contiguous
    y: np.ndarray


def configuration(P: np.ndarray, rel_tol: float, counts: bool = True) -> Occupied:
    """The occupied points of each run of ``P`` (B, n, 2) and its tolerance."""
    n = P.shape[1]
    x, y = np.ascontiguousarray(P[..., 0]), np.ascontiguousarray(P[..., 1])  # (rows reduce fast)
    eq = (x[:, :, None] == x[:, None, :]) & (y[:, :, None] == y[:, None, :])
    first = eq.argmax(axis=2) == np.arange(n)  # no robot before it on its point (eq is reflexive)
    m = first.sum(axis=1)
    cen = np.stack([np.where(first, x, 0.0).sum(axis=1), np.where(first, y, 0.0).sum(axis=1)], axis=1) / m[:, None]
    dx, dy = x - cen[:, None, 0], y - cen[:, None, 1]
    ext = np.sqrt(np.where(first, dx * dx + dy * dy, 0.0).max(axis=1))  # (the single engine's formula)
    return Occupied(eq, eq.sum(axis=2) if counts else None, first, m, cen, ext, rel_tol * ext, x, y)


def decide(P: np.ndarray, rel_tol: float):
    """One Compute of every robot of B runs (positions ``P`` (B, n, 2), none gathered).

    Returns (destinations (B, n, 2), case codes (B,), unsure (B,), eps (B,)).
    A robot's decision does not depend on who else is active (one snapshot per
    instant), so every robot's destination is given; the engine moves the active ones.
    """
    B, n, _ = P.shape
    occ = configuration(P, rel_tol)
    eq, cnt, ext, eps = occ.eq, occ.cnt, occ.ext, occ.eps
    top = cnt.max(axis=1)
    ismax = cnt == top[:, None]
    kmax = ismax.sum(axis=1) // top
    case = np.where(kmax == 1, MAXP1, np.where(kmax == 2, MAXP2, OFF_CENTRE))
    dest = P.copy()
    unsure = np.zeros(B, dtype=bool)

    one = np.flatnonzero(kmax == 1)
    if len(one):
        Pl, el = P[one], eps[one]
        t = np.argmax(ismax[one], axis=1)
        T = Pl[np.arange(len(one)), t]
        at = eq[one, t]
        blk, uns = blocked(Pl, T, at, el, eq[one])
        go = ~at & ~blk
        dest[one] = np.where(go[..., None], T[:, None, :], Pl)
        unsure[one] |= uns

    two = np.flatnonzero(kmax == 2)
    if len(two):
        Pl, el, ml = P[two], eps[two], ismax[two]
        r = np.arange(len(two))
        t1 = np.argmax(ml, axis=1)
        at1 = eq[two, t1]
        t2 = np.argmax(ml & ~at1, axis=1)
        at2 = eq[two, t2]
        T1, T2 = Pl[r, t1], Pl[r, t2]
        d1 = np.hypot(*(Pl - T1[:, None, :]).transpose(2, 0, 1))
        d2 = np.hypot(*(Pl - T2[:, None, :]).transpose(2, 0, 1))
        at_max = at1 | at2
        b1, u1 = blocked(Pl, T1, at1, el, eq[two])
        b2, u2 = blocked(Pl, T2, at2, el, eq[two])
        to1 = d1 < d2
        go = ~at_max & np.where(to1, ~b1, ~b2)
        dest[two] = np.where(go[..., None], np.where(to1[..., None], T1[:, None, :], T2[:, None, :]), Pl)
        # a tie (decided in the robot's own frame) or all but one
        even = (~at_max & (np.abs(d1 - d2) < BAND * el[:, None])).any(axis=1)
        unsure[two] |= u1 | u2 | even

    many = np.flatnonzero(kmax >= 3)
    if len(many):
        Pl, el = P[many], eps[many]
        c, r, uns = sec(Pl, el, ext[many])
        dc = np.hypot(Pl[..., 0] - c[:, None, 0], Pl[..., 1] - c[:, None, 1])
        gap = np.abs(dc - r[:, None])
        e = el[:, None]
        on = gap <= e
        inside = ~on
        none_inside = ~inside.any(axis=1)
        at_centre = ~none_inside & ~(inside & (dc > e)).any(axis=1)
        code = np.where(none_inside, NO_INSIDE, np.where(at_centre, AT_CENTRE, OFF_CENTRE))
        # a centre within eps of an occupied point is that point (as the engine snaps)
        j = np.argmin(dc, axis=1)
        rl = np.arange(len(many))
        snap = dc[rl, j] <= el
        c = np.where(snap[:, None], Pl[rl, j], c)
        move = np.where((code == NO_INSIDE)[:, None], True,
                        np.where((code == AT_CENTRE)[:, None], on & ismax[many], inside))
        dest[many] = np.where(move[..., None], c[:, None, :], Pl)
        case[many] = code
        unsure[many] |= uns | in_band(gap, e).any(axis=1) | in_band(dc, e).any(axis=1)
    return dest, case, unsure, eps


class DieudonnePetitBatch:
    """The ``batched`` path of :class:`~gatherlab.algorithms.dieudonne_petit.DieudonnePetit`."""

    CASES = CASES

    @staticmethod
    def decide(P: np.ndarray, rel_tol: float):
        return decide(P, rel_tol)
