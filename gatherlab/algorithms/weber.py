"""Gathering at the Weber point, certified in Coq by the Pactole project.

The program is ``gatherW_pgm`` of Pactole's
``CaseStudies/Gathering/InR2/Weber/Gather_flex_async.v`` (M. Bouverot-Dupuis,
2022; repository MathisBD/pactole_stage, file at revision 5e314a7): a robot goes
to the Weber point (the geometric median) of the robots it sees, each counted with
its multiplicity (strong multiplicity detection), itself included::

    Definition gatherW_pgm obs : location := weber_calc (multi_support obs).

There is no other rule: no case for aligned robots, none for a robot already at
the target (it computes its own position, and stays).

Proven (``weber_correct``): ASYNC, flexible moves (a robot is activated again only
once it reached its target or went at least δ > 0), fair, no robot moving at the
start, frames any similarity centred on the robot, from every start whose Weber
point is unique (``OnlyWeber``: every start not on one line; on a line, when the
median of the robots, with multiplicities, is one point). The key property
(``weber_contract_unique``): robots moving towards the Weber point keep it where
it is, so robots on old snapshots head to the same point.

**Where it is exact, and where it cannot be.** Pactole's ``weber_calc`` is an
axiom: the Weber point has no closed form in general (Bajaj, 1988), so an
implementation computes it exactly only where it has one:

* robots on one line: the median of the robots (with multiplicities), exact with
  exact numbers; when n is even and the two middle robots are apart, every point
  between them is a Weber point (the theorem excludes these starts) and this
  implementation takes the midpoint of the two (its choice: the axiom allows any);
* an occupied point p holding m robots with ``‖Σ u_j‖ ≤ m`` (the sum over the
  other robots of the unit vectors from p towards them): p is the Weber point
  (the optimality condition at a data point). With m ≥ n/2 this holds whatever
  the others (``‖Σ u_j‖ ≤ n - m ≤ m``): p is the target exactly, with no square
  root;
* otherwise the Weber point is not at a robot and has, in general, no exact
  value: it is computed in floats by Weiszfeld's iteration with Vardi and Zhang's
  modification (Proc. Natl. Acad. Sci. 97(4), 2000: an iterate at a robot's
  point moves on), from the centre of gravity, until the gradient's norm g is at
  most 10⁻¹² of n or 10,000 iterations. The result y is then within the error
  bound ``f(y) - f* ≤ g · max_j |y - p_j|`` of the minimum of the sum of distances
  f (by convexity, the Weber point lying in the hull); a point within the float
  kernel's tolerance of an occupied point is that point (the robots then meet on
  it exactly, not within a rounding of it).

So the algorithm is float-only (``float_only``): a start on a line or with a
point of half the robots would be exact, but its runs leave those cases. The
test of ``‖Σ u_j‖ ≤ m`` is made within the kernel's tolerance.
"""
from __future__ import annotations

import math

import numpy as np

from ..errors import GatherlabError
from ..geometry.hull import on_one_line
from ..geometry.kernel import FloatKernel
from .base import Decision, register
from .dieudonne_petit_batch import BAND, in_band
from .gather_line import along
from .global_paths import GlobalPath

CASES = ("gathered", "line", "line-even", "tower", "weiszfeld")
#: Weiszfeld's iteration stops when the gradient's norm is at most this, times n
GRADIENT_TOLERANCE = 1e-12
MAX_ITERATIONS = 10_000


