"""Simple baselines to compare with: not self-stabilizing gathering algorithms."""
from __future__ import annotations

from ..geometry.sec import smallest_enclosing_circle
from .base import Decision, register
from .global_paths import CentreOfGravityPath, SecCentrePath


@register("sec-centre")
class SecCentre:
    """Every robot moves to the centre of the smallest enclosing circle.

    Gathers under fsync with rigid moves; under other schedulers the SEC changes
    and robots can chase it for a long time. Needs no multiplicity detection.
    """

    requires = "none"
    summary = "every robot moves to the SEC centre (baseline; no multiplicity needed)"
    cases = ("sec-centre",)
    frame_invariant = True
    vectorized = SecCentrePath()

    def compute(self, view, kernel) -> Decision:
        kernel = kernel.scaled(view.points)
        if len(view.points) == 1:
            return Decision(view.me, "sec-centre", "at-centre")
        c = smallest_enclosing_circle(view.points, kernel).centre
        return Decision(c, "sec-centre", "move-to-centre")


@register("centroid")
class Centroid:
    """Every robot moves to the centre of gravity of all robots (with multiplicity).

    The classic convergence algorithm: robots approach each other but need not
    meet at one point in finite time.
    """

    requires = "strong"
    summary = "every robot moves to the centre of gravity (baseline: converges, need not gather)"
    cases = ("centroid",)
    frame_invariant = True
    vectorized = CentreOfGravityPath(True, "centroid", action="move-to-centroid")

    def compute(self, view, kernel) -> Decision:
        total = sum(view.counts)
        sx = sum(k * p[0] for p, k in zip(view.points, view.counts))
        sy = sum(k * p[1] for p, k in zip(view.points, view.counts))
        if len(view.points) == 1:
            return Decision(view.me, "centroid", "at-centre")
        return Decision((sx / total, sy / total), "centroid", "move-to-centroid")
