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

A stop policy is one class registered with :func:`stop_policy`, with a scalar
``stop`` (the per-robot engine, either kernel) and a vectorized ``lambdas``
(float arrays, for the vectorized paths) that must agree.
"""
from __future__ import annotations

import math
from fractions import Fraction

import numpy as np

from .._random import Slot, draws_many, uniform_int, uniform_int_one
from ..errors import GatherlabError, suggest
from .registry import registrar
from ..geometry.kernel import parse_number

STOP_POLICIES: dict[str, type] = {}
_GRID = 1 << 20
_U_GRID = 1 << 16
_FLOAT_TINY = 2.2250738585072014e-308  # the smallest normal float
_SIGMA_CAP = 2.0 ** 600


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


stop_policy = registrar(STOP_POLICIES, "stop policy")
"""Class decorator factory: ``@stop_policy("name")`` registers a stop policy under that name."""


class StopPolicy:
    """Where a robot stops on its way: λ in (0, 1] of the segment ``[q, d]``."""

    name = ""
    summary = ""
    options: tuple[str, ...] = ("sigma",)
    deterministic = True
    #: every λ is 1: every robot reaches its destination (the vectorized move then skips the λ passes)
    whole = False

    def __init__(self, sigma, n: int, kernel, key: int = 0):
        self.kernel = kernel
        self.key = int(key)
        given = expand_sigma(sigma, n) if "sigma" in self.options else []
        if given:
            one = given.count(given[0]) == len(given)  # one σ for every robot: one conversion
            self.sigma = [_num(kernel, given[0])] * len(given) if one else [_num(kernel, s) for s in given]
            self._sigma_array = (np.full(len(given), _as_float(self.sigma[0])) if one
                                 else np.array([_as_float(s) for s in self.sigma]))
        else:
            self.sigma, self._sigma_array = [], None
        self._unscaled: tuple | None = None

    def rescale(self, e: int) -> bool:
        """Every length times ``2**e`` (a float run that the loop rescaled); False,
        with nothing changed, when a σ would not stay an exact normal float. A σ
        beyond 2^600 is kept at 2^600: every distance of a run in range is below
        2^502, so every move reaches its destination either way."""
        if not self.sigma:
            return True
        if self.kernel.exact:
            return False
        with np.errstate(over="ignore"):
            arr = np.ldexp(self._sigma_array, e)
        capped = arr >= _SIGMA_CAP
        exact = np.array_equal(np.ldexp(arr[~capped], -e), self._sigma_array[~capped])
        if not (exact and (arr[~capped] >= _FLOAT_TINY).all()):
            return False
        if getattr(self, "_unscaled", None) is None:
            self._unscaled = (self._sigma_array, self.sigma)
        arr = np.where(capped, _SIGMA_CAP, arr)
        self._sigma_array, self.sigma = arr, arr.tolist()
        return True

    def unscale(self) -> None:
        """Back to the σ the policy was built with (the end of a rescaled run)."""
        if getattr(self, "_unscaled", None) is not None:
            self._sigma_array, self.sigma = self._unscaled
            self._unscaled = None

    def stop(self, robot: int, q, d, t: int = 0):
        """λ for robot ``robot`` moving from q towards d at instant t (kernel numbers)."""
        raise NotImplementedError

    def lambdas(self, t: int, active: np.ndarray, dist: np.ndarray) -> np.ndarray:
        """λ for every active robot at once (floats), ``dist`` = |d - q| > 0 or 0."""
        raise NotImplementedError

    #: :meth:`lambdas_many` is written for this policy (the batched engine may use it)
    batched = False

    def lambdas_many(self, keys: np.ndarray, t: int, dist: np.ndarray) -> np.ndarray:
        """λ for every robot of L runs at once (the batched engine): ``dist`` (L, n),
        ``keys`` (L,) each run's stop key; row i is what :meth:`lambdas` gives for
        run i with every robot active."""
        raise NotImplementedError

    def _floor(self, active, dist):
        """The σ floor, vectorized: (λ_σ, partial mask)."""
        sig = self._sigma_array[active]
        partial = (dist > 0) & (dist > sig)
        lam = np.ones(dist.shape)
        np.divide(sig, dist, out=lam, where=partial)  # (only where dist > 0: no division by zero)
        return lam, partial

    def describe(self) -> dict:
        if not self.sigma:
            return {"movement": self.name}
        s = self.sigma
        out = s[0] if s.count(s[0]) == len(s) else s
        conv = self.kernel.to_output
        return {"movement": self.name,
                "sigma": conv(out) if not isinstance(out, list) else [conv(x) for x in out]}


@stop_policy("rigid")
class Rigid(StopPolicy):
    summary = "every robot reaches its destination"
    options = ()
    whole = True

    def stop(self, robot, q, d, t=0):
        return self.kernel.num(1)

    def lambdas(self, t, active, dist):
        return np.ones(len(active))

    batched = True

    def lambdas_many(self, keys, t, dist):
        return np.ones(dist.shape)


@stop_policy("sigma")
class SigmaFloor(StopPolicy):
    summary = "non-rigid: a robot farther than σ from its destination stops after exactly σ"

    def stop(self, robot, q, d, t=0):
        return sigma_lambda(self.kernel.sq_dist(q, d), self.sigma[robot], self.kernel)

    def lambdas(self, t, active, dist):
        return self._floor(active, dist)[0]

    batched = True

    def lambdas_many(self, keys, t, dist):
        return self._floor(slice(None), dist)[0]


@stop_policy("random")
class RandomStop(StopPolicy):
    summary = "non-rigid: stops uniformly between σ and the destination"
    deterministic = False

    def u(self, t: int, robots):
        """The draw k / 2^16 of ``robots`` at instant t (as ints k)."""
        return uniform_int(self.key, t, robots, Slot.STOP_FRACTION, 0, _U_GRID)

    def stop(self, robot, q, d, t=0):
        k = self.kernel
        lam = sigma_lambda(k.sq_dist(q, d), self.sigma[robot], k)
        if lam != 1:
            u = Fraction(uniform_int_one(self.key, t, int(robot), Slot.STOP_FRACTION, 0, _U_GRID), _U_GRID)
            lam = lam + k.num(u) * (1 - lam)
        return lam

    def lambdas(self, t, active, dist):
        lam, partial = self._floor(active, dist)
        idx = partial.nonzero()[0]
        if len(idx):
            u = self.u(t, active.take(idx)) / _U_GRID
            floor = lam.take(idx)
            lam[idx] = floor + u * (1 - floor)
        return lam

    batched = True

    def lambdas_many(self, keys, t, dist):
        lam, partial = self._floor(slice(None), dist)
        if partial.any():
            k = (draws_many(keys, t, np.arange(dist.shape[1]), Slot.STOP_FRACTION) % np.uint64(_U_GRID + 1))
            u = k.astype(np.int64) / _U_GRID
            lam = np.where(partial, lam + u * (1 - lam), lam)
        return lam


def _num(kernel, s):
    """σ in the kernel's numbers; in float arithmetic it must stay a normal float
    (1e-5000 would round to a floor of 0, 1e400 to infinity)."""
    try:
        v = kernel.num(s)
    except OverflowError:
        v = math.inf
    if not kernel.exact and not (_FLOAT_TINY <= v < math.inf):
        raise GatherlabError(f"--sigma {_approx(s)} is outside the range of float arithmetic "
                             f"(use --arithmetic exact)")
    return v


def _as_float(x) -> float:
    """``float(x)``, or ±inf where it overflows (an exact σ of 1e400)."""
    try:
        return float(x)
    except OverflowError:
        return math.inf if x > 0 else -math.inf


def _approx(x) -> str:
    """A short text for an exact number that may lie beyond the float range."""
    f = _as_float(x)
    if math.isfinite(f) and (f != 0 or x == 0):
        return f"{f:g}"
    q = Fraction(x)
    e = len(str(abs(q.numerator))) - len(str(q.denominator))
    return f"about {'-' if q < 0 else ''}1e{e}"


def make_stop_policy(name: str, sigma, n: int, kernel, key: int = 0) -> StopPolicy:
    """The stop policy registered as ``name``."""
    if name not in STOP_POLICIES:
        raise GatherlabError(f"unknown movement {suggest(str(name), STOP_POLICIES)}")
    return STOP_POLICIES[name](sigma, n, kernel, key)


def expand_sigma(sigma, n: int) -> list[Fraction]:
    """σ as one number for all robots, or one per robot (a list or "a,b,c")."""
    if isinstance(sigma, str):
        parts = [s for s in sigma.replace(" ", "").split(",") if s]
        values = parts if len(parts) > 1 else (parts[0] if parts else sigma)
    else:
        values = sigma
    if isinstance(values, (list, tuple)):
        if len(values) != n:
            raise GatherlabError(f"--sigma lists {len(values)} values but there are {n} robots")
        out = [parse_number(v, where=f"sigma[{i}]") for i, v in enumerate(values)]
    else:
        try:
            one = parse_number(values, where="sigma")
        except GatherlabError as e:
            why = str(e).split(": ", 1)[1] if "exponent" in str(e) or "digits" in str(e) else None
            raise GatherlabError(f"--sigma: {why}" if why else
                                 f"--sigma must be a number or one number per robot, got {sigma!r}") from None
        if n and one <= 0:
            raise GatherlabError(f"--sigma must be > 0, got {_approx(one)}")
        return [one] * n
    for i, s in enumerate(out):
        if s <= 0:
            where = "" if len(set(out)) == 1 else f" (robot {i})"
            raise GatherlabError(f"--sigma must be > 0{where}, got {_approx(s)}")
    return out
