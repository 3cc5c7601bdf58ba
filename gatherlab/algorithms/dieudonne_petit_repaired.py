"""A repaired Algorithm 1: ``dieudonne-petit-repaired``, a separately named
algorithm (the paper's own is ``dieudonne-petit``, unchanged).

The finding it answers (``docs/findings.md``): with three occupied points on the
SEC forming a right isosceles triangle and nobody inside, Algorithm 1 sends every
robot to the SEC's centre ``c``, the midpoint of the hypotenuse. When the robots
of one end of the hypotenuse move alone, the three points form again a right
isosceles triangle, √2 smaller, with nobody inside: a round-robin scheduler
repeats this forever, with rigid moves. The convergence argument of the case
``Inside = ∅`` (Lemma der) needs a robot that reaches ``c`` to end up inside the
next SEC; it does not when ``c`` lies on a side of the triangle of the SEC's
points, i.e. when that triangle has a right angle.

The change, and nothing else: in the case ``Inside = ∅`` (``|MaxP| >= 3``), when
exactly three points are occupied and they form a right triangle (its hypotenuse
a diameter of the SEC), every robot does ``move_to(v)``, ``v`` the vertex of the
right angle, instead of ``move_to(c)``; the robots at ``v`` stay (case
``sec-no-inside-right``, actions ``move-to-right-angle`` and ``at-right-angle``).

Why this removes the loop and keeps the other lemmas' ground: with three
occupied points and ``|MaxP| >= 3`` the three points hold the same number m of
robots. A robot that reaches ``v`` makes ``v`` the unique point of maximal
multiplicity, and the unchanged rules of ``|MaxP| = 1`` (Lemma cas1) apply. A
robot stopped short by a non-rigid move lies strictly inside the old SEC, on a
leg, at least σ nearer ``v``:

* for n = 3 the three points then form a right triangle again, with the same
  right-angle vertex ``v``, so every robot keeps going to ``v`` and one reaches
  it after finitely many of its moves;
* for m >= 2 robots a vertex, a robot of the end ``a`` stopped at ``w`` (none
  reaching ``v``) leaves ``v`` and ``b`` with m robots, ``a`` with m - 1: the
  paper's ``|MaxP| = 2`` rules take over (Lemma cas2). There ``v`` is the closer
  maximal point for ``w`` (a leg is shorter than the hypotenuse), the robots at
  ``a`` are blocked by ``w``, and ``w`` walks to ``v``, at least σ a move, until
  ``v`` is the unique maximal point.

Every other case is the paper's rule, so the lemmas about them are the paper's.
What the change does not cover: the cause diagnosed above (``c`` on a side of
the polygon of the SEC's points) also arises with four or more points on the
SEC, two of them antipodal and the others in one open half-circle; there the
paper's rule is kept. The three-point loop need not carry over to them (in the
example tried, moving one end's robots to ``c`` leaves a robot inside the new
SEC, off its centre), and the hunt found no loop there, but nothing here proves
there is none. This is
an argument, not a proof: what the hunt finds on it is in ``docs/findings.md``.
"""
from __future__ import annotations

import math

import numpy as np

from . import dieudonne_petit_batch as dp_batch
from .base import Decision, register
from .dieudonne_petit import CASES as DP_CASES
from .dieudonne_petit import DieudonnePetit, analyse
from .dieudonne_petit_fast import DieudonnePetitPath, analyse_float

CASES = DP_CASES + ("sec-no-inside-right",)


def right_angle_vertex(points, boundary, circle, k) -> int | None:
    """The index of the right-angle vertex when exactly three points are occupied,
    all on the SEC, and two of them are diametrically opposite (the SEC's centre
    is their midpoint); None otherwise."""
    if len(points) != 3 or len(boundary) != 3:
        return None
    c = circle.centre
    for v in range(3):
        a, b = (i for i in range(3) if i != v)
        if k.same(k.midpoint(points[a], points[b]), c):
            return v
    return None


