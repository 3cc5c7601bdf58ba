"""The hunt in ASYNC: an adversary that chooses the order of events and where moves
are cut, looking for a broken closure (a gathered state — every robot on one
point, every robot under way headed there — that comes apart).

Each episode starts from one of the hunt's exact start shapes
(:mod:`gatherlab.search.starts`) and plays events (:mod:`gatherlab.engine.asynchrony`)
until every robot is on one point with none under way and 3n more events have
kept them there, or ``max_events``. At
every event a robot is drawn among those that may act (the k-bound honoured):
an idle robot Looks, through a frame of the model's frame policy; a robot under
way moves on, and the adversary prefers to cut its move exactly where its path
crosses an occupied point (so that it stands on a gathering point with a
destination elsewhere), else ends it at its destination, at the σ floor, or at
a random point. A closure break becomes a certificate
(:mod:`gatherlab.claims.certify_async`), checked by the certifier's own replay
before it is kept. Episodes have their own random streams: the same seed and
episode count give the same findings.

Its answer states its volume: "n = 5: 200 random ASYNC episodes of at most 400
events from the hunt's start shapes: no closure break" claims nothing beyond
those episodes.
"""
from __future__ import annotations

import math
import time
from fractions import Fraction

import numpy as np

from ..algorithms.base import capabilities, check_detection, get_algorithm
from ..claims.certify import Invalid
from ..claims.certificate import FORMAT_3
from ..claims.certify_async import check_async
from ..engine.asynchrony import (AsyncState, KBound, Phase, compute, draw_reads, look, look_together, may_end, move,
                                 read_options, well_formed)
from ..errors import GatherlabError
from ..geometry.kernel import ExactKernel, exact_str
from ..model.configuration import Configuration
from ..policies.faults import Crashes, gathers_at_crashes, get_fault_model
from ..policies.schedulers import SCHEDULERS
from ..policies.timing import LC_ATOMIC, Timing
from ..model.visibility import bottleneck2, check_visibility, components, sqrt_up
from .adversary import make_frame, palette
from .against import claims_of
from ..geometry.canonical import canonical
from ..geometry.similarity import apply, compose, inverse, scale2
from .starts import SHAPES, hunt_start, line_starts

K = ExactKernel()
#: the first line's word for an answer no wall budget or interrupt cut (every search's)
COMPLETE = "complete (no budget cut it: every volume below was searched as stated)"
MAX_BITS = 4096  # an episode whose coordinates need more bits than this stops (counted in the volume)


def _bits(p) -> int:
    return max(max(Fraction(x).numerator.bit_length(), Fraction(x).denominator.bit_length()) for x in p)


def _on_path(state: AsyncState, r: int):
    """The fractions of robot r's remaining path at which it would stand on
    another occupied point."""
    ph = state.robots[r]
    q, d = ph.origin, ph.target
    d2 = K.sq_dist(q, d)
    out = []
    if d2 == 0:
        return out
    for i, p in enumerate(state.config.positions):
        if i == r or p == state.config.positions[r] or not K.on_segment(p, q, d):
            continue
        lam = ((p[0] - q[0]) * (d[0] - q[0]) + (p[1] - q[1]) * (d[1] - q[1])) / d2
        if ph.done < lam < 1:
            out.append(lam)
    return sorted(set(out))


def _extended(state: AsyncState, crashed=frozenset()):
    """The state as labelled points, for its canonical form: every robot where
    it is, and for a robot under way also its Look's origin and its destination,
    each labelled with the fraction travelled; a crashed robot is labelled so."""
    pts, labels = [], []
    colours = state.colours or ("",) * len(state.robots)
    for i, (p, ph, c) in enumerate(zip(state.config.positions, state.robots, colours)):
        if ph.moving:  # under way, or computing (split models) with the light it will show
            ph_label = (2, ph.decision.colour or "") if ph.computing else (1, "")
            pts += [p, ph.origin, ph.target]
            labels += [("p", ph_label, ph.done, c), ("o", ph_label, ph.done, c), ("t", ph_label, ph.done, c)]
        else:
            pts.append(p)
            labels.append(("x" if i in crashed else "p", (0, ""), Fraction(0), c))
    return pts, labels


def state_form(state: AsyncState, crashed=frozenset()):
    """``(form, similarity)``: the canonical form of the whole state up to
    similarity (positions, phases, crashed robots) and a similarity mapping it there."""
    return canonical(*_extended(state, crashed))


