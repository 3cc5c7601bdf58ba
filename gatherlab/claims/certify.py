"""``gatherlab certify``: re-check a certificate on its own.

This replay shares nothing with the search beyond the algorithm itself: it builds
each robot's view, applies its frame, checks every stop against σ, the fairness of
the loop, the similarity and the permutation, and re-evaluates the failing claim,
all with its own plain rational arithmetic and a brute-force smallest enclosing
circle. It calls the algorithm (``compute`` on a :class:`~gatherlab.model.View`)
and nothing else of the engine.

Before any replay the file is checked against the certificate schema
(:class:`~gatherlab.claims.certificate.Certificate`): a malformed file is a
one-line :class:`~gatherlab.errors.GatherlabError` (exit 2), a well-formed
certificate that does not hold is ``invalid`` (exit 1). The algorithm is the
versioned id the certificate names; a version this gatherlab does not have is
refused (format-1 files name unversioned algorithms: they were made with v1).
"""
from __future__ import annotations

import math
import operator

import numpy as np

import functools
import random
from fractions import Fraction
from itertools import combinations
from math import lcm

from ..algorithms.base import capabilities, detection_at_least, get_algorithm, named_in_file
from .certificate import FORMAT_1, FORMAT_2, FORMAT_3, Certificate, form, schema_valid
from ..errors import GatherlabError
from ..inputs import check_robots, integral, plain, read_json
from ..policies.schedulers import SCHEDULERS, make_scheduler
from ..model.configuration import Configuration
from .certify_async import check_async, play_instants
from .exact import Invalid, resolve_algorithm, counts, exact, pair


# -- plain geometry ---------------------------------------------------------
def _d2(a, b):
    return (a[0] - b[0]) ** 2 + (a[1] - b[1]) ** 2


def _cross(o, a, b):
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def _circumcentre(a, b, c):
    d = 2 * _cross(a, b, c)
    if not d:
        return None
    b2 = (b[0] - a[0]) ** 2 + (b[1] - a[1]) ** 2
    c2 = (c[0] - a[0]) ** 2 + (c[1] - a[1]) ** 2
    return (a[0] + ((c[1] - a[1]) * b2 - (b[1] - a[1]) * c2) / d,
            a[1] + ((b[0] - a[0]) * c2 - (c[0] - a[0]) * b2) / d)


def _sec_brute(points):
    """The smallest circle through a pair or a triple that encloses every point:
    about n⁴ operations, the test oracle of :func:`_sec` for small n."""
    pts = list(dict.fromkeys(points))
    if len(pts) == 1:
        return pts[0], Fraction(0)
    best = None
    cands = [(((a[0] + b[0]) / 2, (a[1] + b[1]) / 2)) for a, b in combinations(pts, 2)]
    cands += [c for c in (_circumcentre(a, b, c) for a, b, c in combinations(pts, 3)) if c is not None]
    for c in cands:
        r2 = max(_d2(c, p) for p in pts)
        if best is None or r2 < best[1]:
            best = (c, r2)
    return best


def _sec(points):
    """The smallest enclosing circle (centre, radius²), exactly: Welzl's
    incremental algorithm in a random order (expected O(n) on any input), then checked
    on its own: every point inside, and the centre in the convex hull of the
    points on the circle (no half-turn between two consecutive ones), which is
    what makes an enclosing circle the smallest."""
    pts = list(dict.fromkeys(points))
    random.Random().shuffle(pts)  # seeded by the system: no input is slow for every run (the circle is unique)
    c, r2 = pts[0], Fraction(0)
    for i, p in enumerate(pts):
        if _d2(c, p) <= r2:
            continue
        c, r2 = p, Fraction(0)
        for j in range(i):
            q = pts[j]
            if _d2(c, q) <= r2:
                continue
            c = ((p[0] + q[0]) / 2, (p[1] + q[1]) / 2)
            r2 = _d2(c, p)
            for k in range(j):
                u = pts[k]
                if _d2(c, u) > r2:
                    c = _circumcentre(p, q, u)
                    if c is None:  # pragma: no cover - impossible in exact arithmetic
                        raise AssertionError("collinear support points in the SEC")
                    r2 = _d2(c, p)
    if not _is_sec(c, r2, pts):  # pragma: no cover - the check of the algorithm above
        raise AssertionError("the SEC found is not the smallest enclosing circle")
    return c, r2