def line_median(points, counts) -> tuple[str, int | tuple[int, int]]:
    """Robots on one line: ("line", index of the median point) or ("line-even",
    (the two middle points' indices)) when the median is a segment."""
    order = along(points)
    n = sum(counts)
    expanded = [i for i in order for _ in range(counts[i])]
    lo, hi = expanded[(n + 1) // 2 - 1], expanded[n // 2]
    return ("line", lo) if lo == hi else ("line-even", (lo, hi))


def _resultant(P: np.ndarray, w: np.ndarray, i: int) -> float:
    """‖Σ_j w_j u_j‖ over the points j ≠ i, u_j the unit vector from point i to j."""
    d = P - P[i]
    r = np.hypot(d[:, 0], d[:, 1])
    r[i] = 1.0
    s = (w[:, None] * d / r[:, None])
    s[i] = 0.0
    return float(np.hypot(*s.sum(axis=0)))


def weiszfeld(P: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, float, int]:
    """The Weber point of the weighted points (not all on a line, none optimal):
    ``(y, g, iterations)``, g the gradient's norm at y (Vardi and Zhang's step at a
    point of the data)."""
    y = (w[:, None] * P).sum(axis=0) / w.sum()
    g = math.inf
    for it in range(1, MAX_ITERATIONS + 1):
        d = P - y
        r = np.hypot(d[:, 0], d[:, 1])
        at = r == 0.0
        rr = np.where(at, 1.0, r)
        q = np.where(at, 0.0, w / rr)
        grad = -(q[:, None] * d).sum(axis=0)  # ∇f(y), f the weighted sum of distances (away from the data)
        g = float(np.hypot(*grad))
        if not at.any() and g <= GRADIENT_TOLERANCE * w.sum():
            return y, g, it
        t = (q[:, None] * P).sum(axis=0) / q.sum()
        if at.any():  # Vardi and Zhang: y is a data point of weight eta; R the resultant of the others
            eta = float(w[at].sum())
            big_r = g
            if big_r <= eta:  # (the data point is optimal: not reached, the caller tested it)
                return y, 0.0, it
            y = (1 - eta / big_r) * t + (eta / big_r) * y
        else:
            if np.array_equal(t, y):
                return y, g, it
            y = t
    return y, g, MAX_ITERATIONS


def weber_target(points, counts, k) -> tuple[str, object, float]:
    """``(case, target, bound)``: the case, the target (an index of ``points`` or a
    point) and the bound on f(target) - f* (0 where the target is exact)."""
    if len(points) == 1:
        return "gathered", 0, 0.0
    if on_one_line(points, k):
        case, which = line_median(points, counts)
        if case == "line":
            return case, which, 0.0
        a, b = which
        return case, k.midpoint(points[a], points[b]), 0.0
    n = sum(counts)
    top = max(range(len(points)), key=lambda i: counts[i])
    if 2 * counts[top] >= n:
        return "tower", top, 0.0
    if k.exact:
        raise GatherlabError("weber needs square roots (the Weber point has no exact value here): run it in "
                             "float arithmetic")
    P = np.array(points, dtype=float)
    w = np.array(counts, dtype=float)
    tol = max(k.rel_tol, 1e-12) * n
    best = min(range(len(points)), key=lambda i: _resultant(P, w, i) - w[i])
    if _resultant(P, w, best) <= w[best] + tol:
        return "tower", best, 0.0
    y, g, _ = weiszfeld(P, w)
    bound = g * float(np.hypot(*(P - y).T).max())
    target = (float(y[0]), float(y[1]))
    near = [i for i, p in enumerate(points) if k.same(p, target)]
    if near:  # within the tolerance of an occupied point: that point
        return "tower", max(near, key=lambda i: (counts[i], -k.sq_dist(points[i], target))), bound
    return "weiszfeld", target, bound


class WeberPath(GlobalPath):
    """The vectorized path: the Weber point is one target for every robot (the
    rule reads the whole configuration, with multiplicities, and commutes with
    similarities), so :func:`weber_target` runs once per configuration, in the
    global frame, instead of once per robot in its own frame. Its cases and its
    float iteration are the rule's own; a target within eps of an occupied point
    is that point, as the engine snaps it."""

    requires = "strong"

    @staticmethod
    def _plan(points, target):
        if isinstance(target, int):
            return [target] * len(points), ["stay" if i == target else "to-weber-point" for i in range(len(points))]
        return [target] * len(points), ["to-weber-point"] * len(points)

    def plan_exact(self, points, counts, k):
        case, target, _ = weber_target(points, counts, k.scaled(points))
        return (case, *self._plan(points, target))

    def plan_float(self, pts, cnt, P, eps, rel_tol):
        case, target, _ = weber_target([tuple(p) for p in pts.tolist()], cnt.tolist(), FloatKernel(rel_tol, eps))
        if isinstance(target, int):
            c = pts[target]
        elif case == "line-even":  # the midpoint: an occupied point within eps of it is that point (the engine's snap)
            c = self.snapped(pts, np.array(target, dtype=np.float64), eps)
        else:  # Weiszfeld's point, which weber_target already took to an occupied point within eps
            c = np.array(target, dtype=np.float64)
        return case, c


# -- the batched path ------------------------------------------------------------------------------------------
LINE, LINE_EVEN, TOWER, WEISZFELD = range(1, len(CASES))  # (0: gathered, decided by the engine)


def _sum_in_order(a: np.ndarray) -> np.ndarray:
    """The sums over the first axis of ``a`` (m, R), term after term: the order of
    :func:`weiszfeld`'s sums of vectors over the m points. numpy reduces the first
    axis of a C-contiguous (m, R) array row after row when R > 1 (with one column
    it sums the m numbers pairwise: an accumulation is then term after term);
    ``tests/unit/test_weber.py`` holds numpy to both orders."""
    assert a.flags.c_contiguous
    return a.sum(axis=0) if a.shape[1] > 1 else np.add.accumulate(a, axis=0)[-1]


def _sum_pairwise(a: np.ndarray) -> np.ndarray:
    """The sums over the first axis of ``a`` (m, R) in numpy's pairwise order for m
    numbers in a row (the order of ``q.sum()`` in :func:`weiszfeld`): below 8 terms
    one after the other; up to 128, eight partial sums, combined as a tree, then
    the rest; beyond, the two halves (cut at a multiple of 8)."""
    m = len(a)
    if m < 8:
        res = a[0]
        for i in range(1, m):
            res = res + a[i]
        return res
    if m <= 128:
        r = [a[j] for j in range(8)]
        i = 8
        while i < m - m % 8:
            r = [r[j] + a[i + j] for j in range(8)]
            i += 8
        res = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]))
        for k in range(i, m):
            res = res + a[k]
        return res
    half = m // 2
    half -= half % 8
    return _sum_pairwise(a[:half]) + _sum_pairwise(a[half:])