def state_similarity(a: AsyncState, fa, b: AsyncState, fb, crashed=frozenset()):
    """``(similarity, permutation)`` mapping state ``a`` onto state ``b`` — robot
    i onto robot ``permutation[i]``, position, origin, destination and fraction
    travelled alike — found from their canonical forms ``fa``, ``fb``; or None."""
    if fa[0] != fb[0] or fa[1] is None or fb[1] is None:
        return None
    sim = compose(inverse(fb[1]), fa[1])
    free = list(range(len(b.robots)))
    perm = []
    ca, cb = a.colours or ("",) * len(a.robots), b.colours or ("",) * len(b.robots)
    for i, (p, ph) in enumerate(zip(a.config.positions, a.robots)):
        want = apply(sim, p)
        for j in free:
            q = b.robots[j]
            if b.config.positions[j] == want and q.phase == ph.phase and ca[i] == cb[j] and \
                    (not ph.computing or (ph.decision.colour == q.decision.colour)) and \
                    (i in crashed) == (j in crashed) and (not ph.moving or (
                    q.done == ph.done and apply(sim, ph.origin) == q.origin and apply(sim, ph.target) == q.target)):
                perm.append(j)
                free.remove(j)
                break
        else:
            return None
    return sim, perm


def _maxp(config) -> set:
    m = config.max_multiplicity
    return {p for p, c in config.counts.items() if c == m}


