"""Where a moving robot stops (SPEC §4): rigid, or non-rigid with a σ floor.

A robot at ``q`` with destination ``d`` stops at ``q + λ (d - q)`` for a ``λ`` in
``(0, 1]`` chosen by the policy. Non-rigid policies respect each robot's floor
``σ_r > 0``: if ``|d - q| <= σ_r`` the robot reaches ``d`` (``λ = 1``); otherwise
it travels at least ``σ_r`` (``λ² |d - q|² >= σ_r²``).

In exact mode ``λ`` is rational. "Stop at exactly σ" is exact when
``σ / |d - q|`` is rational; otherwise it is the smallest multiple of ``2^-20``
with ``λ |d - q| >= σ``: at most ``2^-20`` of the segment beyond σ, never short. The random policy draws ``u`` on the grid
``k / 2^16`` and stops at ``λ = λ_σ + u (1 - λ_σ)``, the same ``u`` in both
arithmetics.
"""
from __future__ import annotations

import math
from fractions import Fraction

from ..errors import GatherlabError, suggest

MOVEMENTS = {
    "rigid": "every robot reaches its destination",
    "sigma": "non-rigid: a robot farther than σ from its destination stops after exactly σ",
    "random": "non-rigid: stops uniformly between σ and the destination",
}
_GRID = 1 << 20
_U_GRID = 1 << 16


def sigma_lambda(d2, sigma, kernel):
    """The smallest allowed λ for squared distance ``d2`` and floor ``sigma``."""
    if kernel.compare_sq(d2, sigma * sigma) <= 0:
        return kernel.num(1)
    if not kernel.exact:
        return sigma / math.sqrt(d2)
    ratio = sigma * sigma / d2
    a, b = math.isqrt(ratio.numerator), math.isqrt(ratio.denominator)
    if a * a == ratio.numerator and b * b == ratio.denominator:
        return Fraction(a, b)  # σ / |d - q| is rational: stop at exactly σ
    # smallest k / GRID with (k/GRID)^2 d2 >= sigma^2, i.e. k >= GRID sigma / |d|
    target = ratio * _GRID * _GRID
    k = math.isqrt(target.numerator // target.denominator)
    while Fraction(k * k) < target:
        k += 1
    return min(Fraction(k, _GRID), Fraction(1))


class Movement:
    def __init__(self, name: str, sigma, n: int, kernel, rng):
        if name not in MOVEMENTS:
            raise GatherlabError(f"unknown movement {suggest(str(name), MOVEMENTS)}")
        self.name = name
        self.kernel = kernel
        self.key = int(rng.integers(0, 2**63)) if rng is not None else 0
        self.deterministic = name != "random"
        self.sigma = [kernel.num(s) for s in expand_sigma(sigma, n)]

    def u(self, t: int, robots):
        """The random policy's draw k / 2^16 of ``robots`` at instant t (as ints k)."""
        from ..engine.streams import uniform_int

        return uniform_int(self.key, t, robots, 7, 0, _U_GRID)

    def stop(self, robot: int, q, d, t: int = 0):
        """λ for robot ``robot`` moving from q towards d at instant t."""
        k = self.kernel
        if self.name == "rigid":
            return k.num(1)
        d2 = k.sq_dist(q, d)
        lam = sigma_lambda(d2, self.sigma[robot], k)
        if self.name == "random" and lam != 1:
            u = Fraction(int(self.u(t, [robot])[0]), _U_GRID)
            lam = lam + k.num(u) * (1 - lam)
        return lam

    def describe(self) -> dict:
        s = self.sigma
        out = s[0] if all(x == s[0] for x in s) else s
        conv = self.kernel.to_output
        return {"movement": self.name,
                "sigma": conv(out) if not isinstance(out, list) else [conv(x) for x in out]}


def expand_sigma(sigma, n: int) -> list[Fraction]:
    """σ as one number for all robots, or one per robot (a list or "a,b,c")."""
    if isinstance(sigma, str):
        parts = [s for s in sigma.replace(" ", "").split(",") if s]
        values = parts if len(parts) > 1 else (parts[0] if parts else sigma)
    else:
        values = sigma
    from ..geometry.kernel import parse_number

    if isinstance(values, (list, tuple)):
        if len(values) != n:
            raise GatherlabError(f"--sigma lists {len(values)} values but there are {n} robots")
        out = [parse_number(v, where=f"sigma[{i}]") for i, v in enumerate(values)]
    else:
        try:
            out = [parse_number(values, where="sigma")] * n
        except GatherlabError:
            raise GatherlabError(f"--sigma must be a number or one number per robot, got {sigma!r}") from None
    for i, s in enumerate(out):
        if s <= 0:
            where = "" if len(set(out)) == 1 else f" (robot {i})"
            raise GatherlabError(f"--sigma must be > 0{where}, got {float(s):g}")
    return out