def _is_sec(c, r2, pts) -> bool:
    if any(_d2(c, p) > r2 for p in pts):
        return False
    if r2 == 0:
        return len(pts) == 1
    on = sorted((p for p in pts if _d2(c, p) == r2), key=functools.cmp_to_key(lambda a, b: _by_angle(c, a, b)))
    return len(on) >= 2 and all(_cross(c, a, b) >= 0 for a, b in zip(on, on[1:] + on[:1]))


def _by_angle(c, a, b) -> int:
    """Counter-clockwise order around c, starting from the direction (1, 0)."""
    def half(p):
        dx, dy = p[0] - c[0], p[1] - c[1]
        return 0 if dy > 0 or (dy == 0 and dx > 0) else 1
    ha, hb = half(a), half(b)
    if ha != hb:
        return ha - hb
    x = _cross(c, a, b)
    return -1 if x > 0 else (1 if x < 0 else 0)


def _maxp(positions):
    c = counts(positions)
    m = max(c.values())
    return {p for p, k in c.items() if k == m}


def _on_hull(p, pts):
    others = [q for q in pts if q != p]
    if len(others) < 2:
        return True
    for q in others:  # some line through p with every point on one closed side
        side = [_cross(p, q, r) for r in others]
        if all(s >= 0 for s in side) or all(s <= 0 for s in side):
            return True
    return False


def replay(cert: dict):
    """Replays the steps with the certifier's one replay (SSYNC as its instants,
    :func:`~gatherlab.claims.certify_async.play_instants`); returns
    (configurations, destinations per step, stops per step, σ per robot)."""
    alg = get_algorithm(resolve_algorithm(cert["algorithm"], cert.get("format")))
    model = cert.get("model", {})
    positions = [pair(p, f"initial[{i}]") for i, p in enumerate(cert["initial"])]
    n = len(positions)
    if n != cert.get("n", n) or n == 0:
        raise Invalid("initial does not hold n robots")
    sig = model.get("sigma", [])
    sigma = [exact(s, "sigma") for s in (sig if isinstance(sig, list) else [sig] * n)]
    if len(sigma) != n or any(s <= 0 for s in sigma):
        raise Invalid("model.sigma must give one σ > 0 per robot")
    configs, dests, stops = play_instants(alg, positions, cert["steps"], sigma, rigid=model.get("movement") == "rigid",
                                          detection=model.get("multiplicity", "strong"),
                                          policy=model.get("frames", "any"))
    return configs, dests, stops, sigma


def _similarity_allowed(policy, z, reflect: bool, perm: list, scales: bool) -> None:
    """The loop is repeated by giving every robot its frame composed with the
    similarity: under common chirality that frame must not be mirrored, under a
    global frame (and under fixed frames, each robot keeping its own) it must be
    the same frame — views are relative to the robot, so a translation changes
    nothing; a positive scaling only for an algorithm that declares
    ``frame_invariant`` (``scales``: its decisions scale with its view, and no tie
    of it can tell a unit apart, while a turn or a mirror breaks ties the other
    way) — and under fixed frames each robot must stay itself."""
    if policy == "chirality" and reflect:
        raise Invalid("the similarity reflects, but the model declares common chirality: the repeated loop would "
                      "need mirrored frames")
    if policy in ("global", "fixed") and (reflect or z[1] != 0 or z[0] <= 0):
        raise Invalid(f"the similarity turns or mirrors the configuration, but the model declares {policy} frames: "
                      f"the repeated loop would need turned or mirrored frames")
    if policy in ("global", "fixed") and z[0] != 1 and not scales:
        raise Invalid(f"the similarity scales the configuration, but the model declares {policy} frames and the "
                      f"algorithm does not declare frame_invariant: nothing says its decisions scale with the view")
    if policy == "fixed" and perm != list(range(len(perm))):
        raise Invalid("the permutation moves robots, but the model declares fixed frames: a robot would take "
                      "another's frame")


