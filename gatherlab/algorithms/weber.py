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
        c = pts[target] if isinstance(target, int) else self.snapped(pts, np.array(target, dtype=np.float64), eps)
        return case, np.broadcast_to(c, pts.shape)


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

    def compute(self, view, kernel) -> Decision:
        k = kernel.scaled(view.points)
        case, target, _ = weber_target(view.points, view.counts, k)
        if isinstance(target, int):
            return Decision(target, case, "stay" if target == view.me else "to-weber-point")
        return Decision(target, case, "to-weber-point")