def episode(alg, n: int, rng, *, frames: str = "random", rigid: bool = False, sigma=Fraction(1, 64),
            k: int | None = None, detection: str = "strong", max_events: int = 400,
            claims=("closure",), k_fair: int | None = None, instants: bool = False,
            visibility: Fraction | None = None, crash: int | None = None,
            timing: Timing = LC_ATOMIC, invariants=(), scheduler: str | None = None,
            options: dict | None = None, fault_model: str = "crash") -> tuple[dict | None, int, bool]:
    """One episode: (a certificate of a broken claim, or None; the events played;
    whether it stopped because its numbers grew past :data:`MAX_BITS`).

    ``instants``: SSYNC instants as events (a random set of robots Looks, then each
    ends its move in one event), for the SSYNC claims of luminous robots.
    Luminous robots start with colours drawn from the algorithm's palette (an
    arbitrary start, as the self-stabilizing claims allow).
    ``visibility``: limited visibility V; the start shape is scaled so that its
    visibility graph is connected with its longest needed link just within V.
    ``crash``: f crash faults, drawn by ``fault_model``
    (:mod:`gatherlab.policies.faults`; the default: f robots drawn at random crash
    before events drawn in [0, 4n)), between instants in SSYNC; a planned crash the
    model does not allow yet waits. The claims are of the correct robots.
    ``timing``: the ASYNC model (:class:`~gatherlab.policies.timing.Timing`): in
    the split models a Look leaves the robot computing, and a later event ends
    its Compute and shows its new light (cm-atomic: with its whole move); Looks
    read a light being changed as the model's reads allow (the adversary's
    choice, drawn at random); in cm-atomic and move-atomic every move is one event.
    ``invariants``: the algorithm's own (:class:`~gatherlab.algorithms.base.Invariant`),
    checked after every move (with SSYNC as instants, after every instant, from
    the instant's start).
    ``scheduler``: a registered scheduler's ASYNC side (built with ``options``)
    chooses every event — which robot acts, the reads of its Look, how far a move
    goes; the adversary keeps the start, the frames and the crashes. Each event is
    checked against the model as the engine checks it (a refused one is a one-line
    error naming the event). A loop under a deterministic scheduler is kept only
    where its ``cycle_key()`` repeats too and the relabelling is the identity, so
    that the scheduler repeats the loop for ever; one without ``cycle_key`` is
    searched for safety breaks only."""
    shapes = line_starts(alg)[1] or sorted(SHAPES)
    shape = shapes[int(rng.integers(len(shapes)))]
    start = hunt_start(shape, n, rng)
    if visibility is not None:
        v0 = sqrt_up(bottleneck2(start))
        if v0 > 0:
            start = [(x * visibility / v0, y * visibility / v0) for x, y in start]
    lights = capabilities(alg).palette
    colours0 = [lights[int(i)] for i in rng.integers(len(lights), size=n)] if lights else None
    state = AsyncState.start(Configuration(tuple(start)), colours0)
    queue: list = []
    crashed: set = set()
    # crash faults, as the fault model draws them (none drawn without them: fault-free episodes stay what they were)
    faults = get_fault_model(fault_model)
    crashes = Crashes(faults, faults.episode(crash, n, rng) if crash else {})

    sched = None if scheduler is None else _build(scheduler, n, rng, timing, lights, rigid, options or {})
    if sched is not None:
        sched.crashed = crashed  # the contract: the run keeps the scheduler's crashed set
    deterministic = scheduler is not None and bool(getattr(SCHEDULERS[scheduler], "deterministic", False))
    key_of = getattr(sched, "cycle_key", None) if deterministic else None

    at_crashes = gathers_at_crashes(faults)

    def gath(st) -> bool:
        return st.gathered(K, crashed, at_crashes)

    def together(state, group):
        """The robots of ``group`` look at once; (the new state, a closure certificate or None)."""
        gathered = gath(state)
        specs = [fixed.setdefault(r, frames_of[int(rng.integers(len(frames_of)))]) if frames == "fixed" else
                 frames_of[int(rng.integers(len(frames_of)))] for r in group]
        state = look_together(state, group, [make_frame(state.config.positions[r], sp)
                                             for r, sp in zip(group, specs)], alg, K, detection, visibility)
        events.append({"looks": list(group), "frames": {
            str(r): {"cos": str(sp[0]), "sin": str(sp[1]), "scale": "1", "mirror": bool(sp[2])}
            for r, sp in zip(group, specs)}})
        if gathered and not gath(state):
            return state, _certificate(ctx, events, group[0], "closure")
        return state, None

    def joint(state, group):
        """ASYNC Looks at the same instant (lights): counted by the k bounds, then :func:`together`."""
        for s in group:
            kb.looked(state, s)
        return together(state, group)

    ctx = dict(alg=alg, n=n, bounds={"k": k, **({"k_fair": k_fair} if k_fair is not None else {})}, rigid=rigid,
               sigma=sigma, detection=detection, frames=frames, shape=shape, start=start, colours=colours0,
               instants=instants, visibility=visibility, crash=crash, timing=timing, scheduler=scheduler,
               options=options, fault_model=fault_model)
    kb = KBound(n, k, k_fair)
    # limited visibility: a connected visibility graph must stay connected (for the algorithms that claim it)
    linked = visibility is not None and "connectivity" in claims and components(start, visibility) == 1
    frames_of = palette(frames)
    fixed: dict = {}
    events: list[dict] = []
    one = Fraction(1)
    window = None  # once gathered with nobody under way: 3n more events, closure's test
    loops = "non-gathering" in claims and frames in ("random", "chirality") and not (deterministic and key_of is None)
    seen: dict = {}          # canonical form -> [(event index, state, k-bound counters)]
    last_end = [-1] * n      # the last event at which each robot ended a cycle
    partial: list = []       # events at which a move ended part-way
    gathered_at: list = []   # events before which the state was gathered
    crash_events: list = []  # events that crashed a robot
    watched = state.config   # the configuration the invariants were last checked on
    sigmas = [sigma] * n
    cm_next: int | None = None  # cm-atomic under a scheduler: the robot whose whole move must come next
    ev: tuple = ()
    for _ in range(max_events):
        # crashes, between instants and not inside cm-atomic's one step; each crash is an event, so a crash
        # planned at the next one is due at once
        while crashes and not (instants and queue) and cm_next is None:
            due = crashes.due(len(events), state.config.positions, crashed)
            if not due:
                break
            for r in due:
                crashed.add(r)
                if state.robots[r].moving:  # under way, it stays where it is
                    state = AsyncState(state.config, state.robots[:r] + (Phase(cycles=state.robots[r].cycles),)
                                       + state.robots[r + 1:], state.colours)
                crash_events.append(len(events))
                events.append({"crash": r})
        if len(crashed) == n:
            return None, len(events), False
        # loops: between instants with SSYNC as instants, never inside cm-atomic's one step
        if loops and not (instants and queue) and cm_next is None:
            t = len(events)
            form = state_form(state, crashed)
            if gath(state):
                gathered_at.append(t)
            for t0, old, oform, counts in seen.get(form[0], ()):
                # the loop's scale²: with limited visibility only an isometry repeats (V is fixed), and a
                # move ending part-way only in a loop that does not shrink
                s2 = scale2(compose(inverse(form[1]), oform[1])) if form[1] is not None and oform[1] is not None \
                    else None
                if key_of is not None and (counts[2] is None or counts[2] != key_of()):
                    continue  # a deterministic scheduler must repeat too (a key of None says nothing)
                if t0 <= min(last_end[i] for i in range(n) if i not in crashed) and not any(
                        g >= t0 for g in gathered_at + crash_events) and not (
                        visibility is not None and s2 is not None and s2 != 1) and not (
                        partial and partial[-1] >= t0 and s2 is not None and s2 < 1):
                    found = state_similarity(old, oform, state, form, crashed)
                    if found is not None and key_of is not None and list(found[1]) != list(range(n)):
                        found = None  # (its events are the robots' by name: a relabelled loop is not its repeat)
                    if found is not None and _loop_ok(found, old, counts, state, kb, n, k, frames, t0, partial):
                        return _certificate(ctx, events, None, "non-gathering", loop=(t0, *found)), len(events), False
            seen.setdefault(form[0], []).append((t, state, form, (*kb.counters(), key_of and key_of())))
        if window is None and gath(state) and state.all_idle:
            window = 3 * n
        if window is not None:
            if window == 0:
                return None, len(events), False
            window -= 1
        if instants:
            if not queue:  # the next SSYNC instant: a non-empty random set looks, then each moves once
                correct = [r for r in range(n) if r not in crashed]
                active = [r for r in correct if rng.random() < 0.5] or [correct[int(rng.integers(len(correct)))]]
                queue = [("looks", tuple(active))] + [("end", r) for r in active]
            item = queue.pop(0)
            if item[0] == "looks":  # every one of them at the same snapshot, lights included
                state, found_cert = together(state, item[1])
                if found_cert is not None:
                    return found_cert, len(events), False
                continue
            r = item[1]
        elif sched is not None:  # the scheduler's event; the adversary's frames
            ev = _next(sched, scheduler, state, sigmas, n, len(events), crashed, kb, timing, cm_next, lights, rigid)
            if ev is None:
                return None, len(events), False
            r, cm_next = int(ev[1]) if ev[0] != "looks" else int(ev[1][0]), None
            if ev[0] == "looks":
                state, found_cert = joint(state, tuple(sorted(int(s) for s in ev[1])))
                if found_cert is not None:
                    return found_cert, len(events), False
                continue
        else:
            able = [r for r in range(n) if r not in crashed and (state.robots[r].moving or kb.may_look(state, r))]
            r = able[int(rng.integers(len(able)))]
        gathered = gath(state)
        if sched is None and lights and not instants and timing.joint_looks and not state.robots[r].moving and \
                rng.random() < 0.25:
            # lights: idle robots may look together, each seeing the others' old lights (SSYNC's Look, in ASYNC)
            group = tuple(sorted([r] + [s for s in range(n) if s != r and s not in crashed
                                        and not state.robots[s].moving
                                        and kb.may_look(state, s) and rng.random() < 0.5]))
            if len(group) > 1:
                state, found_cert = joint(state, group)
                if found_cert is not None:
                    return found_cert, len(events), False
                continue
        if not state.robots[r].moving:
            spec = fixed.setdefault(r, frames_of[int(rng.integers(len(frames_of)))]) if frames == "fixed" else \
                frames_of[int(rng.integers(len(frames_of)))]
            kb.looked(state, r)
            # a light being changed: the adversary (or the scheduler) picks what is read
            reads = (dict(ev[2]) if len(ev) > 2 else {}) if sched is not None else draw_reads(
                state, r, lights, timing.reads, rng) if lights and timing.reads != "atomic" else {}
            state = look(state, r, make_frame(state.config.positions[r], spec), alg, K, detection, visibility,
                         split=timing.split, reads=reads)
            events.append({"look": r, "frame": {"cos": str(spec[0]), "sin": str(spec[1]), "scale": "1",
                                                "mirror": bool(spec[2])},
                           **({"reads": {str(s2): c for s2, c in sorted(reads.items())}} if reads else {})})
            if gathered and not gath(state):
                return _certificate(ctx, events, r,
                                "closure"), len(events), False
            continue
        if state.robots[r].computing:  # the end of its Compute: its new light shown (cm-atomic: and its move)
            state = compute(state, r)
            events.append({"compute": r})
            if sched is not None and timing.compute_moves:
                cm_next = r  # its whole move is the scheduler's next event
                continue
            if not timing.compute_moves:
                continue
        ph = state.robots[r]
        d2 = K.sq_dist(ph.origin, ph.target)
        whole = instants or timing.atomic_moves  # every move one event, ending the cycle
        crossing = [] if whole or sched is not None else _on_path(state, r)
        u = rng.random() if sched is None else 0.0
        if sched is not None:  # the scheduler's move (checked by _next against the model)
            lam, end = ev[2], bool(ev[3])
        elif whole and not (rigid or d2 <= sigma * sigma) and u >= 0.5:  # a stop in one event: σ or beyond
            lam = Fraction(int(rng.integers(1, 65)), 64)
            lam = lam if may_end(lam, d2, sigma, K) else one
            end = True
        elif crossing and u < 0.6:
            lam, end = crossing[int(rng.integers(len(crossing)))], False
        elif whole or u < 0.8 or rigid or d2 <= sigma * sigma:
            lam, end = one, True
        else:
            lam = max(ph.done, Fraction(int(rng.integers(1, 65)), 64))
            end = may_end(lam, d2, sigma, K) and rng.random() < 0.5
            if lam == 1:
                end = True
        before = state.config
        state = move(state, r, lam, end, sigma, K)
        if _bits(state.config.positions[r]) > MAX_BITS or (state.robots[r].moving and _bits(ph.target) > MAX_BITS):
            return None, len(events) + 1, True
        events.append({"move": r, "to": exact_str(lam), "end": bool(end)})
        if end:
            last_end[r] = len(events) - 1
            if lam != 1 and d2 != 0:
                partial.append(len(events) - 1)
        if gathered and not gath(state):
            return _certificate(ctx, events, r,
                                "closure"), len(events), False
        if linked and not (instants and queue) and components(state.config.positions, visibility) > 1:
            return _certificate(ctx, events, r, "connectivity"), len(events), False
        if "cas1" in claims:
            mb = _maxp(before)
            if len(mb) == 1 and _maxp(state.config) != mb:
                return _certificate(ctx, events, r,
                                    "cas1"), len(events), False
        if invariants and not (instants and queue):
            for inv in invariants:
                if not inv.holds(watched, state.config):
                    return _certificate(ctx, events, r, inv.claim), len(events), False
            watched = state.config
    return None, len(events), False


