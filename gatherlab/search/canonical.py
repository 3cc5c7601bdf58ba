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
canonical form is the smallest of these normalised multisets, a sorted tuple of
``(x, y, multiplicity)``. It is invariant because a similarity permutes the
candidates, and complete because each candidate's normalisation is similar to
the configuration.

>>> from fractions import Fraction as F
>>> a = canonical_form([(F(0), F(0)), (F(2), F(0)), (F(0), F(2))])
>>> b = canonical_form([(F(5), F(5)), (F(5), F(3)), (F(3), F(3))])  # turned, moved
>>> a == b
True
"""
from __future__ import annotations

from collections import Counter
from fractions import Fraction

from .similarity import cdiv, csub

GATHERED = "gathered"


def canonical_form(positions) -> tuple:
    """The canonical form of ``positions`` (a sequence of exact ``(x, y)``)."""
    return canonical(positions)[0]


def canonical(positions) -> tuple[tuple, tuple | None]:
    """``(form, similarity)``: the form, and a similarity ``(z, reflect, w)`` (as in
    :mod:`gatherlab.search.similarity`) mapping the configuration onto it; a
    gathered configuration has the form ``("gathered", n)`` and no similarity."""
    counts = Counter((Fraction(x), Fraction(y)) for x, y in positions)
    n = sum(counts.values())
    if len(counts) == 1:
        return (GATHERED, n), None
    cx = sum(p[0] * k for p, k in counts.items()) / n
    cy = sum(p[1] * k for p, k in counts.items()) / n
    far = max((p[0] - cx) ** 2 + (p[1] - cy) ** 2 for p in counts)
    candidates = [p for p in counts if (p[0] - cx) ** 2 + (p[1] - cy) ** 2 == far]
    best: tuple | None = None
    best_sim = None
    for reflect in (False, True):
        c = (cx, -cy) if reflect else (cx, cy)
        for p in candidates:
            q = (p[0], -p[1]) if reflect else p
            unit = csub(q, c)  # x -> (f(x) - f(c)) / (f(p) - f(c))
            form = tuple(sorted(
                (*cdiv(csub((x, -y) if reflect else (x, y), c), unit), k) for (x, y), k in counts.items()))
            if best is None or form < best:
                z = cdiv((Fraction(1), Fraction(0)), unit)
                best, best_sim = form, (z, reflect, (-(z[0] * c[0] - z[1] * c[1]), -(z[0] * c[1] + z[1] * c[0])))
    assert best is not None
    return best, best_sim