_MAX_UNROLLED = 1_000_000
_MAX_FAIRNESS_WORK = 50_000_000  # robot-instants of the unrolled fairness check (seconds, not hours)


def _order(perm: list) -> int:
    """The order of a permutation: the lcm of its cycle lengths."""
    seen, order = set(), 1
    for i in range(len(perm)):
        length, j = 0, i
        while j not in seen:
            seen.add(j)
            j = perm[j]
            length += 1
        if length:
            order = lcm(order, length)
    return order


def _replays_itself(scheduler) -> bool:
    """A registered deterministic SSYNC scheduler other than the three checked by
    their kind: its certificates are checked against its own sets."""
    cls = SCHEDULERS.get(scheduler) if isinstance(scheduler, str) else None
    return cls is not None and scheduler not in ("fsync", "round-robin", "replay") and bool(
        getattr(cls, "deterministic", False)) and "ssync" in getattr(cls, "timings", ())


def _own_sets(scheduler, sets: list, n: int, bound, loop) -> None:
    """The sets of a registered deterministic scheduler, instant by instant. For a
    loop (``loop`` = (prefix length, length of the loop unrolled until its
    relabelling is the identity)) the scheduler must state its period: the sets
    of the loop repeated and the scheduler's then both repeat with the lcm of the
    two, and the instants compared (the prefix, then that lcm, at least the
    unrolled loop twice) show all of them."""
    cls = SCHEDULERS[scheduler]
    try:
        try:
            sched = make_scheduler(scheduler, n, np.random.default_rng(0),
                                   **({"fairness_bound": bound} if "fairness_bound" in getattr(cls, "options", ())
                                      else {}))
        except GatherlabError as e:
            raise Invalid(f"the model's scheduler {scheduler} cannot be built for n = {n}: {e}") from None
        if loop is not None:
            start, length = loop
            try:
                period = operator.index(getattr(sched, "period", None))
            except TypeError:
                period = 0
            if period < 1:
                raise Invalid(f"the {scheduler} scheduler states no period: a loop cannot be shown to be its "
                              f"schedule for ever")
            # the loop unrolled repeats with its length, the scheduler with its period: both with their lcm
            span = lcm(length, period)
            if span > _MAX_UNROLLED:
                raise GatherlabError(f"the loop and the {scheduler} scheduler's period {period} repeat together "
                                     f"every {span:,} instants, more than the {_MAX_UNROLLED:,} certify checks")
            sets = sets[:start] + [sets[start + (t % length)] for t in range(max(span, 2 * length))]
        for t, a in enumerate(sets):
            want = {int(r) for r in sched.active(t)}
            if set(a) != want:
                raise Invalid(f"instant {t}: robots {sorted(a)} are active where the {scheduler} scheduler "
                              f"activates {sorted(want)}")
    except (Invalid, GatherlabError):
        raise
    except Exception as e:  # noqa: BLE001 - the scheduler's own code: one line, never a traceback
        raise GatherlabError(f"the model's scheduler {scheduler} raised {type(e).__name__}: {str(e)[:120]}") from None


