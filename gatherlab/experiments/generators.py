"""Initial configurations. Every generator returns exact rationals, so the same
start runs in both arithmetics (floats of these values are exact or within one
rounding).

Coordinates of random generators lie on the grid of step 1/1024 inside the unit
disk, unless said otherwise.
"""
from __future__ import annotations

import math
from fractions import Fraction

import numpy as np

from ..errors import GatherlabError, suggest

_STEP = 1024
DISK_STEP = _STEP  # the disk generator's grid: coordinates k / DISK_STEP

GENERATORS = {
    "disk": "uniform in the unit disk (grid 1/1024)",
    "clusters": "groups of co-located robots at random points, multiplicities random or --multiplicities",
    "collinear": "random points on a random line, some co-located",
    "polygon": "on the unit circle near the regular n-gon's angles, exactly co-circular",
    "bivalent": "two points with n/2 robots each (odd n: (n+1)/2 and (n-1)/2)",
    "gathered": "every robot on one point",
    "grid": "random integer points of a small grid (co-locations likely), exact",
}


def disk_grid(rng, n: int) -> np.ndarray:
    """n integer points (numerators over 1024) uniform in the disk of radius 1024:
    vectorized rejection sampling."""
    out = np.empty((0, 2), dtype=np.int64)
    while len(out) < n:
        k = int((n - len(out)) * 1.3) + 16
        c = rng.integers(-_STEP, _STEP + 1, size=(k, 2))
        out = np.vstack([out, c[(c * c).sum(axis=1) <= _STEP * _STEP]])
    return out[:n]


def generate_array(name: str, n: int, rng) -> np.ndarray | None:
    """The start as a float array (n, 2) without building n rationals, for the
    generators that have a vectorized form (else None); the same points as
    :func:`generate` with the same rng state."""
    if name == "disk" and isinstance(n, int) and n >= 1:
        return disk_grid(rng, n) / _STEP
    if name == "collinear" and isinstance(n, int) and n >= 1:
        # generate()'s draws (one call of n integers draws what n calls of one do), and each
        # coordinate's float as the division of its integer numerator by its integer denominator,
        # both below 2^53: the nearest float of the rational, as converting the rational gives it
        a, b = _disk_ints(rng), _disk_ints(rng)
        while a == b:
            b = _disk_ints(rng)
        slots = int(rng.integers(max(2, n // 2 + 1), n + 2))
        j = rng.integers(0, slots + 1, size=n)
        ends = np.array([a, b], dtype=np.int64)
        return ((slots - j)[:, None] * ends[0] + j[:, None] * ends[1]) / (_STEP * slots)
    return None


def _disk_ints(rng) -> tuple[int, int]:
    """:func:`_disk_point`'s numerators over 1024 (the same draws)."""
    while True:
        x, y = (int(v) for v in rng.integers(-_STEP, _STEP + 1, size=2))
        if x * x + y * y <= _STEP * _STEP:
            return x, y


def _disk_point(rng) -> tuple[Fraction, Fraction]:
    x, y = _disk_ints(rng)
    return Fraction(x, _STEP), Fraction(y, _STEP)


def rational_on_circle(theta: float) -> tuple[Fraction, Fraction]:
    """A rational point exactly on the unit circle, within about 1e-6 rad of theta
    (the tangent half-angle substitution)."""
    half = (theta / 2) % math.pi
    if abs(half - math.pi / 2) < 1e-9:
        return Fraction(-1), Fraction(0)
    t = Fraction(math.tan(half)).limit_denominator(2000)
    d = 1 + t * t
    return (1 - t * t) / d, 2 * t / d


def random_partition(n: int, rng) -> list[int]:
    """A random composition of n into 2..ceil(n/2) parts (one part when n = 1),
    so that co-located groups are the rule, not the exception."""
    if n == 1:
        return [1]
    k = int(rng.integers(2, max(2, -(-n // 2)) + 1))
    cuts = sorted(int(c) for c in rng.choice(range(1, n), size=k - 1, replace=False)) if k > 1 else []
    bounds = [0, *cuts, n]
    return [b - a for a, b in zip(bounds, bounds[1:])]


def generate(name: str, n: int, rng, *, multiplicities=None) -> list[tuple[Fraction, Fraction]]:
    """The start configuration of ``n`` robots by generator ``name``."""
    if not isinstance(n, int) or isinstance(n, bool) or n < 1:
        raise GatherlabError(f"--n must be a whole number >= 1, got {n!r}")
    if multiplicities is not None and name != "clusters":
        raise GatherlabError("--multiplicities goes with --init clusters")
    if name == "disk":
        return [(Fraction(int(x), _STEP), Fraction(int(y), _STEP)) for x, y in disk_grid(rng, n)]
    if name == "clusters":
        if multiplicities is None:
            sizes = random_partition(n, rng)
        else:
            sizes = list(multiplicities)
            if any((not isinstance(m, int)) or m < 1 for m in sizes):
                raise GatherlabError(f"--multiplicities must be whole numbers >= 1, got {multiplicities!r}")
            if sum(sizes) != n:
                raise GatherlabError(f"--multiplicities add up to {sum(sizes)}, but n = {n}")
        centres: list = []
        while len(centres) < len(sizes):
            p = _disk_point(rng)
            if p not in centres:
                centres.append(p)
        pts = [c for c, m in zip(centres, sizes) for _ in range(m)]
        order = rng.permutation(n)
        return [pts[i] for i in order]
    if name == "collinear":
        a, b = _disk_point(rng), _disk_point(rng)
        while a == b:
            b = _disk_point(rng)
        slots = int(rng.integers(max(2, n // 2 + 1), n + 2))
        ts = [Fraction(int(rng.integers(0, slots + 1)), slots) for _ in range(n)]
        return [(a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])) for t in ts]
    if name == "polygon":
        phase = float(rng.random()) * 2 * math.pi
        return [rational_on_circle(phase + 2 * math.pi * i / n) for i in range(n)]
    if name == "bivalent":
        if n < 2:
            raise GatherlabError("--init bivalent needs n >= 2")
        a, b = _disk_point(rng), _disk_point(rng)
        while a == b:
            b = _disk_point(rng)
        return [a] * ((n + 1) // 2) + [b] * (n // 2)
    if name == "gathered":
        return [_disk_point(rng)] * n
    if name == "grid":
        side = max(2, math.isqrt(n) + 1)
        return [(Fraction(int(rng.integers(0, side + 1))), Fraction(int(rng.integers(0, side + 1))))
                for _ in range(n)]
    raise GatherlabError(f"unknown initial configuration {suggest(str(name), GENERATORS)}")
