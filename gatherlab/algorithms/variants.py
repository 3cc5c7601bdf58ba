"""Deliberately broken variants of Algorithm 1, each named for what it breaks.

They exist to show that gatherlab's verifier finds what it must: each one changes
one rule of the paper, and ``gatherlab hunt`` is expected to find the claim that
the change breaks (the quality tests assert it). None of them is the paper's
algorithm; ``dieudonne-petit`` is.
"""
from __future__ import annotations

from .base import Decision, register
from .dieudonne_petit import DieudonnePetit, analyse, choose_closest_position, move_to_carefully


class _Variant(DieudonnePetit):
    breaks = ""

    def __init_subclass__(cls, **kw):
        super().__init_subclass__(**kw)
        cls.summary = f"BROKEN variant (verifier test): {cls.__doc__.strip().splitlines()[0]}"


@register("dp-careless-maxp1")
class CarelessMaxP1(_Variant):
    """|MaxP| = 1: moves to p_max without care (straight through other robots)."""

    breaks = "cas1"

    def compute(self, view, kernel):
        d = super().compute(view, kernel)
        if d.case == "maxp1" and d.action == "blocked":
            k = kernel.scaled(view.points)
            target = analyse(view.points, view.counts, k)[1][0]
            return Decision(target, d.case, "move-carelessly")
        return d


@register("dp-careless-maxp2")
class CarelessMaxP2(_Variant):
    """|MaxP| = 2: moves to the closest maximal point without care."""

    breaks = "cas2"

    def compute(self, view, kernel):
        d = super().compute(view, kernel)
        if d.case == "maxp2" and d.action == "blocked":
            k = kernel.scaled(view.points)
            maxp = analyse(view.points, view.counts, k)[1]
            target, tie = choose_closest_position(view, maxp[0], maxp[1], k)
            return Decision(target, d.case, "move-carelessly", tie)
        return d


@register("dp-ignore-closest")
class IgnoreClosest(_Variant):
    """|MaxP| = 2: always heads (carefully) for the first maximal point of its own frame."""

    breaks = "cas2"
    frame_invariant = False

    def compute(self, view, kernel):
        d = super().compute(view, kernel)
        if d.case == "maxp2" and d.action != "at-pmax":
            k = kernel.scaled(view.points)
            first = analyse(view.points, view.counts, k)[1][0]
            return move_to_carefully(view, first, k, d.case)
        return d


@register("dp-restless")
class Restless(_Variant):
    """Gathered robots step away (one local unit along their own x axis)."""

    breaks = "closure"
    frame_invariant = False

    def compute(self, view, kernel):
        if len(view.points) == 1:
            return Decision((kernel.num(1), kernel.num(0)), "maxp1", "leave")
        return super().compute(view, kernel)


@register("dp-all-boundary")
class AllBoundary(_Variant):
    """Inside all at c: every robot on the SEC moves to c, not only those of MaxP."""

    breaks = "truc"

    def compute(self, view, kernel):
        d = super().compute(view, kernel)
        if d.case == "sec-inside-at-centre" and d.action == "stay":
            k = kernel.scaled(view.points)
            _, _, circle, boundary, _ = analyse(view.points, view.counts, k)
            if view.me in boundary:
                return Decision(circle.centre, d.case, "move-to-centre")
        return d


@register("dp-halfway")
class Halfway(_Variant):
    """|MaxP| = 1: moves (carefully) only halfway to p_max, so it never arrives."""

    breaks = "cas1-convergence"

    def compute(self, view, kernel):
        d = super().compute(view, kernel)
        if d.case == "maxp1" and d.action == "move-carefully":
            p, q = view.points[d.target], view.position
            half = kernel.num(1) / 2
            return Decision(((p[0] + q[0]) * half, (p[1] + q[1]) * half), d.case, "move-halfway")
        return d