def _scheduler_kind(scheduler, sets: list, n: int, bound=None, loop=None) -> None:
    """An FSYNC execution activates every robot at every instant; a round-robin
    one activates one robot at a time, in one order repeated (each robot once in
    any n instants in a row). A registered deterministic scheduler's execution
    activates, at every instant, the robots its own ``active(t)`` gives (the one
    piece of a scheduler's code a check runs, as the algorithm's ``compute``);
    other schedulers (random ones, names of no registered scheduler) are checked
    by their fairness bound only."""
    if _replays_itself(scheduler):
        _own_sets(scheduler, sets, n, bound, loop)
        return
    if scheduler == "fsync":
        for t, a in enumerate(sets):
            if len(a) != n:
                raise Invalid(f"instant {t}: {n - len(a)} robot(s) idle, but the model declares an FSYNC scheduler")
    elif scheduler == "round-robin":
        for t, a in enumerate(sets):
            if len(a) != 1:
                raise Invalid(f"instant {t}: {len(a)} robots active, but the model declares a round-robin scheduler")
            if t >= n and a != sets[t - n]:
                raise Invalid(f"instant {t}: robot {min(a)} is active where the round-robin order has robot "
                              f"{min(sets[t - n])}")
            if t < n and a in sets[:t]:
                raise Invalid(f"instant {t}: robot {min(a)} is active again before every robot had its turn, "
                              f"but the model declares a round-robin scheduler")


def fair_unrolled(steps: list, loop_start: int, perm: list, n: int, bound: int, scheduler=None) -> None:
    """Fairness of the execution repeated forever: the loop is unrolled with its
    relabelling (in pass k robot perm^k(r) does what r did) until the relabelling
    is the identity again, and the idle gaps are checked over two such periods,
    so the gap that wraps from one period to the next is seen too."""
    prefix = [set(s["active"]) for s in steps[:loop_start]]
    loop = [set(s["active"]) for s in steps[loop_start:]]
    order = _order(perm)
    if order * len(loop) > _MAX_UNROLLED:
        raise GatherlabError(f"the loop repeated until its relabelling returns to the identity is {order} passes "
                             f"of {len(loop)} instants, more than the {_MAX_UNROLLED:,} instants certify checks")
    work = order * (len(loop) + len(prefix)) * n
    if work > _MAX_FAIRNESS_WORK:
        raise GatherlabError(f"checking fairness over the loop repeated {order} times with {n} robots is "
                             f"{work:,} robot-instants, more than the {_MAX_FAIRNESS_WORK:,} certify checks")
    relabel, period = list(range(n)), []
    for _ in range(order):
        period += [{relabel[r] for r in a} for a in loop]
        relabel = [perm[relabel[i]] for i in range(n)]
    idle = [0] * n
    _scheduler_kind(scheduler, prefix + period + period, n, None if bound == math.inf else bound,
                    loop=(len(prefix), len(period)))
    for t, active in enumerate(prefix + period + period):
        for i in range(n):
            idle[i] = 0 if i in active else idle[i] + 1
        worst = max(idle)
        if worst >= bound:
            who = idle.index(worst)
            where = f"step {t}" if t < len(steps) else (
                f"instant {t} of the loop repeated with its relabelling {perm}")
            raise Invalid(f"{where}: robot {who} has been idle {worst} instants in a row; the stated fairness "
                          f"bound {bound} allows at most {bound - 1}")


def _check_schedule(cert: dict, n: int) -> None:
    """What the activation sets alone decide: well-formed sets and, for a loop,
    that it activates everyone, a permutation, and fairness over the loop
    repeated with its relabelling."""
    steps = cert["steps"]
    for t, step in enumerate(steps):
        if not _robot_set(step.get("active") if isinstance(step, dict) else None, n):
            raise Invalid(f"step {t}: active must be a non-empty list of distinct robot indices")
    model = cert.get("model") if isinstance(cert.get("model"), dict) else {}
    if cert.get("kind") != "non-gathering":
        _scheduler_kind(model.get("scheduler"), [set(s["active"]) for s in steps], n, model.get("fairness_bound"))
        return
    L = cert.get("loop_start")
    if isinstance(L, bool) or not isinstance(L, int) or not 0 <= L < len(steps):
        raise Invalid("loop_start must index a step")
    acted = set().union(*(set(steps[t]["active"]) for t in range(L, len(steps))))
    if acted != set(range(n)):
        raise Invalid(f"robot {min(set(range(n)) - acted)} is never activated in the loop: repeating it is not fair")
    perm = cert.get("permutation")
    if not isinstance(perm, list) or sorted(perm) != list(range(n)):
        raise Invalid("permutation must be a permutation of the robot indices")
    bound = model.get("fairness_bound")
    if bound is not None or model.get("scheduler") in ("fsync", "round-robin") or _replays_itself(
            model.get("scheduler")):
        fair_unrolled(steps, L, perm, n, math.inf if bound is None else bound, model.get("scheduler"))