class RepairedPath(DieudonnePetitPath):
    """Algorithm 1's vectorized path with the repaired case."""

    def float_decide(self, P, t, active, frames, rel_tol):
        if (P == P[0]).all():
            return None, "maxp1", False, 0.0
        a = analyse_float(P, rel_tol)
        v = self._float_right(a)
        if v is None:
            dest, tie = self._destinations(P, t, active, a, frames)
            return dest, a["case"], tie, a["eps"]
        dest = np.broadcast_to(a["pts"][v], (len(active), 2)).copy()
        return dest, "sec-no-inside-right", False, a["eps"]

    def float_case(self, P, rel_tol):
        if (P == P[0]).all():
            return "maxp1"
        a = analyse_float(P, rel_tol)
        return a["case"] if self._float_right(a) is None else "sec-no-inside-right"

    @staticmethod
    def _float_right(a) -> int | None:
        if a["case"] != "sec-no-inside" or len(a["pts"]) != 3:
            return None
        pts, c, eps = a["pts"], a["c"], a["eps"]
        for v in range(3):
            i, j = (u for u in range(3) if u != v)
            m = (pts[i] + pts[j]) / 2
            if math.hypot(m[0] - c[0], m[1] - c[1]) <= eps:
                return v
        return None

    def exact_decide(self, config, t: int, active, frames, kernel):
        pts = config.points
        case, maxp, circle, boundary, inside = self.analyse(pts, [config.counts[p] for p in pts], kernel)
        v = right_angle_vertex(pts, boundary, circle, kernel) if case == "sec-no-inside" else None
        if v is None:
            return super().exact_decide(config, t, active, frames, kernel)
        out = []
        for r in active:
            q = config.positions[r]
            action = "at-right-angle" if q == pts[v] else "move-to-right-angle"
            out.append((int(r), Decision(pts[v], "sec-no-inside-right", action), pts[v]))
        return out


class RepairedBatch:
    """Algorithm 1's batched path (:mod:`~gatherlab.algorithms.dieudonne_petit_batch`)
    with the repaired case: a run in ``sec-no-inside`` with exactly three occupied
    points, two of them diametrically opposite (their midpoint within eps of the
    SEC's centre), sends every robot to the right-angle vertex. Unsure as
    Algorithm 1's, and when a midpoint's distance to the centre is between eps/16
    and 16·eps."""

    CASES = dp_batch.CASES + ("sec-no-inside-right",)  # (the batched path's codes, in its order)

    @staticmethod
    def decide(P: np.ndarray, rel_tol: float):
        dest, case, unsure, eps = dp_batch.decide(P, rel_tol)
        runs = np.flatnonzero(case == dp_batch.NO_INSIDE)
        if not len(runs):
            return dest, case, unsure, eps
        occ = dp_batch.configuration(P[runs], rel_tol, counts=False)
        three = occ.m == 3
        runs, first, ext = runs[three], occ.first[three], occ.ext[three]
        if not len(runs):
            return dest, case, unsure, eps
        Pl, el = P[runs], eps[runs]
        idx = np.argsort(~first, axis=1, kind="stable")[:, :3]
        V = np.take_along_axis(Pl, idx[..., None], axis=1)  # the three points, in robot order
        c, _, uns = dp_batch.sec(Pl, el, ext)
        vert = np.full(len(runs), -1)
        for v in (2, 1, 0):  # the first vertex (in the points' order) whose opposite side's midpoint is c
            a, b = (u for u in range(3) if u != v)
            gap = np.hypot(*((V[:, a] + V[:, b]) / 2 - c).T)
            vert = np.where(gap <= el, v, vert)
            uns |= (gap > el / dp_batch.BAND) & (gap < el * dp_batch.BAND)
        right = vert >= 0
        rows = np.arange(len(runs))
        target = V[rows, np.maximum(vert, 0)]
        dest[runs[right]] = target[right][:, None, :]
        case[runs[right]] = len(dp_batch.CASES)
        unsure[runs] |= uns
        return dest, case, unsure, eps


@register("dieudonne-petit-repaired")
class DieudonnePetitRepaired(DieudonnePetit):
    """Algorithm 1 with one case changed (see the module docstring): three points
    on the SEC forming a right triangle, nobody inside: every robot goes to the
    right-angle vertex, not to the SEC's centre."""

    summary = ("Dieudonné & Petit's Algorithm 1, repaired: a right triangle on the SEC gathers at its "
               "right angle (not the paper's)")
    source = "this project (a separately named repair of Algorithm 1)"
    proved = "nothing proven"
    cases = CASES
    vectorized = RepairedPath(analyse)
    batched = RepairedBatch()

    def compute(self, view, kernel) -> Decision:
        k = kernel.scaled(view.points)
        case, maxp, circle, boundary, inside = analyse(view.points, view.counts, k)
        if case == "sec-no-inside":
            v = right_angle_vertex(view.points, boundary, circle, k)
            if v is not None:
                if view.me == v:
                    return Decision(v, "sec-no-inside-right", "at-right-angle")
                return Decision(v, "sec-no-inside-right", "move-to-right-angle")
        return super().compute(view, kernel)