def _build(name: str, n: int, rng, timing: Timing, lights, rigid: bool, options: dict):
    """The registered scheduler's ASYNC side for one episode, its stream drawn from the episode's."""
    try:
        return SCHEDULERS[name].create_events(n, np.random.default_rng(int(rng.integers(2 ** 63))), timing=timing,
                                              palette=lights, rigid=rigid, kernel=K, **options)
    except GatherlabError:
        raise
    except Exception as e:  # noqa: BLE001 - a scheduler's code: one line, never a traceback
        raise GatherlabError(f"scheduler {name} raised {type(e).__name__} when built for n = {n}: "
                             f"{str(e)[:120]}") from None


def _next(sched, name: str, state: AsyncState, sigmas, n: int, e: int, crashed, kb: KBound, timing: Timing,
          cm_next, lights, rigid: bool):
    """The scheduler's next event, checked against the model as the engine checks
    a scheduler's event (its form, a robot that may act so, the k bounds, the
    reads its light allows, the one step of cm-atomic, whole moves where the model
    makes them one event, rigid moves): a refused one is a one-line error."""
    try:
        ev = sched.next(state, sigmas, K)
    except GatherlabError as err:
        raise GatherlabError(f"event {e}: scheduler {name}: {err}") from None
    except Exception as err:  # noqa: BLE001 - a scheduler's code: one line, never a traceback
        raise GatherlabError(f"event {e}: scheduler {name} raised {type(err).__name__}: {str(err)[:120]}") from None
    if ev is None:
        return None
    well_formed(ev, n, e, sched)

    def refuse(why: str):
        raise GatherlabError(f"event {e}: scheduler {name} gave {str(ev)[:60]}, which the model refuses: {why}")

    group = tuple(ev[1]) if ev[0] == "looks" else (ev[1],)
    if any(r in crashed for r in group):
        refuse("a crashed robot never acts again")
    if cm_next is not None and not (ev[0] == "move" and ev[1] == cm_next):
        refuse(f"in cm-atomic the end of robot {cm_next}'s Compute and its whole Move are one step")
    if ev[0] in ("look", "looks"):
        if ev[0] == "looks" and not timing.joint_looks:
            refuse(f"robots look at the same instant only in lc-atomic (the model is {timing.model})")
        for r in group:
            if state.robots[r].moving:
                refuse(f"robot {r} is in a cycle (it looks only when idle)")
            if not kb.may_look(state, r):
                refuse(f"robot {r}'s Look breaks the k bounds")
        if len(ev) > 2:
            reads = ev[2]
            if not isinstance(reads, dict):
                refuse("a Look's reads are a dict robot -> colour")
            for s2, c in reads.items():
                if s2 == ev[1] or not 0 <= s2 < n or c not in read_options(state, s2, lights or (), timing.reads):
                    refuse(f"robot {s2}'s light cannot read as {str(c)[:30]!r} with {timing.reads} reads")
        return ev
    r, ph = ev[1], state.robots[ev[1]]
    if ev[0] == "compute":
        if not (timing.split and ph.computing):
            refuse(f"robot {r} is not computing" if timing.split else
                   f"a Compute ends at its Look in {timing.model}")
        return ev
    lam = ev[2]
    if isinstance(lam, bool) or not isinstance(lam, (int, Fraction, np.integer)):
        refuse("an exact move's fraction is a whole number or a Fraction")
    if not ph.moving or ph.computing:
        refuse(f"robot {r} is not under way" if not ph.moving else f"robot {r}'s Compute has not ended")
    d2 = K.sq_dist(ph.origin, ph.target)
    if timing.atomic_moves and (ph.done != 0 or not ev[3]):
        refuse(f"in {timing.model} a Move is one event, from the start of its path to its end")
    if rigid and bool(ev[3]) and lam != 1 and d2 != 0:
        refuse("with rigid moves a move ends only at its destination")
    return ev


