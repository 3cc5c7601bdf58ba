"""Vectorized paths for the algorithms whose rules have no frame-dependent choice.

For such an algorithm every robot's decision is a function of the configuration
and of the point the robot is on, whatever its frame (the rules commute with
similarities). So the configuration is analysed once per instant, in the global
frame, and each occupied point gets its destination; the active robots read
theirs off that table. The per-robot rules stay the reference: the tests check
that both give the same executions.

* Exact configurations (``exact_decide``): the algorithm's own ``analyse`` and
  ``decide_one`` on the global occupied points, once per point.
* Float arrays (``float_decide``): numpy for what grows with n (multiplicities,
  centres of gravity, which points are on the SEC), the algorithm's rules on the
  few points it singles out (the SEC's support, a triangle); the float kernel's
  tolerance ``eps = rel_tol * extent`` as on the per-robot path, and a
  destination within eps of an occupied point is that point (as the engine snaps).
"""
from __future__ import annotations

import math
from typing import Callable

import numpy as np

from ..errors import GatherlabError
from ..geometry.arrays import extent, occupied
from ..geometry.kernel import FloatKernel
from ..geometry.sec import smallest_enclosing_circle
from ..model.view import detection_at_least
from .base import Decision
from .dieudonne_petit_fast import hull_candidates


class GlobalPath:
    """The shared part: the table of destinations per occupied point.

    Subclasses give ``requires`` (the detection their float path reads) and
    ``plan_exact(points, counts, kernel)`` / ``plan_float(pts, cnt, P, eps,
    rel_tol)``; a plan is ``(case, destination per point, action per point)``;
    a float plan's destinations may be one point ``(2,)``, every point's.
    """

    requires = "none"

    def unsupported(self, detection: str) -> str | None:
        if not detection_at_least(detection, self.requires):
            return f"the vectorized path reads {self.requires} multiplicity"
        return None

    # -- exact ---------------------------------------------------------------
    def exact_decide(self, config, t: int, active, frames, kernel):
        pts = config.points
        counts = [config.counts[p] for p in pts]
        case, dests, actions = self.plan_exact(pts, counts, kernel)
        index = {p: i for i, p in enumerate(pts)}
        out = []
        for r in active:
            i = index[config.positions[r]]
            d = dests[i]
            d = pts[d] if isinstance(d, int) else d
            out.append((int(r), Decision(d, case, actions[i]), d))
        return out

    # -- float ---------------------------------------------------------------
    def _analysis(self, P, rel_tol: float):
        pts, inv, cnt = occupied(P)
        eps = rel_tol * extent(pts)
        return pts, inv, cnt, eps

    def float_case(self, P, rel_tol: float) -> str:
        pts, inv, cnt, eps = self._analysis(P, rel_tol)
        return self.plan_float(pts, cnt, P, eps, rel_tol)[0]

    def float_decide(self, P, t, active, frames, rel_tol):
        pts, inv, cnt, eps = self._analysis(P, rel_tol)
        case, D = self.plan_float(pts, cnt, P, eps, rel_tol)[:2]
        if len(pts) == 1:
            return None, case, False, eps
        if D.ndim == 1:  # one target for every robot
            dest = np.empty((len(active), 2))
            dest[:] = D
            return dest, case, False, eps
        return D.take(inv.take(active), axis=0), case, False, eps

    @staticmethod
    def snapped(pts: np.ndarray, c: np.ndarray, eps: float) -> np.ndarray:
        """``c``, or the occupied point within eps of it."""
        g = pts - c
        d = np.hypot(g[:, 0], g[:, 1])
        j = int(np.argmin(d))
        return pts[j].copy() if d[j] <= eps else np.asarray(c, dtype=np.float64)

    @staticmethod
    def sec(pts: np.ndarray, eps: float, rel_tol: float):
        """The SEC of float points (Welzl on the candidates of its support) and,
        for every point, whether it is on it (within eps)."""
        k = FloatKernel(rel_tol, eps)
        cand = hull_candidates(pts, eps)
        circle = smallest_enclosing_circle([(float(x), float(y)) for x, y in pts[cand]], k)
        c = np.array(circle.centre, dtype=np.float64)
        r = math.sqrt(max(circle.r2, 0.0))
        dc = np.hypot(pts[:, 0] - c[0], pts[:, 1] - c[1])
        return c, np.abs(dc - r) <= eps, dc, k


class CentreOfGravityPath(GlobalPath):
    """Every robot to the centre of gravity: of the occupied points
    (``weighted=False``) or of the robots (``weighted=True``, every robot counted)."""

    def __init__(self, weighted: bool, case: str, action: str = "move-to-centre"):
        self.weighted = weighted
        self.case, self.action = case, action
        self.requires = "strong" if weighted else "none"

    def plan_exact(self, points, counts, k):
        if len(points) == 1:
            return self.case, [0], ["at-centre"]
        w = counts if self.weighted else [1] * len(points)
        total = sum(w)
        c = (sum(c * p[0] for p, c in zip(points, w)) / total, sum(c * p[1] for p, c in zip(points, w)) / total)
        return self.case, [c] * len(points), [self.action] * len(points)

    def plan_float(self, pts, cnt, P, eps, rel_tol):
        if len(pts) == 1:
            return self.case, pts
        on = P if self.weighted else pts
        c = on.sum(axis=0) / len(on)  # (np.mean's own sum and division)
        return self.case, self.snapped(pts, c, eps)


