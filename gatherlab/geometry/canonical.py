"""An exact canonical form of a configuration up to similarity.

Two configurations of rational points (with multiplicities) have the same
canonical form exactly when a similarity of the plane — translation, rotation,
reflection, scaling — maps one onto the other, robots relabelled. The systematic
search expands each shape once and recognises a lasso the moment a shape recurs.

The construction: the centroid ``c`` of the robots (multiplicities counted) is
mapped by every similarity onto the centroid of the image, and the set of occupied
points farthest from it onto the same set of the image. For every such point
``p`` and for both orientations, the similarity sending ``c`` to 0 and ``p`` to 1
(complex division, exact over the rationals) normalises the configuration; the
canonical form is the smallest of these normalised multisets, written over their
least common denominator ``F`` as ``(F, ((a, b, multiplicity), ...))`` for the
points ``(a/F, b/F)``, sorted. The arithmetic is on integers (every point times
``n`` and the common denominator of its coordinates). It is invariant because a similarity permutes the
candidates, and complete because each candidate's normalisation is similar to
the configuration.

>>> from fractions import Fraction as F
>>> a = canonical_form([(F(0), F(0)), (F(2), F(0)), (F(0), F(2))])
>>> b = canonical_form([(F(5), F(5)), (F(5), F(3)), (F(3), F(3))])  # turned, moved
>>> a == b
True
"""
from __future__ import annotations

import math
from fractions import Fraction

from .similarity import apply, cdiv, compose, inverse

GATHERED = "gathered"
#: the groups a form is taken up to: every similarity; the proper ones (no
#: reflection: robots of one chirality); translations and positive scalings (one
#: common frame, a global compass)
GROUPS = ("similarity", "proper", "homothety")


def canonical_form(positions, labels=None, group: str = "similarity") -> tuple:
    """The canonical form of ``positions`` (a sequence of exact ``(x, y)``) up to
    the similarities of ``group``."""
    return canonical(positions, labels, group)[0]


def state_key(positions, labels, isometry: bool = False, group: str = "similarity") -> tuple:
    """The key of a search state: the canonical form of the robots labelled with
    ``labels`` (the scheduler's state: idle counters or turns), up to the
    similarities of ``group``, or up to those that keep distances too (the form
    and the squared distance of its unit point, which fixes the scale) when
    ``isometry``."""
    form, _, unit2 = _canonical(positions, labels, similarity=False, group=group)
    return (form, unit2) if isometry else form


def canonical(positions, labels=None, group: str = "similarity") -> tuple[tuple, tuple | None]:
    """``(form, similarity)``: the form, and a similarity ``(z, reflect, w)`` (as in
    :mod:`gatherlab.geometry.similarity`) mapping the configuration onto it; a
    gathered configuration has the form ``("gathered", n)`` and no similarity.

    With ``labels`` (one hashable, orderable value per robot) the form is that of
    the labelled configuration: each point carries the sorted labels of its
    robots instead of their count, and only similarities that keep every robot's
    label map two configurations onto one form. ``group`` (:data:`GROUPS`): the
    similarities the form is taken up to, and the one returned is of."""
    form, sim, _ = _canonical(positions, labels, group=group)
    return form, sim


def _canonical(positions, labels, similarity: bool = True, group: str = "similarity"):
    """(form, similarity or None when not asked for, squared unit distance)."""
    if group not in GROUPS:
        raise ValueError(f"group is one of {GROUPS}, got {group!r}")
    marks: dict = {}
    for i, (x, y) in enumerate(positions):
        if type(x) is not Fraction:
            x = Fraction(x)
        if type(y) is not Fraction:
            y = Fraction(y)
        marks.setdefault((x, y), []).append(1 if labels is None else labels[i])
    n = len(positions)
    if len(marks) == 1:
        return (GATHERED, n), None, Fraction(0)
    mark = {p: (len(v) if labels is None else tuple(sorted(v))) for p, v in marks.items()}
    # integers: every point times n D (D the common denominator), the centroid
    # times n D is then the sum of the robots' integer points
    den = 1
    for x, y in marks:
        den = math.lcm(den, x.denominator, y.denominator)
    scale = n * den
    pts = [((x * scale).numerator, (y * scale).numerator, len(v), mark[(x, y)]) for (x, y), v in marks.items()]
    cx = sum(px * k for px, _, k, _ in pts) // n
    cy = sum(py * k for _, py, k, _ in pts) // n
    vec = [(px - cx, py - cy, m) for px, py, _, m in pts]
    if group == "homothety":  # the centroid to 0, the points over their gcd: no turn, no mirror
        g = 0
        for vx, vy, _ in vec:
            g = math.gcd(g, vx, vy)
        form_h = ("homothety", tuple(sorted((vx // g, vy // g, m) for vx, vy, m in vec)))
        if not similarity:
            return form_h, None, Fraction(g * g, scale * scale)
        k = Fraction(scale, g)
        c0 = (Fraction(cx, scale), Fraction(cy, scale))
        return form_h, ((k, Fraction(0)), False, (-k * c0[0], -k * c0[1])), Fraction(g * g, scale * scale)
    far = max(vx * vx + vy * vy for vx, vy, _ in vec)
    best: tuple | None = None
    choice = None
    for reflect in ((False,) if group == "proper" else (False, True)):
        for ux, uy, _ in vec:
            if ux * ux + uy * uy != far:
                continue
            if reflect:
                uy = -uy
            # f(v) / f(u) = f(v) conj(f(u)) / far: the numerators, over one denominator
            form = sorted((vx * ux + (-vy if reflect else vy) * uy,
                           (-vy if reflect else vy) * ux - vx * uy, m) for vx, vy, m in vec)
            if best is None or form < best:
                best, choice = form, (reflect, ux, uy)
    assert best is not None and choice is not None
    g = far
    for a, b, _ in best:
        g = math.gcd(g, a, b)
    form_t = (far // g, tuple((a // g, b // g, m) for a, b, m in best))
    if not similarity:
        return form_t, None, Fraction(far, scale * scale)
    reflect, ux, uy = choice
    # the similarity x -> (f(x) - f(c)) / f(u), in the configuration's own numbers
    c = (Fraction(cx, scale), Fraction(-cy if reflect else cy, scale))
    unit = (Fraction(ux, scale), Fraction(uy, scale))
    z = cdiv((Fraction(1), Fraction(0)), unit)
    sim = (z, reflect, (-(z[0] * c[0] - z[1] * c[1]), -(z[0] * c[1] + z[1] * c[0])))
    return form_t, sim, Fraction(far, scale * scale)


def labelled_similarity(a_positions, a_labels, b_positions, b_labels, group: str = "similarity"):
    """``(similarity, permutation)`` mapping robot i of ``a`` onto robot
    ``permutation[i]`` of ``b`` with the same label, the similarity of ``group``,
    or None when the labelled configurations are not so similar (or are gathered)."""
    fa, sa = canonical(a_positions, a_labels, group)
    fb, sb = canonical(b_positions, b_labels, group)
    if fa != fb or sa is None or sb is None:
        return None
    sim = compose(inverse(sb), sa)
    free: dict = {}
    for j, (q, lab) in enumerate(zip(b_positions, b_labels)):
        free.setdefault((q, lab), []).append(j)
    perm = []
    for p, lab in zip(a_positions, a_labels):
        spot = free.get((apply(sim, p), lab))
        if not spot:
            return None
        perm.append(spot.pop(0))
    return sim, perm