def _loop_ok(found, old, counts, state, kb, n, k, frames, t0, partial) -> bool:
    """What the certifier checks beyond the similarity of the two states: no
    reflection under chirality, the bounds' counters carried over, and moves
    ending part-way only in a loop that does not shrink."""
    sim, perm = found
    if frames == "chirality" and sim[1]:
        return False
    starts, since = counts[0], counts[1]
    if k is not None and any(old.robots[r].moving and any(starts[r][s] != kb.starts[perm[r]][perm[s]]
                                                          for s in range(n)) for r in range(n)):
        return False
    if kb.k_fair is not None and any(since[r][s] != kb.since[perm[r]][perm[s]] for r in range(n) for s in range(n)):
        return False
    return not (scale2(sim) < 1 and any(i >= t0 for i in partial))


def _certificate(ctx: dict, events, r, claim, loop=None) -> dict:
    """The certificate of what an episode found; ``ctx`` is the episode's model
    and start."""
    body = {k: v for k, v in ctx.items() if k not in ("colours", "instants", "visibility", "crash", "timing",
                                                      "scheduler", "options", "fault_model")}
    cert = _certificate_body(**body, events=events, r=r, claim=claim, loop=loop)
    if ctx["colours"] is not None:
        cert["colours"] = list(ctx["colours"])
    if ctx["instants"]:
        cert["model"]["instants"] = True
    cert["model"].update(ctx["timing"].to_dict())
    if ctx["visibility"] is not None:
        cert["model"]["visibility"] = exact_str(ctx["visibility"])
    if ctx["crash"]:
        cert["model"]["crash"] = ctx["crash"]
        if ctx["fault_model"] != "crash":
            cert["model"]["fault_model"] = ctx["fault_model"]
    if ctx["scheduler"] is not None:  # the scheduler that chose the events, with the options it was built with
        cert["model"]["scheduler"] = ctx["scheduler"]
        if ctx["options"]:
            cert["model"]["scheduler_options"] = dict(ctx["options"])
    return cert


