"""ASYNC safety certificates, and their check with the certifier's own code.

An ASYNC certificate (``format`` ``gatherlab-async-certificate-1``, ``kind``
``safety``) is a start and a list of events — ``{"look": r, "frame": {...}}`` and
``{"move": r, "to": λ, "end": bool}`` — after the last of which a claim is broken
(``closure``: before it the robots were in a gathered state — every robot on one
point, every robot under way headed there — and after it they are not: a robot
looked and heads elsewhere, or moved away; ``cas1``, Algorithm 1's Lemma cas1:
before it one point held more robots than any other, after it that is no longer
so). The
check replays the events with the certifier's plain rational arithmetic (its own
views, frames and σ checks; the algorithm's ``compute`` is the only code shared
with the engine): a Look only by an idle robot, through a frame the model's
frame policy allows, its destination fixed by that snapshot; a Move only by a
robot under way, forward on the segment from where it looked to that
destination, ending at it or (non-rigid) after at least σ; the k-ASYNC bound when
the model states one. A finite prefix of events extends to a fair execution, so
a safety claim broken on it is broken in the model.
"""
from __future__ import annotations

from fractions import Fraction

from ..algorithms.base import get_algorithm, resolve_id
from ..errors import GatherlabError
from ..geometry.kernel import ExactKernel
from ..inputs import check_robots, integral, plain, read_json
from .certify import Invalid, _frame, _frame_allowed, _q, _to_global, _view, certify_file

FORMAT_ASYNC = "gatherlab-async-certificate-1"
ASYNC_CLAIMS = {
    "closure": "closure: a gathered state (every robot on one point, every robot under way headed there) stays so",
    "cas1": "Lemma cas1: once |MaxP| = 1, the maximal point stays unique and fixed",
}


def is_async(cert) -> bool:
    return isinstance(cert, dict) and cert.get("format") == FORMAT_ASYNC