def _robot_set(active, n: int) -> bool:
    return isinstance(active, list) and bool(active) and all(
        isinstance(r, int) and not isinstance(r, bool) and 0 <= r < n for r in active) and len(set(active)) == len(active)


_REQUIRED = ("format", "algorithm", "n", "model", "initial", "steps", "kind", "loop_start", "permutation",
             "similarity")


def _schedule_first(raw) -> str | None:
    """On a file not yet checked against the schema: the robot count, then —
    when every field the schedule's checks read is present and well typed — those
    checks, which are cheap, before the schema and the replay, which are not (a
    million robots: minutes). Returns the 'invalid: ...' message, or None (go on:
    the schema says what is wrong with anything else)."""
    if not isinstance(raw, dict) or not isinstance(raw.get("initial"), list):
        return None
    n = len(raw["initial"])
    check_robots(n, "the certificate has n")
    if raw.get("kind") != "non-gathering" or any(k not in raw for k in _REQUIRED) \
            or raw.get("format") not in (FORMAT_1, FORMAT_2, FORMAT_3) or not _whole(raw["n"]) or raw["n"] != n:
        return None
    if not all(isinstance(p, list) and len(p) == 2 and all(isinstance(x, (str, int)) for x in p)
               for p in raw["initial"]):
        return None
    # the schema on the document with its long lists cut to a few items: every
    # field it has besides them is checked as the full check would
    head = {k: (v[:3] if k in ("initial", "steps", "permutation") and isinstance(v, list) else v)
            for k, v in raw.items()}
    if isinstance(head.get("model"), dict) and isinstance(head["model"].get("sigma"), list):
        head["model"] = {**head["model"], "sigma": head["model"]["sigma"][:3]}
    head["n"] = min(n, 3)
    if not schema_valid(head):
        return None
    model, steps, L, perm = raw["model"], raw["steps"], raw["loop_start"], raw["permutation"]
    bound = model.get("fairness_bound") if isinstance(model, dict) else None
    if not isinstance(model, dict) or (bound is not None and not (_whole(bound) and bound >= 1)) \
            or not isinstance(steps, list) or not _whole(L) or not 0 <= L < len(steps) \
            or not isinstance(perm, list) or len(perm) != n or not all(_whole(i) for i in perm) \
            or not all(isinstance(s, dict) and _robot_set(s.get("active"), n) for s in steps):
        return None
    try:
        _check_schedule(raw, n)
    except Invalid as e:
        return f"invalid: {e}"
    return None