def _certificate_body(alg, n, bounds, rigid, sigma, detection, frames, shape, start, events, r, claim,
                      loop=None) -> dict:
    if claim == "non-gathering":
        t0, sim, perm = loop
        z, reflect, w = sim
        return {"format": FORMAT_3, "kind": "non-gathering", "claim": "non-gathering", "algorithm": alg.name,
                "n": n, "model": {"timing": "async", **bounds, "movement": "rigid" if rigid else "non-rigid",
                                  "sigma": [exact_str(sigma)] * n, "multiplicity": detection, "frames": frames},
                "start_shape": shape, "initial": [[exact_str(x), exact_str(y)] for x, y in start],
                "events": list(events), "loop_start": t0, "permutation": perm,
                "similarity": {"z": [exact_str(z[0]), exact_str(z[1])], "w": [exact_str(w[0]), exact_str(w[1])],
                               "reflect": bool(reflect)}, "scale_squared": exact_str(scale2(sim)),
                "detail": f"the state after the {len(events)} events (positions and moves under way) is similar to "
                          f"the state before event {t0}: the loop repeats forever and never gathers"}
    if claim == "cas1":
        detail = f"robot {r}'s move, on the snapshot of its Look, ends the unique maximal point"
    elif claim == "connectivity":
        detail = f"robot {r}'s move splits the connected visibility graph"
    elif claim.startswith("invariant-"):
        detail = f"robot {r}'s move breaks the algorithm's invariant {claim[len('invariant-'):]}"
    else:
        looked = "look" in events[-1] or "looks" in events[-1]
        detail = f"robot {r} {'looks and heads away from' if looked else 'leaves'} the gathering point"
    return {"format": FORMAT_3, "kind": "safety", "claim": claim, "algorithm": alg.name, "n": n,
            "model": {"timing": "async", **bounds, "movement": "rigid" if rigid else "non-rigid",
                      "sigma": [exact_str(sigma)] * n, "multiplicity": detection, "frames": frames},
            "start_shape": shape, "initial": [[exact_str(x), exact_str(y)] for x, y in start],
            "events": events, "instant": len(events) - 1, "detail": detail}


def _count(v: dict) -> str:
    return str(v["episodes"]) if v["episodes_run"] == v["episodes"] else f"{v['episodes_run']} (of {v['episodes']})"