def weiszfeld_many(P: np.ndarray, w: np.ndarray) -> np.ndarray:
    """:func:`weiszfeld` for R sets of m weighted points at once (``P`` (R, m, 2),
    ``w`` (R, m)): the same iterates from the same numbers in the same order of
    sums, each set stopped where :func:`weiszfeld` stops it; returns the points y
    (R, 2). The coordinates are laid out (m, R), every set a column."""
    X, Y = np.ascontiguousarray(P[..., 0].T), np.ascontiguousarray(P[..., 1].T)
    Wt = np.ascontiguousarray(w.T)
    wsum = w.sum(axis=1)  # (a sum over one set's weights: numpy's order for m numbers, as w.sum())
    yx, yy = _sum_in_order(Wt * X) / wsum, _sum_in_order(Wt * Y) / wsum
    out = np.empty((len(P), 2))
    todo = np.arange(len(P))
    limit = GRADIENT_TOLERANCE * wsum
    for _ in range(MAX_ITERATIONS):
        dx, dy = X - yx, Y - yy
        r = np.hypot(dx, dy)
        some = not r.all()  # an iterate on a data point (Vardi and Zhang)
        if some:
            at = r == 0.0
            hit = at.any(axis=0)
            q = np.where(at, 0.0, Wt / np.where(at, 1.0, r))
        else:
            q = Wt / r
        g = np.hypot(_sum_in_order(q * dx), _sum_in_order(q * dy))  # the gradient's norm
        # numpy's pairwise order for each set's m numbers: the two ways give the same sums; the rows of the
        # (m, R) array at once are faster for many sets, one contiguous row per set for a few
        qs = _sum_pairwise(q) if q.shape[1] >= 64 else np.ascontiguousarray(q.T).sum(axis=1)
        tx, ty = _sum_in_order(q * X) / qs, _sum_in_order(q * Y) / qs
        same = (tx == yx) & (ty == yy)
        if some:  # an optimal data point stops (weiszfeld returns it); else the step from it
            eta = np.where(at, Wt, 0.0).sum(axis=0)
            stop = np.where(hit, g <= eta, (g <= limit) | same)
            # (a set on a data point that does not stop has g > eta > 0; the others' s is not used)
            s = eta / np.where(hit & ~stop, g, 1.0)
            tx, ty = np.where(hit, (1 - s) * tx + s * yx, tx), np.where(hit, (1 - s) * ty + s * yy, ty)
        else:
            stop = (g <= limit) | same
        if stop.any():
            done = todo[stop]
            out[done, 0], out[done, 1] = yx[stop], yy[stop]
            go = ~stop
            todo = todo[go]
            if not len(todo):
                return out
            # (C-contiguous, every set a column: an index on the second axis may give another layout, and the
            # order of the sums is the layout's)
            X, Y, Wt = (np.ascontiguousarray(A[:, go]) for A in (X, Y, Wt))
            limit, tx, ty = limit[go], tx[go], ty[go]
        yx, yy = tx, ty
    out[todo, 0], out[todo, 1] = yx, yy
    return out