def _whole(v) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def check(cert: dict) -> str:
    """'valid: ...' or raise :class:`Invalid` with the first thing that fails."""
    if not isinstance(cert, dict) or cert.get("kind") not in ("non-gathering", "safety", "trace"):
        raise Invalid('kind must be "non-gathering", "safety" or "trace"')
    for key in ("algorithm", "initial", "steps"):
        if key not in cert:
            raise Invalid(f"missing field {key!r}")
    if not isinstance(cert["initial"], list) or not isinstance(cert["steps"], list):
        raise Invalid("initial and steps must be lists")
    n = len(cert["initial"])
    check_robots(n, "the certificate has n")
    _check_schedule(cert, n)  # the cheap checks first: before any configuration is computed
    configs, dests, stops, sigma = replay(cert)
    if cert["kind"] == "safety":
        return _check_safety(cert, configs, dests)
    if cert["kind"] == "trace":
        return f"valid: a trace of {len(cert['steps'])} instants replays; {cert['algorithm']}, n = {n}"
    L, perm = cert["loop_start"], cert["permutation"]  # checked by _check_schedule
    loop = range(L, len(cert["steps"]))
    sim = cert.get("similarity") or {}
    z = pair(sim.get("z"), "similarity.z")
    w = pair(sim.get("w"), "similarity.w")
    reflect = bool(sim.get("reflect", False))
    if z == (0, 0):
        raise Invalid("similarity.z is 0: not a similarity")
    scales = capabilities(get_algorithm(resolve_algorithm(cert["algorithm"], cert.get("format")))).frame_invariant
    _similarity_allowed(cert.get("model", {}).get("frames", "any"), z, reflect, perm, scales)
    start, end = configs[L], configs[-1]
    for i in range(n):
        p = (start[i][0], -start[i][1]) if reflect else start[i]
        img = (z[0] * p[0] - z[1] * p[1] + w[0], z[0] * p[1] + z[1] * p[0] + w[1])
        if img != end[perm[i]]:
            raise Invalid(f"the similarity maps robot {i} to ({img[0]}, {img[1]}), but robot {perm[i]} "
                          f"ends the loop at ({end[perm[i]][0]}, {end[perm[i]][1]})")
    s2 = z[0] ** 2 + z[1] ** 2
    smax = max(sigma)
    for t in loop:
        for r, lam in stops[t].items():
            if lam == 1 or configs[t][r] == configs[t + 1][r]:
                continue
            if s2 < 1:
                raise Invalid(f"step {t}: robot {r} stops part-way (λ = {lam}); the loop shrinks "
                              f"(scale² = {s2}), so a stop of length ≥ σ cannot be repeated")
            if perm != list(range(n)) and lam * lam * _d2(configs[t][r], dests[t][r]) < smax ** 2:
                raise Invalid(f"step {t}: robot {r}'s partial stop is shorter than the largest σ, "
                              f"which the relabelled robots need")
    for t, c in enumerate(configs):
        if len(set(c)) == 1:
            raise Invalid(f"configuration {t} is gathered")
    return (f"valid: a fair loop of {len(loop)} instants from instant {L} that never gathers "
            f"(scale² {s2}); {cert['algorithm']}, n = {n}")


def _check_safety(cert, configs, dests) -> str:
    claim, t = cert.get("claim"), cert.get("instant")
    if not isinstance(t, int) or not 0 <= t < len(configs):
        raise Invalid("instant must index a configuration of the trace")
    after = configs[t]
    if claim == "sechull":
        pts = list(dict.fromkeys(after))
        c, r2 = _sec(pts)
        if any(_d2(c, p) == r2 and not _on_hull(p, pts) for p in pts):
            return f"valid: at instant {t} a point on the SEC is not on the convex hull"
        raise Invalid(f"claim sechull holds at instant {t}")
    if isinstance(claim, str) and claim.startswith("invariant-"):
        return _check_invariant(cert, claim, configs, t)
    if t == 0:
        raise Invalid("a transition claim needs an instant >= 1")
    before = configs[t - 1]
    d = dests[t - 1]
    mb, ma = _maxp(before), _maxp(after)
    broken = False
    if claim == "closure":
        broken = len(set(before)) == 1 and len(set(after)) > 1
    elif claim == "cas1":
        broken = len(mb) == 1 and ma != mb
    elif claim == "cas2":
        broken = len(mb) == 2 and (len(ma) >= 3 or not ma <= mb)
    elif claim in ("tam", "truc", "triv"):
        pts = list(dict.fromkeys(before))
        c, r2 = _sec(pts)
        inside = {p for p in pts if _d2(c, p) < r2}
        c2, r22 = _sec(list(dict.fromkeys(after)))
        if claim == "triv":
            broken = all(_d2(c, p) < r2 for p in after) and not r22 < r2 and len(pts) > 1
        elif len(mb) >= 3 and inside:
            if claim == "tam":
                moved = any(_d2(c, before[r]) == r2 and dests[t - 1][r] == c and after[r] != before[r] for r in d)
                keeps = all(any(after[r] != c for r in range(len(before)) if before[r] == p)
                            for p in pts if _d2(c, p) == r2)
                broken = moved and keeps and not _d2(c2, c) < r22
            else:
                broken = len(ma) >= 3 and any(before[r] in inside and _d2(c2, after[r]) == r22
                                              for r in range(len(before)))
    else:
        raise Invalid(f"unknown claim {claim!r}")
    if not broken:
        raise Invalid(f"claim {claim} holds at instant {t}: the trace does not break it")
    return f"valid: claim {claim} fails at instant {t}; {cert['algorithm']}, n = {len(before)}"