class AsyncHunt:
    """Random ASYNC episodes for each n; see the module docstring."""

    def __init__(self, algorithm, ns, *, episodes: int = 200, seed: int = 0, k: int | None = None,
                 frames: str = "random", movement: str = "non-rigid", max_events: int = 400,
                 k_fair: int | None = None, instants: bool = False, multiplicity: str = "strong",
                 visibility=None, crash: int | None = None, async_model: str = "lc-atomic", reads: str = "atomic",
                 scheduler: str | None = None, fairness_bound: int | None = None, fault_model: str | None = None,
                 budget: float | None = None, deadline: float | None = None):
        self.alg = get_algorithm(algorithm)
        # the wall budget (seconds, or an absolute deadline from a hunt that runs this one) is an
        # outer guard: the volume is the episodes, and an answer the budget cut says so
        if budget is not None and (isinstance(budget, bool) or not isinstance(budget, (int, float))
                                   or not 0 < budget < math.inf):
            raise GatherlabError(f"--budget must be a finite number of seconds > 0, got {budget!r}")
        self.budget, self.deadline = budget, deadline
        self.timing = Timing(async_model, reads)
        if reads != "atomic" and not capabilities(self.alg).luminous:
            raise GatherlabError(f"--reads {reads} are of lights, and {self.alg.name} has none")
        if instants and self.timing != LC_ATOMIC:
            raise GatherlabError("--async-model and --reads are ASYNC models; SSYNC instants have their own")
        if capabilities(self.alg).float_only:
            raise GatherlabError(f"{self.alg.name} runs in float arithmetic only, and the hunt is exact (its "
                                 f"certificates are proofs): search it with random runs (gatherlab run --seed ...)")
        self.visibility = None if visibility is None else check_visibility(visibility)
        if capabilities(self.alg).needs_visibility and self.visibility is None:
            raise GatherlabError(f"{self.alg.name} is an algorithm of limited visibility: give the radius "
                                 f"(--visibility V)")
        check_detection(self.alg, multiplicity, False)
        self.detection = multiplicity
        self.ns = list(ns)
        if movement not in ("rigid", "non-rigid"):
            raise GatherlabError(f"--movement for the hunt is non-rigid or rigid, got {movement!r}")
        if frames not in ("random", "chirality", "global", "fixed"):
            raise GatherlabError(f"unknown frame policy {frames!r}")
        for name, v, low in (("--episodes", episodes, 1), ("--max-events", max_events, 1)):
            if isinstance(v, bool) or not isinstance(v, int) or v < low:
                raise GatherlabError(f"{name} must be a whole number >= {low}, got {v!r}")
        KBound(2, k, k_fair)  # checks k and k_fair
        # Algorithm 1's Lemma cas1 for it and the algorithms on its rules; closure for all
        self.invariants = capabilities(self.alg).invariants  # the algorithm's own, watched after every move
        self.claims = ("closure", "non-gathering") + (("cas1",) if "cas1" in claims_of(self.alg) else ()) + (
            ("connectivity",) if self.visibility is not None and capabilities(self.alg).keeps_connectivity
            else ()) + tuple(inv.claim for inv in self.invariants)
        self.episodes, self.seed, self.k, self.frames = episodes, seed, k, frames
        self.rigid, self.max_events, self.k_fair = movement == "rigid", max_events, k_fair
        if instants and (k is not None or k_fair is not None):
            raise GatherlabError("--k and --k-fair are ASYNC bounds; SSYNC instants have none")
        self.instants = instants
        if crash is not None:
            if isinstance(crash, bool) or not isinstance(crash, int) or crash < 1:
                raise GatherlabError(f"--crash must be a whole number of crash faults >= 1, got {crash!r}")
            if crash > min(self.ns) - 2:
                raise GatherlabError(f"--crash {crash}: at least two robots must stay correct (f <= n - 2; with one "
                                     f"correct robot, gathering is about that robot alone), and n can be "
                                     f"{min(self.ns)}")
            if k is not None or k_fair is not None:
                raise GatherlabError("--crash with --k or --k-fair is not searched (a crashed robot's cycle never "
                                     "ends, which the bounds would have to wait for)")
            self.claims = tuple(c for c in self.claims if c != "cas1")  # Algorithm 1's lemma is fault-free
        self.crash = crash
        if fault_model is not None and crash is None:
            raise GatherlabError("--fault-model applies to crash faults: give --crash f")
        self.fault_model = fault_model or "crash"
        get_fault_model(self.fault_model)  # a known one
        self.unlooped = False
        self.scheduler, self.options = scheduler, self._scheduler_options(scheduler, k, k_fair, fairness_bound)
        if self.visibility is not None:  # Lemma cas1 is a claim of robots that see everything
            self.claims = tuple(c for c in self.claims if c != "cas1")

    def _scheduler_options(self, name, k, k_fair, fairness_bound) -> dict:
        """The options a registered scheduler's ASYNC side is built with: the hunt's
        --k, --k-fair and --fairness-bound, each only for a scheduler that reads it."""
        given = {"k": k, "k_fair": k_fair, "fairness_bound": fairness_bound}
        if name is None:
            if fairness_bound is not None:
                raise GatherlabError("--fairness-bound in this hunt is an option of --scheduler with --timing async "
                                     "(the hunt's own adversary keeps no bound: its loops are fair by their cycles)")
            return {}
        if self.instants:
            raise GatherlabError("--scheduler in this hunt chooses ASYNC events; SSYNC instants of luminous robots, "
                                 "limited visibility or crash faults are drawn by the hunt (give --timing async)")
        if name not in SCHEDULERS:
            raise GatherlabError(f"unknown scheduler {name!r} (gatherlab schedulers lists them)")
        cls = SCHEDULERS[name]
        if "async" not in cls.timings:
            raise GatherlabError(f"scheduler {name} has no ASYNC side (its timings: {', '.join(cls.timings)})")
        takes = tuple(getattr(cls, "event_options", ()))
        for opt, v in given.items():
            if v is not None and opt not in takes:
                raise GatherlabError(f"--{opt.replace('_', '-')} is not an ASYNC option of scheduler {name} (it "
                                     f"takes {', '.join(takes) or 'none'})")
        if "events" in takes:
            raise GatherlabError(f"scheduler {name} replays given events: certify or replay them instead of "
                                 f"hunting")
        options = {o: v for o, v in given.items() if v is not None}
        check = getattr(cls, "check_events", None)
        if check is not None:
            for n in self.ns:
                check(n, **options)
        probe = _build(name, self.ns[0], np.random.default_rng(0), self.timing, capabilities(self.alg).palette,
                       self.rigid, options)
        if getattr(cls, "deterministic", False) and getattr(probe, "cycle_key", None) is None:
            # its loops could not be shown to be its schedule for ever: safety breaks only
            self.claims = tuple(c for c in self.claims if c != "non-gathering")
            self.unlooped = True
        return options

    def run(self) -> dict:
        found: dict = {}
        volume = []
        deadline = min(math.inf if self.budget is None else time.time() + self.budget,
                       math.inf if self.deadline is None else self.deadline)
        for n in self.ns:
            events = too_large = run = 0
            for ep in range(self.episodes):
                if time.time() > deadline:
                    break
                run += 1
                rng = np.random.default_rng(np.random.SeedSequence(self.seed, spawn_key=(n, ep)))
                cert, played, large = episode(self.alg, n, rng, frames=self.frames, rigid=self.rigid, k=self.k,
                                       max_events=self.max_events, claims=self.claims, k_fair=self.k_fair,
                                       instants=self.instants, detection=self.detection,
                                       visibility=self.visibility, crash=self.crash, timing=self.timing,
                                       invariants=self.invariants, scheduler=self.scheduler, options=self.options,
                                       fault_model=self.fault_model)
                events += played
                too_large += large
                if cert is not None and (cert["claim"], n) not in found:
                    try:
                        cert["verdict"] = check_async(cert)
                    except Invalid as e:  # the search's own replay and the certifier's disagree: a bug
                        raise RuntimeError(f"the ASYNC hunt wrote a certificate the certifier rejects: {e}") from e
                    cert["episode"] = ep
                    found[(cert["claim"], n)] = cert
            volume.append({"n": n, "episodes": self.episodes, "episodes_run": run, "events": events,
                           "max_events": self.max_events,
                           "too_large": too_large,
                           "found": sorted(c for c, m in found if m == n)})
        names = {"closure": "closure", "non-gathering": "loops up to similarity", "cas1": "Lemma cas1",
                 "connectivity": "connectivity of the visibility graph",
                 **{inv.claim: f"invariant {inv.name}" for inv in self.invariants}}
        if self.visibility is not None:
            names["non-gathering"] = "loops up to isometry"
        watched = ", ".join(names[c] for c in self.claims)
        said = {c: "a loop that never gathers (certificate)" if c == "non-gathering" else
                f"{names[c]} broken (certificate)" for c in self.claims}
        t = self.timing
        kind = "SSYNC episodes (instants played as events)" if self.instants else f"ASYNC episodes ({t.words})" + (
            "" if self.scheduler is None else f" whose events scheduler {self.scheduler} chooses" + (
                f" ({', '.join(f'{o} = {v}' for o, v in self.options.items())})" if self.options else "") + (
                " (no loops searched: a deterministic scheduler without cycle_key() cannot be shown to repeat one)"
                if self.unlooped else ""))
        lit = (" with random initial lights" if capabilities(self.alg).luminous else "") + (
            f" with visibility V = {exact_str(self.visibility)} (each start scaled so that its visibility graph is "
            f"connected, its longest needed link just within V)" if self.visibility is not None else "") + (
            (f" with {self.crash} crash fault(s) (robots and events drawn at random; the claims are of the correct "
             f"robots)" if self.fault_model == "crash" else f" with {self.crash} crash fault(s) of fault model "
             f"{self.fault_model} (drawn at random, each when the model allows it; the claims are of the correct "
             f"robots)") if self.crash else "")
        words = [f"n = {v['n']}: {_count(v)} random {kind}{lit} of at most {v['max_events']} events "
                 f"({v['events']} in all) from the hunt's start shapes, "
                 f"{'k = ' + str(self.k) + ', ' if self.k else ''}"
                 f"{'k-fair with k = ' + str(self.k_fair) + ', ' if self.k_fair else ''}{'rigid' if self.rigid else 'non-rigid'} moves, "
                 f"{self.frames} frames, {'' if self.detection == 'strong' else self.detection + ' multiplicity, '}"
                 f"{watched} watched: "
                 + (", ".join(said[c] for c in v["found"]) if v["found"] else
                    "nothing broken (nothing is claimed beyond these episodes)")
                 + ("" if v["episodes_run"] == v["episodes"] else
                    f"; the wall budget ran out after {v['episodes_run']} of the {v['episodes']} episodes")
                 + (f"; {v['too_large']} of the episodes stopped early, their numbers past {MAX_BITS} bits"
                    if v["too_large"] else "")
                 for v in volume]
        short = [f"n = {v['n']}: {v['episodes_run']} of {v['episodes']} episodes" for v in volume
                 if v["episodes_run"] < v["episodes"]]
        complete = not short
        head = (f"hunt: {self.alg.name}, seed {self.seed}: {COMPLETE}" if complete
                else f"hunt: {self.alg.name}, seed {self.seed}: INCOMPLETE ("
                     f"{'the wall budget' if self.budget is None else f'the --budget of {self.budget:g} s'} ran out): "
                     f"{'; '.join(short)}; run it again without --budget (or with a larger one)")
        return {"algorithm": self.alg.name, "timing": "ssync" if self.instants else "async",
                "complete": complete, "head": head, "budget_seconds": self.budget,
                "cut": None if complete else {
                    "by": f"the --budget of {self.budget:g} s ran out" if self.budget is not None else
                          "the wall budget ran out", "incomplete": short,
                    "to_complete": "run it again without --budget (or with a larger one)"},
                **({} if self.instants else {"async_model": t.model, "reads": t.reads}),
                **({} if self.scheduler is None else {"scheduler": self.scheduler, "scheduler_options": self.options}),
                "seed": self.seed, "claims": list(self.claims),
                "volume": volume, "words": words, "found": {f"{c}-n{n}": cert for (c, n), cert in found.items()}}