class SecCentrePath(GlobalPath):
    """Every robot to the centre of the smallest enclosing circle."""

    def plan_exact(self, points, counts, k):
        if len(points) == 1:
            return "sec-centre", [0], ["at-centre"]
        c = smallest_enclosing_circle(points, k).centre
        return "sec-centre", [c] * len(points), ["move-to-centre"] * len(points)

    def plan_float(self, pts, cnt, P, eps, rel_tol):
        if len(pts) == 1:
            return "sec-centre", pts
        c = self.sec(pts, eps, rel_tol)[0]
        return "sec-centre", self.snapped(pts, c, eps)


class GatherR2Path(GlobalPath):
    """Pactole's ``gatherR2_pgm`` (see :mod:`gatherlab.algorithms.gather_r2`)."""

    requires = "strong"

    def __init__(self, analyse: Callable, decide_one: Callable, target_triangle: Callable):
        self.analyse, self.decide_one, self.target_triangle = analyse, decide_one, target_triangle

    def plan_exact(self, points, counts, k):
        case, tower, target, on_sec = self.analyse(points, counts, k)
        dests, actions = [], []
        on = set(on_sec or ())
        for i in range(len(points)):
            d, a = self.decide_one(points, i, case, tower, target, on, k)
            dests.append(d)
            actions.append(a)
        return case, dests, actions

    def plan_float(self, pts, cnt, P, eps, rel_tol):
        top = np.flatnonzero(cnt == cnt.max())
        if len(top) == 1:
            return "majority", pts[top[0]]
        c, on, _, k = self.sec(pts, eps, rel_tol)
        idx = np.flatnonzero(on)
        if len(idx) == 3:
            target = np.array(self.target_triangle(*(tuple(map(float, pts[i])) for i in idx), k), dtype=np.float64)
            shape = "triangle"
        else:
            target, shape = c, ("diameter" if len(idx) == 2 else "generic")
        target = self.snapped(pts, target, eps)
        at = np.hypot(pts[:, 0] - target[0], pts[:, 1] - target[1]) <= eps
        clean = bool((on | at).all())
        D = np.broadcast_to(target, pts.shape).copy()
        if not clean:
            stay = on | at
            D[stay] = pts[stay]
        return f"{'clean' if clean else 'dirty'}-{shape}", D


class GatherLinePath(GlobalPath):
    """Pactole's ``gatherR_pgm`` on a line (see :mod:`gatherlab.algorithms.gather_line`):
    a unique tower, else three points' middle one, else the two extremal points
    stay and the others go to their midpoint (an occupied point within eps of it
    is that point). A configuration off one line is refused as the rules refuse
    it."""

    requires = "strong"

    def __init__(self, name: str, analyse: Callable, on_one_line: Callable):
        self.name, self.analyse, self.on_one_line = name, analyse, on_one_line

    def _check(self, points, k) -> None:
        if not self.on_one_line(points, k):
            raise GatherlabError(f"{self.name} is an algorithm of robots on a line: this view's points are not "
                                 f"on one line")

    def plan_exact(self, points, counts, k):
        k = k.scaled(points)
        self._check(points, k)
        case, tower, order = self.analyse(points, counts)
        m = len(points)
        if case == "majority":
            return case, [tower] * m, ["at-tower" if i == tower else "to-tower" for i in range(m)]
        if case == "three":
            mid = order[1]
            return case, [mid] * m, ["at-middle" if i == mid else "to-middle" for i in range(m)]
        lo, hi = order[0], order[-1]
        centre = k.midpoint(points[lo], points[hi])
        at = next((i for i, p in enumerate(points) if k.same(p, centre)), None)
        dests: list = []
        actions = []
        for i in range(m):
            if i in (lo, hi):
                dests.append(i)
                actions.append("stay-extremal")
            elif at is not None:
                dests.append(at)
                actions.append("at-centre" if i == at else "to-centre")
            else:
                dests.append(centre)
                actions.append("to-centre")
        return case, dests, actions

    def plan_float(self, pts, cnt, P, eps, rel_tol):
        k = FloatKernel(rel_tol, eps)
        tuples = [(float(x), float(y)) for x, y in pts]
        self._check(tuples, k)
        case, dests, _ = self.plan_exact(tuples, [int(c) for c in cnt], k)
        D = np.array([pts[d] if isinstance(d, int) else d for d in dests], dtype=np.float64)
        return case, D
