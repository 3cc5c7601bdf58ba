"""Exact similarity between two configurations, with the relabelling of robots.

A similarity of the plane is ``x -> z * f(x) + w`` with complex ``z != 0``, ``w``
and ``f`` the identity or the reflection ``(x, y) -> (x, -y)``. Between rational
configurations it is rational: ``z`` is the quotient of two rational vectors.
Complex numbers are pairs of :class:`~fractions.Fraction`.
"""
from __future__ import annotations

from fractions import Fraction


def cmul(a, b):
    return (a[0] * b[0] - a[1] * b[1], a[0] * b[1] + a[1] * b[0])


def cdiv(a, b):
    d = b[0] * b[0] + b[1] * b[1]
    return ((a[0] * b[0] + a[1] * b[1]) / d, (a[1] * b[0] - a[0] * b[1]) / d)


def csub(a, b):
    return (a[0] - b[0], a[1] - b[1])


def cadd(a, b):
    return (a[0] + b[0], a[1] + b[1])


def conj(a):
    return (a[0], -a[1])


def compose(s2, s1):
    """The similarity ``x -> s2(s1(x))``."""
    z1, r1, w1 = s1
    z2, r2, w2 = s2
    return (cmul(z2, conj(z1) if r2 else z1), r1 != r2, cadd(cmul(z2, conj(w1) if r2 else w1), w2))


def inverse(sim):
    """The similarity undoing ``sim``."""
    z, r, w = sim
    one = (Fraction(1), Fraction(0))
    zi = cdiv(one, z)
    wz = cmul(w, zi)
    if r:
        return (conj(zi), True, (-wz[0], wz[1]))
    return (zi, False, (-wz[0], -wz[1]))


def apply(sim, p):
    """The image of point p under ``sim = (z, reflect, w)``."""
    z, reflect, w = sim
    q = (p[0], -p[1]) if reflect else p
    return cadd(cmul(z, q), w)


def find_similarity(a_positions, b_positions):
    """A similarity S and a permutation ``perm`` with ``S(a[i]) == b[perm[i]]`` for
    every robot i, or None. Gathered configurations are not considered."""
    a_counts, b_counts = _counts(a_positions), _counts(b_positions)
    if len(a_counts) < 2 or sorted(a_counts.values()) != sorted(b_counts.values()):
        return None
    # anchor on the points of the rarest multiplicity to keep the candidates few
    by_mult: dict[int, list] = {}
    for p, k in a_counts.items():
        by_mult.setdefault(k, []).append(p)
    order = sorted(a_counts, key=lambda p: (len(by_mult[a_counts[p]]), a_counts[p]))
    a0, a1 = order[0], order[1]
    cand0 = [q for q, k in b_counts.items() if k == a_counts[a0]]
    cand1 = [q for q, k in b_counts.items() if k == a_counts[a1]]
    for reflect in (False, True):
        f0 = (a0[0], -a0[1]) if reflect else a0
        f1 = (a1[0], -a1[1]) if reflect else a1
        for b0 in cand0:
            for b1 in cand1:
                if b1 == b0:
                    continue
                z = cdiv(csub(b1, b0), csub(f1, f0))
                w = csub(b0, cmul(z, f0))
                sim = (z, reflect, w)
                if all(b_counts.get(apply(sim, p)) == k for p, k in a_counts.items()):
                    return sim, _permutation(a_positions, b_positions, sim)
    return None


def _counts(positions):
    out: dict = {}
    for p in positions:
        out[p] = out.get(p, 0) + 1
    return out


def _permutation(a_positions, b_positions, sim):
    free: dict = {}
    for j, q in enumerate(b_positions):
        free.setdefault(q, []).append(j)
    return [free[apply(sim, p)].pop(0) for p in a_positions]


def scale2(sim) -> Fraction:
    z = sim[0]
    return z[0] * z[0] + z[1] * z[1]