class WeberBatch:
    """:class:`Weber` for B runs (the batched engine): the runs grouped by their
    number m of occupied points, each run's points in the lexicographic order of
    the single engine's ``occupied``, so that every formula of
    :func:`weber_target` is computed on the same numbers in the same order: the
    line test, the median along the line, a tower of half the robots, the
    optimality test at an occupied point, Weiszfeld's iteration
    (:func:`weiszfeld_many`) and the snap to an occupied point within eps.

    Unsure (handed back): a point's distance to the line, the optimality test's
    margin ``‖Σ u_j‖ - m - tol``, or the target's distance to an occupied point
    within a factor 16 of its bound; two occupied points within 16·eps of the
    target; two occupied points near optimal."""

    CASES = CASES
    #: rows of the resultant's (rows, m, m, 2) arrays at a time
    CHUNK = 4096

    @staticmethod
    def runs_per_batch(n: int) -> int:
        """Larger batches than the engine's default: an instant of Weiszfeld's
        iteration lasts as long as its slowest run (up to 10,000 steps), and more
        runs share that tail."""
        return max(16, min(16384, 4_000_000 // (2 * n * n)))

    def decide(self, P: np.ndarray, rel_tol: float):
        B, n, _ = P.shape
        order = np.lexsort((P[..., 1], P[..., 0]), axis=1)
        S = np.take_along_axis(P, order[..., None], axis=1)
        new = np.ones((B, n), dtype=bool)
        new[:, 1:] = (S[:, 1:, 0] != S[:, :-1, 0]) | (S[:, 1:, 1] != S[:, :-1, 1])
        m = new.sum(axis=1)
        target, case = np.empty((B, 2)), np.empty(B, dtype=np.int8)
        unsure, eps = np.zeros(B, dtype=bool), np.empty(B)
        for k in np.unique(m).tolist():
            runs = np.flatnonzero(m == k)
            nw = new[runs]
            pts = S[runs][nw].reshape(len(runs), k, 2)
            starts = np.nonzero(nw)[1].reshape(len(runs), k)
            cnt = np.diff(np.concatenate([starts, np.full((len(runs), 1), n)], axis=1), axis=1)
            target[runs], case[runs], unsure[runs], eps[runs] = self._decide(pts, cnt, n, rel_tol)
        return np.broadcast_to(target[:, None, :], P.shape), case, unsure, eps

    @staticmethod
    def _decide(pts: np.ndarray, cnt: np.ndarray, n: int, rel_tol: float):
        """One m: ``pts`` (R, m, 2) in lexicographic order, ``cnt`` (R, m)."""
        R, m, _ = pts.shape
        rows = np.arange(R)
        c = pts.mean(axis=1)
        dc = pts - c[:, None, :]
        eps = rel_tol * np.sqrt((dc ** 2).sum(axis=2)).max(axis=1)  # (extent(): the kernel's tolerance)
        e = eps[:, None]
        target = np.empty((R, 2))
        case = np.empty(R, dtype=np.int8)
        # on one line: on_one_line's test, from the first point and the farthest from it
        a = pts[:, 0]
        d = pts - a[:, None, :]
        b = pts[rows, (d[..., 0] * d[..., 0] + d[..., 1] * d[..., 1]).argmax(axis=1)]
        u = b - a
        ab = np.hypot(u[:, 0], u[:, 1])
        v = np.abs(u[:, None, 0] * d[..., 1] - u[:, None, 1] * d[..., 0])
        line = (ab <= eps) | (v <= e * ab[:, None]).all(axis=1)
        unsure = (ab > eps) & in_band(v, e * ab[:, None]).any(axis=1)
        if m <= 2:
            line[:] = True
            unsure[:] = False
        li = np.flatnonzero(line)
        if len(li):  # the median along the line (along(): from the first point towards the last)
            pl = pts[li]
            a, u = pl[:, 0], pl[:, -1] - pl[:, 0]
            key = (pl[..., 0] - a[:, None, 0]) * u[:, None, 0] + (pl[..., 1] - a[:, None, 1]) * u[:, None, 1]
            srt = np.argsort(key, axis=1, kind="stable")
            cs = np.take_along_axis(cnt[li], srt, axis=1).cumsum(axis=1)
            lo = srt[np.arange(len(li)), (cs < (n + 1) // 2).sum(axis=1)]
            hi = srt[np.arange(len(li)), (cs < n // 2 + 1).sum(axis=1)]
            ri = np.arange(len(li))
            mid = (pl[ri, lo] + pl[ri, hi]) * 0.5
            target[li] = np.where((lo == hi)[:, None], pl[ri, lo], mid)
            case[li] = np.where(lo == hi, LINE, LINE_EVEN)
        rest = np.flatnonzero(~line)
        if len(rest):
            t, cs, un = WeberBatch._off_line(pts[rest], cnt[rest], n, rel_tol, eps[rest])
            target[rest], case[rest], unsure[rest] = t, cs, unsure[rest] | un
        # a target within eps of an occupied point is that point (the engine snaps it; the rule itself for
        # Weiszfeld's point, to the fullest point within eps)
        dt = np.hypot(pts[..., 0] - target[:, None, 0], pts[..., 1] - target[:, None, 1])
        moved = (case == LINE_EVEN) | (case == WEISZFELD)
        near = dt <= e
        unsure |= moved & (in_band(dt, e).any(axis=1) | ((dt <= e * BAND).sum(axis=1) > 1))
        snap = moved & near.any(axis=1)
        j = dt.argmin(axis=1)
        target = np.where(snap[:, None], pts[rows, j], target)
        case = np.where(snap & (case == WEISZFELD), TOWER, case).astype(np.int8)
        return target, case, unsure, eps

    @staticmethod
    def _margins(P: np.ndarray, w: np.ndarray) -> np.ndarray:
        """``‖Σ_j w_j u_j‖ - w_i`` at every point i (:func:`_resultant`, its formula
        and order of sums): (R, m)."""
        m = P.shape[1]
        d = P[:, None, :, :] - P[:, :, None, :]  # d[r, i, j] = p_j - p_i
        r = np.hypot(d[..., 0], d[..., 1])
        diag = np.eye(m, dtype=bool)
        r[:, diag] = 1.0
        s = w[:, None, :, None] * d / r[..., None]
        s[:, diag] = 0.0
        tot = s.sum(axis=2)
        return np.hypot(tot[..., 0], tot[..., 1]) - w

    @staticmethod
    def _off_line(pts, cnt, n: int, rel_tol: float, eps):
        """Runs not on a line: a tower of half the robots, an optimal occupied
        point, else Weiszfeld's point."""
        R, m, _ = pts.shape
        rows = np.arange(R)
        target = np.empty((R, 2))
        case = np.full(R, WEISZFELD, dtype=np.int8)
        unsure = np.zeros(R, dtype=bool)
        top = cnt.argmax(axis=1)
        tower = 2 * cnt[rows, top] >= n
        target[tower] = pts[rows, top][tower]
        case[tower] = TOWER
        rest = np.flatnonzero(~tower)
        if not len(rest):
            return target, case, unsure
        P, w = pts[rest], cnt[rest].astype(np.float64)
        margin = np.concatenate([WeberBatch._margins(P[i:i + WeberBatch.CHUNK], w[i:i + WeberBatch.CHUNK])
                                 for i in range(0, len(P), WeberBatch.CHUNK)])
        tol = max(rel_tol, 1e-12) * n
        best = margin.argmin(axis=1)
        ri = np.arange(len(rest))
        optimal = margin[ri, best] <= tol
        unsure[rest] = in_band(margin, tol).any(axis=1) | ((margin <= tol * BAND).sum(axis=1) > 1)
        target[rest[optimal]] = P[ri, best][optimal]
        case[rest[optimal]] = TOWER
        wz = np.flatnonzero(~optimal)
        if len(wz):
            target[rest[wz]] = weiszfeld_many(P[wz], w[wz])
        return target, case, unsure


@register("weber")
class Weber:
    """Pactole's gathering at the Weber point (``gatherW_pgm``); see the module
    docstring."""

    requires = "strong"
    summary = "Bouverot-Dupuis's gathering at the Weber point, certified in Coq (Pactole, flexible ASYNC)"
    source = "Bouverot-Dupuis (Pactole, CaseStudies/Gathering/InR2/Weber/Gather_flex_async.v, gatherW_pgm)"
    proved = "certified in Coq: ASYNC, flexible moves, fair, no robot moving at the start, a unique Weber point"
    cases = CASES
    frame_invariant = True
    float_only = True
    vectorized = WeberPath()
    batched = WeberBatch()

    def compute(self, view, kernel) -> Decision:
        k = kernel.scaled(view.points)
        case, target, _ = weber_target(view.points, view.counts, k)
        if isinstance(target, int):
            return Decision(target, case, "stay" if target == view.me else "to-weber-point")
        return Decision(target, case, "to-weber-point")