def _check_invariant(cert, claim: str, configs, t: int) -> str:
    """An algorithm's own invariant (``invariant-NAME``), evaluated by the
    algorithm's declared function (the one piece of the user's code a check needs
    beyond the rule) on the replayed configurations, at ``t``."""
    alg = get_algorithm(resolve_algorithm(cert["algorithm"], cert.get("format")))
    inv = next((i for i in capabilities(alg).invariants if i.claim == claim), None)
    if inv is None:
        raise Invalid(f"{cert['algorithm']} declares no invariant {claim[len('invariant-'):]!r}")
    if inv.holds(Configuration(tuple(configs[t - 1])) if t else None, Configuration(tuple(configs[t]))):
        raise Invalid(f"claim {claim} holds at instant {t}: the trace does not break it")
    return f"valid: claim {claim} ({inv.label}) fails at instant {t}; {cert['algorithm']}, n = {len(configs[0])}"


def certify(cert: Certificate) -> str:
    """The one certifier: ``"valid: ..."`` for a certificate of any model, or
    :class:`Invalid` with the first thing that fails. An execution of instants
    (timing ``ssync``) is replayed instant by instant by :func:`check`, one of
    events by :func:`~gatherlab.claims.certify_async.check_async`."""
    if cert.events is not None:
        return check_async(cert.to_dict())
    return check(cert.to_dict())


def certify_file(path) -> tuple[bool, str]:
    """``gatherlab certify``: ``(True, "valid: ...")`` or ``(False, "invalid:
    ...")`` for a certificate file of any model and format; a file that is not a
    well-formed certificate raises a one-line GatherlabError (exit 2)."""
    try:
        raw = plain(read_json(path, "certificate"), integral)
    except GatherlabError:
        raw = None  # Certificate.load says what is wrong with it
    if isinstance(raw, dict) and raw.get("kind") == "artefact" or (
            isinstance(raw, dict) and "certificate" in raw and "float_trace" in raw):
        raise GatherlabError(f"{path} is a float-versus-exact artefact, not a certificate: "
                             f"check it with `gatherlab artefact {path}`")
    if isinstance(raw, dict):
        named_in_file(raw.get("algorithm"), f"the certificate {path}")  # a plugin runs only with --trust
    unfair = _schedule_first(raw) if form(raw) == "ssync" else None
    if unfair:
        return False, unfair
    # the schema before the replay: a malformed file is exit 2
    cert = Certificate.load(path) if raw is None else Certificate.from_dict(raw, source=str(path))
    try:
        verdict = certify(cert)
    except Invalid as e:
        return False, f"invalid: {e}"
    return True, verdict + _weaker_model(cert.to_dict())


def _weaker_model(cert: dict) -> str:
    """A note for a valid certificate whose model gives the algorithm less multiplicity detection than it
    needs: the execution is real, but outside what the algorithm's claims cover."""
    model = cert.get("model") or {}
    given = model.get("multiplicity")
    try:
        alg = get_algorithm(cert.get("algorithm"))
    except GatherlabError:
        return ""
    if not isinstance(given, str) or given not in ("strong", "weak", "none") or detection_at_least(given, alg.requires):
        return ""
    return (f"; note: its model gives {given} multiplicity detection, less than the {alg.requires} that {alg.name} "
            f"needs, so it is no counterexample to {alg.name}'s claims (they are claimed with {alg.requires} detection)")
