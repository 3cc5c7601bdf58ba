"""The adversary's choices for one instant, within the model.

It controls which robots are active (fair within a stated bound), each active
robot's local frame (from a palette: this is how it picks the frame-dependent tie
of ``choose_closest_position``), and where each non-rigid move stops: a full
move, exactly the σ floor, half-way, on an occupied point of the segment, or where
two robots' paths meet. Every choice is legal: a stop ``λ < 1`` needs
``|d - q| > σ`` and ``λ² |d - q|² >= σ²``.
"""
from __future__ import annotations

from fractions import Fraction

from ..geometry.frames import Frame
from ..geometry.kernel import ExactKernel, exact_str
from ..policies.movement import sigma_lambda

_ROT = [(1, 0), (0, 1), (-1, 0), (0, -1)]


def palette(policy: str) -> list[tuple]:
    """(cos, sin, mirror) of the frames the adversary may hand a robot."""
    if policy == "global":
        return [(1, 0, False)]
    mirrors = (False, True) if policy == "random" else (False,)
    return [(c, s, m) for m in mirrors for c, s in _ROT]


def make_frame(origin, spec) -> Frame:
    c, s, m = spec
    return Frame(origin, Fraction(c), Fraction(s), Fraction(1), m)


def legal(lam, d2, sigma) -> bool:
    return lam == 1 or (0 < lam < 1 and sigma * sigma < d2 and lam * lam * d2 >= sigma * sigma)


def choose_active(rng, n: int, idle: list[int], bound: int, config=None) -> set[int]:
    """One robot, everyone, the robots of one point, or a random subset; then
    every robot that reached the fairness bound."""
    u = rng.random()
    if u < 0.3:
        active = {int(rng.integers(n))}
    elif u < 0.5 and config is not None:
        p = config.points[int(rng.integers(len(config.points)))]
        active = {i for i in range(n) if config.positions[i] == p}
    elif u < 0.6:
        active = set(range(n))
    else:
        active = {i for i in range(n) if rng.random() < 0.5} or {int(rng.integers(n))}
    active |= {i for i in range(n) if idle[i] >= bound - 1}
    return active


def _segment_intersection(p, p2, q, q2):
    """The single point where segments [p, p2] and [q, q2] cross, with the
    fractions along each; None if they do not meet in exactly one point."""
    r = (p2[0] - p[0], p2[1] - p[1])
    s = (q2[0] - q[0], q2[1] - q[1])
    den = r[0] * s[1] - r[1] * s[0]
    if den == 0:
        return None
    qp = (q[0] - p[0], q[1] - p[1])
    t = (qp[0] * s[1] - qp[1] * s[0]) / den
    u = (qp[0] * r[1] - qp[1] * r[0]) / den
    if 0 < t <= 1 and 0 < u <= 1:
        return t, u
    return None


def choose_stops(rng, config, moves: dict, sigma: list, rigid: bool) -> dict:
    """λ for every active robot. ``moves[r] = (q, d)``."""
    lam = {r: Fraction(1) for r in moves}
    movers = [r for r, (q, d) in moves.items() if q != d]
    # whole moves for everyone a third of the time: the loops of the paper's
    # algorithm found so far are made of whole moves
    if rigid or not movers or rng.random() < 1 / 3:
        return lam
    d2 = {r: _sq(moves[r][0], moves[r][1]) for r in movers}
    plans = []
    # two paths that meet: stop both robots where they cross
    for i, a in enumerate(movers):
        for b in movers[i + 1:]:
            hit = _segment_intersection(*moves[a], *moves[b])
            if hit and legal(hit[0], d2[a], sigma[a]) and legal(hit[1], d2[b], sigma[b]):
                plans.append({a: hit[0], b: hit[1]})
    # a stop on an occupied point of the segment
    for r in movers:
        q, d = moves[r]
        for p in config.counts:
            if p in (q, d):
                continue
            t = fraction_on(p, q, d)
            if t is not None and legal(t, d2[r], sigma[r]):
                plans.append({r: t})
    if plans and rng.random() < 0.5:
        lam.update(plans[int(rng.integers(len(plans)))])
        return lam
    # robots that share a start and a destination stop together half of the time,
    # so that groups keep their multiplicity as they move
    coherent = rng.random() < 0.5
    chosen: dict = {}
    for r in movers:
        key = (moves[r], sigma[r])
        if coherent and key in chosen:
            lam[r] = chosen[key]
            continue
        u = rng.random()
        floor = sigma_lambda(d2[r], sigma[r], _Exact)
        if u < 0.4:
            lam[r] = Fraction(1)
        elif u < 0.75:
            lam[r] = floor
        elif legal(Fraction(1, 2), d2[r], sigma[r]):
            lam[r] = Fraction(1, 2)
        else:
            lam[r] = floor
        chosen[key] = lam[r]
    return lam


def step_record(active, lam: dict, specs: dict) -> dict:
    """One instant as certificates write it: who is active, each stop λ, each frame."""
    order = sorted(active)
    return {"active": order,
            "stops": {str(r): exact_str(Fraction(lam[r])) for r in order},
            "frames": {str(r): {"cos": str(specs[r][0]), "sin": str(specs[r][1]), "scale": "1",
                                "mirror": specs[r][2]} for r in order}}


def _sq(a, b):
    return (a[0] - b[0]) ** 2 + (a[1] - b[1]) ** 2


def fraction_on(p, q, d):
    """t with p = q + t (d - q), 0 < t < 1, or None."""
    v = (d[0] - q[0], d[1] - q[1])
    w = (p[0] - q[0], p[1] - q[1])
    if v[0] * w[1] - v[1] * w[0] != 0:
        return None
    t = (w[0] * v[0] + w[1] * v[1]) / (v[0] * v[0] + v[1] * v[1])
    return t if 0 < t < 1 else None


_Exact = ExactKernel()