def check_async(cert: dict) -> str:
    """'valid: ...' or raise :class:`~gatherlab.claims.certify.Invalid`."""
    for key in ("algorithm", "n", "model", "initial", "events", "claim", "instant"):
        if key not in cert:
            raise Invalid(f"missing field {key!r}")
    if cert.get("kind") != "safety":
        raise Invalid('an ASYNC certificate is of kind "safety"')
    if cert["claim"] not in ASYNC_CLAIMS:
        raise Invalid(f"claim must be one of {', '.join(ASYNC_CLAIMS)}, got {cert['claim']!r}")
    model = cert["model"]
    if not isinstance(model, dict) or model.get("timing") != "async":
        raise Invalid('the model must state timing "async"')
    initial = cert["initial"]
    if not isinstance(initial, list) or not initial:
        raise Invalid("initial must be a non-empty list of points")
    n = len(initial)
    try:
        check_robots(n, "the certificate has n")
    except GatherlabError as e:
        raise Invalid(str(e)) from None
    if cert["n"] != n:
        raise Invalid(f"n is {cert['n']} but initial holds {n} robots")
    try:
        alg = get_algorithm(resolve_id(cert["algorithm"]))
    except GatherlabError as e:
        raise Invalid(str(e)) from None
    pos = [(_q(p[0], f"initial[{i}]"), _q(p[1], f"initial[{i}]")) if isinstance(p, list) and len(p) == 2
           else _bad(f"initial[{i}] is not a point") for i, p in enumerate(initial)]
    rigid = model.get("movement") == "rigid"
    sigma = [_q(s, "sigma") for s in model.get("sigma", [])]
    if len(sigma) != n or any(s <= 0 for s in sigma):
        raise Invalid("model.sigma must give one positive σ per robot")
    detection = model.get("multiplicity", "strong")
    policy = model.get("frames", "random")
    k = model.get("k")
    if k is not None and (not isinstance(k, int) or isinstance(k, bool) or k < 1):
        raise Invalid(f"model.k must be a whole number >= 1, got {k!r}")
    events = cert["events"]
    if not isinstance(events, list) or not events:
        raise Invalid("events must be a non-empty list")
    if cert["instant"] != len(events) - 1:
        raise Invalid("instant must be the index of the last event (the one after which the claim is broken)")
    kern = ExactKernel()
    phase: list = [None] * n             # None (idle) or (origin, target, done)
    starts = [[0] * n for _ in range(n)]  # starts[r][s]: Looks of s during r's cycle
    first_frames: dict = {}
    before = list(pos)
    phase_before: list = list(phase)
    for i, ev in enumerate(events):
        before = list(pos)
        phase_before = list(phase)
        if not isinstance(ev, dict):
            raise Invalid(f"event {i} is not an object")
        if "look" in ev:
            r = _robot(ev["look"], n, i)
            if phase[r] is not None:
                raise Invalid(f"event {i}: robot {r} looks while under way")
            if k is not None:
                late = [s for s in range(n) if s != r and phase[s] is not None and starts[s][r] >= k]
                if late:
                    raise Invalid(f"event {i}: robot {r} starts a cycle more than k = {k} times during robot "
                                  f"{late[0]}'s")
            frame = _frame(ev.get("frame"), f"event {i}'s frame")
            _frame_allowed(policy, frame, first_frames.setdefault(r, frame), i, r)
            view, sources = _view(pos, r, frame, detection)
            d = alg.compute(view, kern)
            target = sources[d.target] if isinstance(d.target, int) else _to_global(d.target, pos[r], frame)
            phase[r] = (pos[r], (Fraction(target[0]), Fraction(target[1])), Fraction(0))
            for s in range(n):
                if s != r and phase[s] is not None:
                    starts[s][r] += 1
            starts[r] = [0] * n
        elif "move" in ev:
            r = _robot(ev["move"], n, i)
            if phase[r] is None:
                raise Invalid(f"event {i}: robot {r} moves before it looked")
            q, t, done = phase[r]
            lam = _q(ev.get("to"), f"event {i}'s fraction")
            end = ev.get("end")
            if not isinstance(end, bool):
                raise Invalid(f"event {i}: end must be true or false")
            if not done <= lam <= 1:
                raise Invalid(f"event {i}: robot {r} must move forward, to a fraction in [{done}, 1], got {lam}")
            d2 = (t[0] - q[0]) ** 2 + (t[1] - q[1]) ** 2
            if end and lam != 1 and d2 != 0:
                if rigid:
                    raise Invalid(f"event {i}: with rigid moves, robot {r}'s move ends only at its destination")
                if not (d2 > sigma[r] ** 2 and lam * lam * d2 >= sigma[r] ** 2):
                    raise Invalid(f"event {i}: robot {r}'s move ends before σ = {sigma[r]}")
            pos[r] = t if lam == 1 else (q[0] + lam * (t[0] - q[0]), q[1] + lam * (t[1] - q[1]))
            phase[r] = None if end else (q, t, lam)
        else:
            raise Invalid(f"event {i} is neither a look nor a move")
    if cert["claim"] == "cas1":
        mb, ma = _maxp(before), _maxp(pos)
        if len(mb) != 1 or ma == mb:
            raise Invalid(f"Lemma cas1 is not broken by event {len(events) - 1}: "
                          + ("|MaxP| is not 1 before it" if len(mb) != 1 else "the maximal point stays"))
        return (f"valid: {len(events)} ASYNC events from the start; event {len(events) - 1} turns the unique "
                f"maximal point {_pt(next(iter(mb)))} into {len(ma)} maximal point(s): Lemma cas1 broken; "
                f"{alg.name}, n = {n}")
    gathered_before = _gathered(before, phase_before)
    gathered_after = _gathered(pos, phase)
    if not (gathered_before and not gathered_after):
        raise Invalid(f"closure is not broken by event {len(events) - 1}: "
                      + ("the robots are still in a gathered state after it" if gathered_before else
                         "before it the robots are not in a gathered state (every robot on one point, every "
                         "robot under way headed there), so there is nothing to break"))
    return (f"valid: {len(events)} ASYNC events from the start; event {len(events) - 1} takes the robots out of "
            f"a gathered state: closure broken; {alg.name}, n = {n}")


def _maxp(positions) -> set:
    counts: dict = {}
    for p in positions:
        counts[p] = counts.get(p, 0) + 1
    m = max(counts.values())
    return {p for p, c in counts.items() if c == m}


def _pt(p) -> str:
    return f"({p[0]}, {p[1]})"


def _gathered(positions, phase) -> bool:
    """Every robot on one point, every robot under way headed there."""
    return len(set(positions)) == 1 and all(ph[1] == positions[0] for ph in phase if ph is not None)


def _robot(v, n: int, i: int) -> int:
    if isinstance(v, bool) or not isinstance(v, int) or not 0 <= v < n:
        raise Invalid(f"event {i}: robot must be a whole number from 0 to {n - 1}, got {v!r}")
    return v


def _bad(message):
    raise Invalid(message)


def certify_any(path) -> tuple[bool, str]:
    """``gatherlab certify``: an ASYNC certificate here, any other by
    :func:`~gatherlab.claims.certify.certify_file`."""
    try:
        raw = plain(read_json(path, "certificate"), integral)
    except GatherlabError:
        raw = None
    if is_async(raw):
        try:
            return True, check_async(raw)
        except Invalid as e:
            return False, f"invalid: {e}"
    return certify_file(path)
