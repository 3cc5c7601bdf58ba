"""The exhaustive search of the event model: every start of a stated class, every
event order of an ASYNC timing model, every tie outcome, every read of a light
being changed, every crash, and moves cut at the points of a stated finite set —
breadth-first over the states of the event core, each state once up to
similarity (up to isometry when σ or a visibility radius fixes a scale).

A **state** is the event core's (:class:`~gatherlab.engine.asynchrony.AsyncState`):
every robot's position, its phase (idle; computing, with the light its Compute
will show; under way, with its Look's origin, its destination and the exact
fraction travelled), the lights, and the crashed robots. Its key is the canonical
form of all of that as labelled points (:func:`~gatherlab.search.async_hunt.state_form`'s
construction), hashed: the store keeps 16 bytes a state, its parent and the event
that reached it; the full state only for the frontier being expanded (any other
is rebuilt by replaying its path from its start when a certificate needs it).

The **events** of a state, for each correct robot: idle, a Look in every frame of
the frame policy's palette (and with lights, every read the model allows of a
light being changed; in lc-atomic with lights also every group of idle robots
looking at the same instant); computing (split models), the end of its Compute
(cm-atomic: with its whole move); under way, a move to every cut point ahead
(``whole``, ``1/2`` or any fraction p/q, ``sigma`` the σ floor, ``occupied``
every occupied point of the path) — ending there where the model lets a move end
(rigid: only at its destination; non-rigid: after σ), and, except where Moves are
one event, also stopping there without ending (seen mid-path); with ``crash`` f,
every correct robot may crash at any event while fewer than f have. Under
``k`` (k-ASYNC) or ``k_fair`` (k-fair) each robot's counters are part of the
state (:meth:`Model.advance`, as the certifier counts) and a Look they forbid is
not an event. With
``instants`` ("ssync", "fsync") the transitions are SSYNC (FSYNC) instants of the
same events instead: a non-empty set of robots (every correct robot) looks at one
snapshot, then each moves once to a cut where it may end and ends its cycle.

**Safety** claims (closure; Lemma cas1 for Algorithm 1 and its kin; connectivity
with limited visibility where claimed; the algorithm's own invariants) are checked
on every transition expanded. **Loops**: a non-gathering execution is a cycle of
the state graph through states that are not gathered in which every robot ends a
cycle. The robots are named in the state key (a similarity identifies two states
only if it maps each robot onto itself), so a cycle of the graph is a loop of the
robots by name: the search finds the strongly connected components of the
explored graph without its gathered states, a component is fair exactly when its
edges end the cycle of every correct robot, and a closed walk through one such
edge of each robot (or a shorter fair cycle) is replayed from a concrete state
and written as the lasso certificate ``certify`` replays. Every certificate is
re-checked by the independent certifier before it is reported.

The answer states its volume: the starts, the model, the cuts, the states, and
the depth to which it is complete ("every depth" when no new state was left).
"""
from __future__ import annotations

import hashlib
import itertools
import math
import time
from collections import deque
from fractions import Fraction
from typing import Any

from ..algorithms.base import Plugin, capabilities, check_detection, get_algorithm
from ..claims.certify import Invalid
from ..claims.certify_async import check_async
from ..engine.asynchrony import AsyncState, KBound, Phase, compute, look, look_together, may_end, move, read_options
from ..errors import GatherlabError
from ..guard import Timeout
from ..geometry.kernel import exact_str
from ..inputs import parse_number
from ..model.configuration import Configuration
from ..model.visibility import bottleneck2, check_visibility, components, sqrt_up
from ..policies.movement import sigma_lambda
from ..policies.timing import Timing
from .adversary import fraction_on, make_frame, palette
from .against import claims_of
from .async_hunt import COMPLETE, K, MAX_BITS, _bits, _certificate, _extended, _maxp
from ..geometry.canonical import canonical, state_key
from ..geometry.similarity import compose, inverse
from .pools import MAX_JOBS, DaskPool, ProcessPool, check_executor
from .starts import line_starts
from .systematic import grid_starts, parse_starts, starts_shape, starts_words

#: the cut tokens (module docstring)
#: the start colours searched: every assignment of the lights, or every colour on
#: every robot at once (spin-light's QUASISS starts)
START_COLOURS = ("every", "same")
CUT_WORDS = {"whole": "whole moves", "sigma": "the σ floor", "occupied": "every occupied point of the path"}
DEFAULT_CUTS = {"rigid": ("1/2", "whole"), "non-rigid": ("sigma", "1/2", "whole")}
#: what one stored state costs, counted (not measured): a 16-byte digest in the index, its
#: parent, depth and event, and its out-edges (8 bytes each, counted separately)
STATE_BYTES = 160
EDGE_BYTES = 8


def parse_cuts(text, rigid: bool) -> tuple:
    """``"sigma,1/2,whole"`` as a tuple of cut tokens (Fractions for p/q); ``whole`` is always one."""
    if text is None:
        return tuple(Fraction(c) if "/" in c else c for c in DEFAULT_CUTS["rigid" if rigid else "non-rigid"])
    if not isinstance(text, str) or len(text) > 200:
        raise GatherlabError(f"--cuts is a list such as sigma,1/2,whole, got {str(text)[:40]!r}")
    out: list = []
    for tok in (t.strip() for t in text.split(",")):
        if tok in CUT_WORDS:
            out.append(tok)
            continue
        try:
            f = Fraction(tok)
        except (ValueError, ZeroDivisionError):
            raise GatherlabError(f"--cuts: {tok[:20]!r} is not whole, sigma, occupied or a fraction p/q in (0, 1)"
                                 ) from None
        if not 0 < f < 1 or "/" not in tok:
            raise GatherlabError(f"--cuts: a fraction of the path is p/q strictly between 0 and 1, got {tok[:20]!r}")
        out.append(f)
    if "whole" not in out:
        out.append("whole")  # every move may reach its destination
    return tuple(dict.fromkeys(out))


def cuts_words(cuts) -> str:
    return "{" + ", ".join(exact_str(c) if isinstance(c, Fraction) else ("σ" if c == "sigma" else c)
                           for c in cuts) + "}"


def _digest(key) -> bytes:
    """16 bytes of a key's value (its repr: ints, strings and Fractions print the same
    whatever the objects' identity, unlike a pickle's back-references)."""
    return hashlib.blake2b(repr(key).encode(), digest_size=16).digest()


def _frame_json(spec) -> dict:
    return {"cos": str(spec[0]), "sin": str(spec[1]), "scale": "1", "mirror": bool(spec[2])}


class Model:
    """The searched model: what :func:`successors` needs (picklable, for workers)."""

    def __init__(self, alg, n, timing: Timing, rigid: bool, cuts, frames: str, sigma, detection: str,
                 visibility, crash: int | None, claims, invariants, instants: str | None = None,
                 k: int | None = None, k_fair: int | None = None):
        self.alg_name, self.n, self.timing, self.rigid, self.cuts = alg.name, n, timing, rigid, cuts
        self.instants = instants  # None: ASYNC events; "ssync" or "fsync": instants of events
        self.frames, self.sigma, self.detection, self.visibility, self.crash = frames, sigma, detection, visibility, crash
        self.claims, self.invariants = claims, invariants
        self.k, self.k_fair = k, k_fair  # k-ASYNC, k-fair: their counters are part of the state
        self.palette = palette(frames)
        self.lights = capabilities(alg).palette
        self.invariant = capabilities(alg).frame_invariant
        # partial moves and V fix a scale: states are identified up to isometry then
        # a scale matters when a move may end part-way (σ) or stop at the σ point, or with V;
        # rigid moves stopped (not ended) at fractions of their path are scale-free
        scaled = visibility is not None or "sigma" in cuts or (not rigid and set(cuts) != {"whole"})
        self.identify = ("isometry" if scaled else "similarity") if self.invariant else "exact"
        self._alg = alg

    def __getstate__(self):
        d = dict(self.__dict__)
        d["_alg"] = None
        return d

    @property
    def alg(self):
        if self._alg is None:
            self._alg = get_algorithm(self.alg_name)
        return self._alg

    def counted(self) -> bool:
        return self.k is not None or self.k_fair is not None

    def start_counts(self):
        """The bounds' counters at the start (None under no bound)."""
        if not self.counted():
            return None
        zero = ((0,) * self.n,) * self.n
        return zero, zero

    def may_look(self, kc, moving, r: int) -> bool:
        """Whether robot r may Look under the bounds (the certifier's rule): no
        robot q under way has seen k starts of r in its cycle, none k_fair Looks
        of r since its own last Look."""
        if kc is None:
            return True
        starts, since = kc
        return not any(q != r and ((self.k is not None and moving[q] and starts[q][r] >= self.k)
                                   or (self.k_fair is not None and since[q][r] >= self.k_fair))
                       for q in range(self.n))

    def advance(self, kc, before: AsyncState, rec):
        """The counters after the event(s) ``rec`` from state ``before``: a Look by
        r counts a start of r in the cycle of every robot under way and a Look of r
        for every other robot, and clears r's own; a cycle's end (or a crash)
        clears the row of the robot whose cycle it was (it counts nothing idle)."""
        if kc is None:
            return None
        starts, since = [list(row) for row in kc[0]], [list(row) for row in kc[1]]
        moving = [ph.moving for ph in before.robots]
        n = self.n
        for ev in _flat(rec):
            looked = ev["looks"] if "looks" in ev else [ev["look"]] if "look" in ev else []
            for r in looked:
                for q in range(n):
                    if q != r:
                        starts[q][r] += moving[q]
                        since[q][r] += 1
                starts[r], since[r] = [0] * n, [0] * n
                moving[r] = True
            if ev.get("end") or "crash" in ev:
                r = ev.get("move", ev.get("crash"))
                moving[r] = False
                starts[r] = [0] * n
        if self.k is None:
            starts = [[0] * n for _ in range(n)]
        if self.k_fair is None:
            since = [[0] * n for _ in range(n)]
        return tuple(map(tuple, starts)), tuple(map(tuple, since))

    def key(self, state: AsyncState, crashed, kc=None) -> bytes:
        """The state's key: its canonical form with every point labelled by its
        robot's name too (a similarity identifies two states only if it maps each
        robot onto itself, so that a cycle of the graph is a loop of the robots by
        name and its fairness can be read off its edges), hashed."""
        pts, labels = _named(state, crashed)
        if kc is not None:  # each robot's counters, by name
            labels = [(*lab, kc[0][lab[0]], kc[1][lab[0]]) for lab in labels]
        if self.identify == "exact":
            return _digest((tuple(pts), tuple(labels)))
        if len(set(pts)) == 1:  # every robot on one point, nobody headed elsewhere: the labels are the state
            return _digest(("one point", tuple(sorted(labels))))
        return _digest(state_key(pts, labels, isometry=self.identify == "isometry"))

    def gathered(self, state: AsyncState, crashed) -> bool:
        return state.gathered(K, crashed)

    # -- the events of one state -----------------------------------------------------
    def stops(self, state: AsyncState, r: int) -> list[tuple[Fraction, bool]]:
        """(λ, end) of every move robot r (under way) may make now."""
        ph = state.robots[r]
        q, d = ph.origin, ph.target
        assert q is not None and d is not None  # under way
        one = Fraction(1)
        if q == d:
            return [(one, True)]
        d2 = K.sq_dist(q, d)
        lams: set = {one}
        for c in self.cuts:
            if c == "sigma":
                lams.add(sigma_lambda(d2, self.sigma, K))
            elif c == "occupied":
                for p in state.config.counts:
                    t = fraction_on(p, q, d) if p not in (q, d) else None
                    if t is not None:
                        lams.add(t)
            elif isinstance(c, Fraction):
                lams.add(c)
        out = []
        for lam in sorted(x for x in lams if x > ph.done):
            if self.timing.atomic_moves and ph.done != 0:
                continue
            if lam == 1:
                out.append((one, True))
                continue
            if not self.rigid and may_end(lam, d2, self.sigma, K):
                out.append((lam, True))
            if not self.timing.atomic_moves:
                out.append((lam, False))  # stopped there, seen mid-path, the move going on later
        return out

    def read_choices(self, state: AsyncState, r: int) -> list[dict]:
        """Every reads dict robot r's Look may take (lights being changed)."""
        if not self.lights or self.timing.reads == "atomic":
            return [{}]
        opts = []
        for s in range(len(state.robots)):
            o = read_options(state, s, self.lights, self.timing.reads) if s != r else ()
            if len(o) > 1:
                opts.append([(s, c) for c in o])
        shown = state.colours or ()
        return [{s: c for s, c in combo if c != shown[s]} for combo in itertools.product(*opts)] or [{}]

    def successors(self, state: AsyncState, crashed: frozenset, kinds=None, every: bool = False, kc=None):
        """Every (event record, new state, new crashed set, key, robots whose
        cycle it ends, kinds of its events, new counters) of the state with the
        bounds' counters ``kc``, one per distinct new state (the first event, in a
        fixed order, that reaches it; the robots are those of every event that
        reaches it), or with ``every`` one per event; ``kinds``: only events of
        these kinds (look, looks, compute, move, crash)."""
        kinds = kinds or ("look", "looks", "compute", "move", "crash")
        c = _Collect(self, every, state, kc)
        moving = [ph.moving for ph in state.robots]
        if self.instants:
            return self._instants(state, crashed, c)
        add = c.add

        n, alg = self.n, self.alg
        joint = bool(self.lights and self.timing.joint_looks and "looks" in kinds)
        single: dict[int, list] = {}  # idle robot -> its distinct Looks (frame, phase, light) for joint Looks
        for r in range(n):
            if r in crashed:
                continue
            ph = state.robots[r]
            if not ph.moving:
                if ("look" not in kinds and not joint) or not self.may_look(kc, moving, r):
                    continue
                mine: dict = {}
                for spec in self.palette:
                    for reads in self.read_choices(state, r):
                        st = look(state, r, make_frame(state.config.positions[r], spec), alg, K, self.detection,
                                  self.visibility, split=self.timing.split, reads=reads)
                        rec = {"look": r, "frame": _frame_json(spec),
                               **({"reads": {str(s): c for s, c in sorted(reads.items())}} if reads else {})}
                        if "look" in kinds:
                            add(rec, st, crashed)
                        if not reads:
                            mine.setdefault((st.robots[r], st.colours and st.colours[r]), spec)
                single[r] = [(spec, phase, colour) for (phase, colour), spec in mine.items()]
            elif "compute" not in kinds and "move" not in kinds:
                continue
            elif ph.computing:
                st = compute(state, r)
                if self.timing.compute_moves:  # its whole move is the same step
                    for lam, end in self.stops(st, r):
                        if end:
                            add([{"compute": r}, {"move": r, "to": exact_str(lam), "end": True}],
                                move(st, r, lam, True, self.sigma, K), crashed)
                else:
                    add({"compute": r}, st, crashed)
            else:
                for lam, end in self.stops(state, r):
                    add({"move": r, "to": exact_str(lam), "end": end}, move(state, r, lam, end, self.sigma, K),
                        crashed)
        if joint:  # idle robots looking at the same instant: one snapshot, each its own frame
            idle = sorted(single)
            for size in range(2, len(idle) + 1):
                for group in itertools.combinations(idle, size):
                    if kc is not None and not self._may_look_together(kc, state, group):
                        continue
                    for choice in itertools.product(*(single[r] for r in group)):
                        add(*_joint(state, group, choice), crashed)
        if self.crash and len(crashed) < self.crash and "crash" in kinds:  # any correct robot, at any event
            for r in range(n):
                if r in crashed:
                    continue
                st = state
                if st.robots[r].moving:  # under way, it stays where it is
                    st = AsyncState(st.config, st.robots[:r] + (Phase(cycles=st.robots[r].cycles),)
                                    + st.robots[r + 1:], st.colours)
                add({"crash": r}, st, crashed | {r})
        return c.result()

    def _may_look_together(self, kc, state: AsyncState, group) -> bool:
        """Whether the robots of ``group`` may look at one instant under the
        bounds: one after the other, as the certifier counts a joint Look."""
        moving = [ph.moving for ph in state.robots]
        for r in group:
            if not self.may_look(kc, moving, r):
                return False
            kc = self.advance(kc, state, {"looks": [r]})
            moving[r] = True
        return True

    def _instants(self, state: AsyncState, crashed: frozenset, c: "_Collect") -> list:
        """Every SSYNC instant (FSYNC: of every correct robot) from a state between
        instants: the robots of a non-empty set look at one snapshot, each in every
        frame of the palette, then each moves once to a cut where it may end, and
        ends its cycle (the certificate's events: one Looks, then the moves)."""
        alg, n = self.alg, self.n
        correct = [r for r in range(n) if r not in crashed]
        options: dict[int, list] = {}
        for r in correct:
            mine: dict = {}
            for spec in self.palette:
                st = look(state, r, make_frame(state.config.positions[r], spec), alg, K, self.detection,
                          self.visibility)
                mine.setdefault((st.robots[r], st.colours and st.colours[r]), spec)
            options[r] = [(spec, phase, colour) for (phase, colour), spec in mine.items()]
        groups = [tuple(correct)] if self.instants == "fsync" else [
            g for size in range(1, len(correct) + 1) for g in itertools.combinations(correct, size)]
        for group in groups:
            for choice in itertools.product(*(options[r] for r in group)):
                head, looked = _joint(state, group, choice)
                stops = [[(lam, True) for lam, end in self.stops(looked, r) if end] for r in group]
                for cut in itertools.product(*stops):
                    st = looked
                    rec: list[dict] = [head]
                    for r, (lam, _) in zip(group, cut):
                        st = move(st, r, lam, True, self.sigma, K)
                        rec.append({"move": r, "to": exact_str(lam), "end": True})
                    c.add(rec, st, crashed)
        if self.crash and len(crashed) < self.crash:  # between instants
            for r in correct:
                c.add({"crash": r}, state, crashed | {r})
        return c.result()

    def broken(self, before: AsyncState, rec, after: AsyncState, crashed, linked: bool) -> list[str]:
        """The safety claims a transition breaks."""
        out = []
        if "closure" in self.claims and self.gathered(before, crashed) and not self.gathered(after, crashed):
            out.append("closure")
        last = rec[-1] if isinstance(rec, list) else rec
        if "move" in last:
            if "cas1" in self.claims:
                mb = _maxp(before.config)
                if len(mb) == 1 and _maxp(after.config) != mb:
                    out.append("cas1")
            if linked and components(after.config.positions, self.visibility) > 1:
                out.append("connectivity")
            for inv in self.invariants:
                if not inv.holds(before.config, after.config):
                    out.append(inv.claim)
        return out


def _named(state: AsyncState, crashed) -> tuple[list, list]:
    """The state as points labelled with their robot's name too (the key's form)."""
    pts, anonymous = _extended(state, crashed)
    names = [i for i, ph in enumerate(state.robots) for _ in range(3 if ph.moving else 1)]
    return pts, [(i, *lab) for i, lab in zip(names, anonymous)]


def _joint(state: AsyncState, group, choice) -> tuple[dict, AsyncState]:
    """The record and the state of the robots of ``group`` looking at one snapshot,
    each with its (frame, phase, light) of ``choice``."""
    robots, colours = list(state.robots), list(state.colours or ())
    for r, (_, phase, colour) in zip(group, choice):
        robots[r] = phase
        if colours:
            colours[r] = colour
    st = AsyncState(state.config, tuple(robots), tuple(colours) if colours else state.colours)
    return {"looks": list(group), "frames": {str(r): _frame_json(c[0]) for r, c in zip(group, choice)}}, st


class _Collect:
    """The successors of one state, by key (see :meth:`Model.successors`)."""

    def __init__(self, model: Model, every: bool, before: AsyncState, kc=None):
        self.model, self.every, self.before, self.kc = model, every, before, kc
        self.out: list[list] = []
        self.at: dict[bytes, int] = {}

    def add(self, rec, st: AsyncState, cr: frozenset) -> None:
        kc = None if self.kc is None else self.model.advance(self.kc, self.before, rec)
        k = self.model.key(st, cr, kc)
        ends = frozenset(e["move"] for e in _flat(rec) if "move" in e and e["end"])
        kinds = frozenset(next(iter(e)) for e in _flat(rec))
        j = self.at.get(k)
        if j is None or self.every:
            self.at.setdefault(k, len(self.out))
            self.out.append([rec, st, cr, k, ends, kinds, kc])
        else:
            self.out[j][4] |= ends
            self.out[j][5] |= kinds

    def result(self) -> list[tuple]:
        return [tuple(x) for x in self.out]


def expand(model: Model, items, deadline: float = math.inf) -> list:
    """A worker's task: the successors of each (state, crashed, counters) of ``items``, in
    order, until the wall deadline (an outer guard: a shorter list says it came)."""
    out = []
    for st, cr, kc in items:
        if time.time() > deadline:
            break
        out.append(model.successors(st, cr, kc=kc))
    return out


def _flat(rec) -> list:
    return rec if isinstance(rec, list) else [rec]


class Exhaustive:
    """The exhaustive search of one n in one ASYNC timing model (module docstring)."""

    def __init__(self, algorithm, n: int, *, async_model: str = "lc-atomic", reads: str = "atomic",
                 movement: str = "non-rigid", cuts=None, frames: str = "random", sigma=Fraction(1, 64),
                 multiplicity: str = "strong", visibility=None, crash: int | None = None, starts: str = "box",
                 box: int | None = None, depth: int | None = None, max_states: int = 200_000,
                 max_memory: float | None = None, mapper=None, chunk: int = 64, deadline: float = math.inf,
                 until=(), instants: str | None = None, force: bool = False, k: int | None = None,
                 k_fair: int | None = None, start_colours: str = "every"):
        self.alg = get_algorithm(algorithm)
        if capabilities(self.alg).float_only:
            raise GatherlabError(f"{self.alg.name} runs in float arithmetic only, and the exhaustive search is exact")
        for name, v, lo in (("--n", n, 2), ("--max-states", max_states, 1)):
            if isinstance(v, bool) or not isinstance(v, int) or v < lo:
                raise GatherlabError(f"{name} must be a whole number >= {lo}, got {v!r}")
        if n > 6:
            raise GatherlabError(f"the exhaustive search is for small n (at most 6), got n = {n}")
        if movement not in ("rigid", "non-rigid"):
            raise GatherlabError(f"--movement is non-rigid or rigid, got {movement!r}")
        if frames != "random":
            # states are identified up to every similarity, which only disoriented robots allow: under a
            # common chirality or a global frame a turned or mirrored state breaks its ties otherwise
            raise GatherlabError(f"--frames for the exhaustive search is random (states are identified up to "
                                 f"similarity, which {frames} frames do not allow), got {frames!r}")
        rigid = movement == "rigid"
        self.cuts = cuts if isinstance(cuts, tuple) else parse_cuts(cuts, rigid)
        if rigid and "sigma" in self.cuts:
            raise GatherlabError("--cuts sigma: a rigid move never ends at the σ floor (give fractions p/q or "
                                 "occupied for the points it is seen at mid-path)")
        try:
            sigma = parse_number(sigma, where="sigma")
        except GatherlabError:
            raise GatherlabError(f"--sigma must be a number such as 1/64, got {str(sigma)[:30]!r}") from None
        if not sigma > 0:
            raise GatherlabError(f"--sigma must be > 0, got {exact_str(sigma)}")
        if n == 2 and (box is not None or starts != "box"):
            raise GatherlabError(f"{'--box' if box is not None else '--starts'}: two robots have one start up to "
                                 f"similarity (the search takes it)")
        check_detection(self.alg, multiplicity, force)
        vis = None if visibility is None else check_visibility(visibility)
        if capabilities(self.alg).needs_visibility and vis is None:
            raise GatherlabError(f"{self.alg.name} is an algorithm of limited visibility: give --visibility V")
        if crash is not None and (isinstance(crash, bool) or not isinstance(crash, int) or not 1 <= crash <= n - 2):
            raise GatherlabError(f"--crash must be a whole number in [1, n - 2] (two robots stay correct), got {crash!r}")
        if instants not in (None, "ssync", "fsync"):
            raise GatherlabError(f"instants are ssync or fsync, got {instants!r}")
        if instants and (async_model != "lc-atomic" or reads != "atomic"):
            raise GatherlabError("--async-model and --reads are ASYNC models; SSYNC instants have their own")
        KBound(2, k, k_fair)  # checks k and k_fair
        if instants and (k is not None or k_fair is not None):
            raise GatherlabError("--k and --k-fair bound ASYNC cycles; SSYNC instants have none to bound")
        if crash is not None and (k is not None or k_fair is not None):
            raise GatherlabError("--crash with --k or --k-fair is not searched (a crashed robot's cycle never "
                                 "ends, which the bounds would have to wait for)")
        timing = Timing(async_model, reads)
        if start_colours not in START_COLOURS:
            raise GatherlabError(f"--start-colours is {' or '.join(START_COLOURS)}, got {str(start_colours)[:30]!r}")
        if start_colours != "every" and not capabilities(self.alg).luminous:
            raise GatherlabError(f"--start-colours {start_colours} is of lights, and {self.alg.name} has none")
        self.start_colours = start_colours
        if reads != "atomic" and not capabilities(self.alg).luminous:
            raise GatherlabError(f"--reads {reads} are of lights, and {self.alg.name} has none")
        # (Lemma cas1 of SSYNC instants is the systematic search's: here it is watched between ASYNC events)
        claims = ("closure", "non-gathering") + (("cas1",) if "cas1" in claims_of(self.alg) and vis is None
                                                 and not crash and not instants else ()) + (
            ("connectivity",) if vis is not None and capabilities(self.alg).keeps_connectivity else ()) + tuple(
            inv.claim for inv in capabilities(self.alg).invariants)
        self.model = Model(self.alg, n, timing, rigid, self.cuts, frames, Fraction(sigma), multiplicity, vis, crash,
                           claims, capabilities(self.alg).invariants, instants, k, k_fair)
        parse_starts(starts)
        self.n, self.start_kind = n, line_starts(self.alg, starts)[0] if n > 2 else starts
        if box is not None and (isinstance(box, bool) or not isinstance(box, int) or not 1 <= box <= 6):
            raise GatherlabError(f"--box must be a whole number in [1, 6], got {box!r}")
        self.box = box if box is not None else (2 if n <= 3 else 1)
        if depth is not None and (isinstance(depth, bool) or not isinstance(depth, int) or depth < 1):
            raise GatherlabError(f"--depth must be a whole number >= 1, got {depth!r}")
        self.depth = depth if depth is not None else 40
        self.max_states = max_states
        if max_memory is not None and (isinstance(max_memory, bool) or not isinstance(max_memory, (int, float))
                                       or not 0 < max_memory < math.inf):
            raise GatherlabError(f"--max-memory must be a number of megabytes > 0, got {max_memory!r}")
        self.max_memory = max_memory
        self.mapper, self.chunk, self.deadline, self.until = mapper, chunk, deadline, set(until)
        self.found: dict[str, dict] = {}
        self.stats: dict[str, Any] = {"transitions": 0, "complete_depth": 0, "stopped": None, "closed": False,
                                      "components": 0,
                      "fair_components": 0, "too_large": 0, "unreplayed": 0, "examined": 0}

    # -- the starts ------------------------------------------------------------------
    def start_states(self) -> list[tuple[str, tuple, tuple | None]]:
        """(shape, positions, colours) of every start: the class's positions (the
        two-robot start for n = 2) with every assignment of the algorithm's lights
        (``start_colours="same"``: every colour, the same for every robot)."""
        m = self.model
        if self.n == 2:
            shapes = [("two robots apart", ((Fraction(0), Fraction(0)), (Fraction(1), Fraction(0))))]
        else:
            grid, _, _ = grid_starts(self.n, self.box, self.start_kind, m.identify if m.identify != "isometry"
                                     else "similarity")
            shapes = [(f"{starts_shape(self.start_kind, self.box)}, class {i}", p) for i, p in enumerate(grid)]
        if m.visibility is not None:  # scaled so that the visibility graph is connected, its longest link V
            scaled: list = []
            for label, pos in shapes:
                v0 = sqrt_up(bottleneck2(list(pos)))
                scaled.append((label, tuple((x * m.visibility / v0, y * m.visibility / v0) for x, y in pos)))
            shapes = scaled
        out = []
        if not m.lights:
            assignments: list = [None]
        elif self.start_colours == "same":  # one colour for every robot (spin-light's QUASISS)
            assignments = [(c,) * self.n for c in m.lights]
        else:
            assignments = list(itertools.product(m.lights, repeat=self.n))
        for label, pos in shapes:
            for colours in assignments:
                out.append((label, pos, None if colours is None else tuple(colours)))
        return out

    # -- the search ------------------------------------------------------------------
    def run(self) -> dict:
        t0 = time.monotonic()
        m = self.model
        self.index: dict[bytes, int] = {}
        self.parent: list[int] = []
        self.event: list = []          # the event (record) that reached each state from its parent
        self.depth_of: list[int] = []
        self.root: list[int] = []      # each state's start
        self.gath: list[bool] = []
        self.edges: list[list[int]] = []
        self.ends: list[list[tuple | None]] = []  # for each edge, the robots whose cycle it ends (or None)
        self.kinds: list[list[tuple]] = []  # for each edge, the kinds of its event(s)
        self.roots: list[tuple] = []   # (shape, positions, colours, crashed) of each start state
        frontier: list = []
        for label, pos, colours in self.start_states():
            st = AsyncState.start(Configuration(tuple(pos)), colours)
            if st.config.is_gathered:
                continue
            kc0 = m.start_counts()
            k = m.key(st, frozenset(), kc0)
            if k in self.index:
                continue
            linked = m.visibility is not None and components(list(pos), m.visibility) == 1
            i = self._add(k, None, None, 0, len(self.roots), m.gathered(st, frozenset()))
            self.roots.append((label, pos, colours, linked))
            frontier.append((i, st, frozenset(), kc0))
        self.start_count = len(self.roots)
        for d in range(self.depth):
            if not frontier:
                self.stats["closed"] = not self.stats["too_large"]
                self.stats["complete_depth"] = self.depth
                break
            nxt = []
            complete = True
            for s in range(0, len(frontier), self.chunk * 4):
                if len(self.parent) >= self.max_states:
                    self.stats["stopped"] = f"the state budget ({self.max_states:,}) was spent"
                elif self.max_memory is not None and self.memory() > self.max_memory * 2 ** 20:
                    self.stats["stopped"] = f"the memory bound ({self.max_memory:g} MB, counted) was reached"
                elif time.time() > self.deadline:
                    self.stats["stopped"] = "the time budget was spent"
                elif self.until & set(self.found):
                    self.stats["stopped"] = f"{', '.join(sorted(self.until & set(self.found)))} was found"
                if self.stats["stopped"]:
                    complete = False
                    break
                block = frontier[s:s + self.chunk * 4]
                items = [(st, cr, kc) for _, st, cr, kc in block]
                chunks = [items[j:j + self.chunk] for j in range(0, len(items), self.chunk)]
                results = self.mapper(m, chunks, self.deadline) if self.mapper else [
                    expand(m, c, self.deadline) for c in chunks]
                flat = [x for res in results for x in res]
                if len(flat) < len(block):  # the budget came inside the block: what was expanded is kept
                    self.stats["stopped"] = "the time budget was spent"
                    complete = False
                    block = block[:len(flat)]
                for (i, st, _cr, _kc), succs in zip(block, flat):
                    linked = self.roots[self.root[i]][3]
                    for rec, st2, cr2, k, ends, kinds, kc2 in succs:
                        self.stats["transitions"] += 1
                        for claim in m.broken(st, rec, st2, cr2, linked):
                            self._safety(i, rec, claim)
                        if any(_bits(p) > MAX_BITS for p in st2.config.positions):
                            self.stats["too_large"] += 1  # counted: numbers past MAX_BITS are not searched
                            continue
                        j = self.index.get(k)
                        if j is None:
                            j = self._add(k, i, rec, d + 1, self.root[i], m.gathered(st2, cr2))
                            nxt.append((j, st2, cr2, kc2))
                        self.edges[i].append(j)
                        self.ends[i].append(tuple(sorted(ends)) or None)
                        self.kinds[i].append(tuple(sorted(kinds)))
            if not complete:
                break
            frontier = nxt
            self.stats["complete_depth"] = d + 1
        else:
            if not frontier:
                self.stats["closed"] = True
        if self.stats["too_large"]:  # transitions not followed: the graph is not closed
            self.stats["closed"] = False
        if "non-gathering" in m.claims:
            self._fair_cycles()
        self.elapsed = time.monotonic() - t0
        return self.report()

    def _add(self, k, parent, rec, depth, root, gathered) -> int:
        i = len(self.parent)
        self.index[k] = i
        self.parent.append(-1 if parent is None else parent)
        self.event.append(rec)
        self.depth_of.append(depth)
        self.root.append(root)
        self.gath.append(gathered)
        self.edges.append([])
        self.ends.append([])
        self.kinds.append([])
        return i

    def memory(self) -> int:
        """The store's size in bytes, counted (STATE_BYTES a state, EDGE_BYTES an edge)."""
        return STATE_BYTES * len(self.parent) + EDGE_BYTES * self.stats["transitions"]

    # -- rebuilding concrete executions ---------------------------------------------------
    def path(self, i: int) -> list:
        recs = []
        while self.parent[i] >= 0:
            recs.append(self.event[i])
            i = self.parent[i]
        return [e for rec in reversed(recs) for e in _flat(rec)]

    def _start(self, root: int) -> tuple[AsyncState, frozenset, Any]:
        _, pos, colours, _ = self.roots[root]
        return AsyncState.start(Configuration(tuple(pos)), colours), frozenset(), self.model.start_counts()

    def _apply(self, st: AsyncState, cr: frozenset, ev: dict) -> tuple[AsyncState, frozenset]:
        m = self.model
        if "crash" in ev:
            r = ev["crash"]
            if st.robots[r].moving:
                st = AsyncState(st.config, st.robots[:r] + (Phase(cycles=st.robots[r].cycles),) + st.robots[r + 1:],
                                st.colours)
            return st, cr | {r}
        if "looks" in ev:
            group = ev["looks"]
            specs = [ev["frames"][str(r)] for r in group]
            return look_together(st, group, [make_frame(st.config.positions[r], _spec(f)) for r, f in
                                             zip(group, specs)], m.alg, K, m.detection, m.visibility), cr
        if "look" in ev:
            r = ev["look"]
            reads = {int(s): c for s, c in ev.get("reads", {}).items()}
            return look(st, r, make_frame(st.config.positions[r], _spec(ev["frame"])), m.alg, K, m.detection,
                        m.visibility, split=m.timing.split, reads=reads), cr
        if "compute" in ev:
            return compute(st, ev["compute"]), cr
        return move(st, ev["move"], Fraction(ev["to"]), ev["end"], m.sigma, K), cr

    def concrete(self, i: int) -> tuple[list, AsyncState, frozenset, Any]:
        """The events from its start to state i, and the concrete state (and the
        bounds' counters) they reach."""
        st, cr, kc = self._start(self.root[i])
        events = self.path(i)
        for ev in events:
            kc = self.model.advance(kc, st, ev)
            st, cr = self._apply(st, cr, ev)
        return events, st, cr, kc

    # -- certificates ------------------------------------------------------------------
    def ctx(self, root: int) -> dict:
        m = self.model
        label, pos, colours, _ = self.roots[root]
        return dict(alg=self.alg, n=self.n, bounds={"k": m.k, **({"k_fair": m.k_fair} if m.k_fair is not None
                                                                 else {})}, rigid=m.rigid, sigma=m.sigma, detection=m.detection,
                    frames=m.frames, shape=label, start=list(pos), colours=colours, instants=bool(m.instants),
                    visibility=m.visibility, crash=m.crash, timing=m.timing, scheduler=None, options=None,
                    fault_model="crash")

    def _keep(self, claim: str, cert: dict) -> None:
        old = self.found.get(claim)
        if old is None or len(cert["events"]) < len(old["events"]):
            self.found[claim] = cert

    def _safety(self, i: int, rec, claim: str) -> None:
        events = self.path(i) + _flat(rec)
        if self.model.instants and claim == "closure":  # an instant breaks it at its Looks, or at a move
            _, st, cr, _ = self.concrete(i)
            for j, ev in enumerate(_flat(rec)):
                st, cr = self._apply(st, cr, ev)
                if not self.model.gathered(st, cr):
                    events = events[:len(events) - len(_flat(rec)) + j + 1]
                    break
        if claim in self.found and len(self.found[claim]["events"]) <= len(events):
            return
        last = events[-1]
        r = last.get("move", last.get("look", last.get("compute", (last.get("looks") or [None])[0])))
        cert = _certificate(self.ctx(self.root[i]), events, r, claim)
        try:
            cert["verdict"] = check_async(cert)
        except Invalid as e:  # the search's own transition and the certifier's replay disagree: a bug
            raise RuntimeError(f"the exhaustive search wrote a certificate the certifier rejects: {e}") from e
        self._keep(claim, cert)

    # -- fair cycles ---------------------------------------------------------------------
    def components(self) -> list[list[int]]:
        """The strongly connected components of the explored graph without its
        gathered states that hold a cycle (Tarjan's algorithm, iterative), in the
        order of their shallowest state."""
        N = len(self.parent)
        index = [-1] * N
        low = [0] * N
        on = [False] * N
        stack: list[int] = []
        out = []
        counter = 0
        for s in range(N):
            if index[s] >= 0 or self.gath[s]:
                continue
            work = [(s, 0)]
            index[s] = low[s] = counter
            counter += 1
            stack.append(s)
            on[s] = True
            while work:
                v, k = work[-1]
                edges = self.edges[v]
                if k < len(edges):
                    work[-1] = (v, k + 1)
                    w = edges[k]
                    if self.gath[w]:
                        continue
                    if index[w] < 0:
                        index[w] = low[w] = counter
                        counter += 1
                        stack.append(w)
                        on[w] = True
                        work.append((w, 0))
                    elif on[w]:
                        low[v] = min(low[v], index[w])
                    continue
                work.pop()
                if work:
                    u = work[-1][0]
                    low[u] = min(low[u], low[v])
                if low[v] == index[v]:
                    comp = []
                    while True:
                        w = stack.pop()
                        on[w] = False
                        comp.append(w)
                        if w == v:
                            break
                    if len(comp) > 1 or v in self.edges[v]:
                        out.append(sorted(comp))
        out.sort(key=lambda c: (min(self.depth_of[v] for v in c), c[0]))
        return out

    def _route(self, comp: set, a: int, b: int) -> list[int] | None:
        """The states of a shortest path a -> b inside the component (a first, b last)."""
        if a == b:
            return [a]
        prev = {a: -1}
        q = deque([a])
        while q:
            v = q.popleft()
            for w in self.edges[v]:
                if w in comp and w not in prev:
                    prev[w] = v
                    if w == b:
                        out = [b]
                        while out[-1] != a:
                            out.append(prev[out[-1]])
                        return out[::-1]
                    q.append(w)
        return None

    def _internal(self, comp: list[int]):
        """The edges (v, w, robots whose cycle it ends) inside the component."""
        cs = set(comp)
        return [(v, w, e) for v in comp for w, e in zip(self.edges[v], self.ends[v]) if w in cs]

    def _walks(self, comp: list[int], need: set):
        """Closed walks of a component whose edges end the cycle of every robot of
        ``need``, as (states, first == last; for each edge the robot whose cycle its
        event must end, or None): its shortest cycles through one ending edge that
        are fair on their own (shortest first), then one walk through an ending
        edge of each robot. (Two events may lead to the same state: the edge's
        robots are those of all of them, and the replay takes the one named.)"""
        cs = set(comp)
        ending = [(v, w, e) for v, w, e in self._internal(comp) if e]
        simple = []
        for v, w, _ in ending[:40]:
            back = self._route(cs, w, v)
            if back is None:
                continue
            cyc, left, wants = [v] + back, set(need), []
            walk = [v]
            for _ in range(self.n):  # the cycle again, until it has ended every robot's cycle
                for a, b in zip(cyc, cyc[1:]):
                    r = min(self._ends_on(a, b) & left, default=None)
                    wants.append(r)
                    left.discard(r)
                    walk.append(b)
                if not left:
                    simple.append((walk, wants))
                    break
        simple.sort(key=lambda c: (len(c[0]), c[0]))
        yield from simple
        v0 = min(comp, key=lambda v: (self.depth_of[v], v))
        walk, wants, at = [v0], [], v0
        for r in sorted(need):  # through an edge that ends robot r's cycle, for each robot
            v, w, _ = next((v, w, e) for v, w, e in ending if r in e)
            leg = self._route(cs, at, v)
            if leg is None:  # (impossible inside a strongly connected component)
                return
            walk += leg[1:] + [w]
            wants += [None] * (len(leg) - 1) + [r]
            at = w
        back = self._route(cs, at, v0)
        if back is not None:
            yield walk + back[1:], wants + [None] * (len(back) - 1)

    def _ends_on(self, v: int, w: int) -> set:
        e = self.ends[v][self.edges[v].index(w)]
        return set(e or ())

    def _fair_cycles(self) -> None:
        """The fair cycles of the explored graph: a component (without gathered
        states) is fair when its edges end the cycle of every correct robot (the
        robots are named in the keys, so this is exact); every component is
        examined, then the fair ones' walks are tried until the certifier accepts one."""
        comps = self.components()
        self.stats["components"] = len(comps)
        fair = []
        for j, comp in enumerate(comps):
            if time.time() > self.deadline:
                self._cut_cycles(f"{j} of {len(comps)} components examined")
                return
            self.stats["examined"] = j + 1
            _, st, cr, _ = self.concrete(comp[0])
            need = set(range(self.n)) - set(cr)
            if need <= set().union(*(set(e or ()) for _, _, e in self._internal(comp))):
                fair.append((comp, need))
        self.stats["fair_components"] = len(fair)
        for j, (comp, need) in enumerate(fair):
            if "non-gathering" in self.found:
                return
            if time.time() > self.deadline:
                self._cut_cycles(f"{j} of the {len(fair)} fair components' walks tried")
                return
            for walk, wants in self._walks(comp, need):
                cert = self._lasso(walk, wants)
                if cert is not None:
                    self._keep("non-gathering", cert)
                    break
            else:
                self.stats["unreplayed"] += 1  # a fair component whose walks the certifier did not accept

    def _cut_cycles(self, done: str) -> None:
        self.stats["stopped"] = f"the time budget was spent searching the components for fair cycles ({done})"
        self.stats["closed"] = False

    def _lasso(self, walk: list[int], wants: list) -> dict | None:
        """The walk (states of the graph, closed) replayed concretely from its first
        state, each edge by an event that ends the cycle of the robot ``wants``
        names for it (any event where None), as a certified lasso."""
        m = self.model
        v = walk[0]
        stem, st, cr, kc = self.concrete(v)
        start_state = st
        events = list(stem)
        L = len(events)
        for u, w, r in zip(walk, walk[1:], wants):
            want = self._key_of(w)
            kinds = self.kinds[u][self.edges[u].index(w)]
            match = next((x for x in m.successors(st, cr, kinds, every=True, kc=kc)
                          if x[3] == want and (r is None or r in x[4])), None)
            if match is None:
                return None
            rec, st, cr, kc = match[0], match[1], match[2], match[6]
            events += _flat(rec)
        found = self._named_similarity(start_state, st, cr)
        if found is None:
            return None
        sim, perm = found
        cert = _certificate(self.ctx(self.root[v]), events, None, "non-gathering", loop=(L, sim, list(perm)))
        try:
            cert["verdict"] = check_async(cert)
        except Timeout:  # a loop found is never dropped for a time limit: the search stops, and says why
            raise
        except (Invalid, GatherlabError):
            return None
        return cert

    @staticmethod
    def _named_similarity(a: AsyncState, b: AsyncState, crashed):
        """``(similarity, identity)`` mapping state ``a`` onto ``b`` robot by robot
        (the keys name the robots: the loop maps each onto itself, and so keeps
        the bounds' counters), or None."""
        fa, fb = [canonical(*_named(st, crashed)) for st in (a, b)]
        if fa[0] != fb[0] or fa[1] is None or fb[1] is None:
            return None
        return compose(inverse(fb[1]), fa[1]), list(range(len(a.robots)))

    def _key_of(self, i: int) -> bytes:
        if not hasattr(self, "_keys"):
            self._keys = [b""] * len(self.parent)
            for k, j in self.index.items():
                self._keys[j] = k
        return self._keys[i]

    # -- the answer ----------------------------------------------------------------------
    def volume(self) -> dict:
        m = self.model
        return {"n": self.n, "starts": self.start_kind, "box": self.box if self.n > 2 else None,
                "start_states": self.start_count, "timing": m.instants or m.timing.model, "reads": m.timing.reads,
                "movement": "rigid" if m.rigid else "non-rigid", "cuts": [exact_str(c) if isinstance(c, Fraction)
                                                                           else c for c in self.cuts],
                "frames": m.frames, "multiplicity": m.detection, "sigma": exact_str(m.sigma),
                "visibility": None if m.visibility is None else exact_str(m.visibility), "crash": m.crash,
                "k": m.k, "k_fair": m.k_fair, "start_colours": self.start_colours if m.lights else None,
                "identified_up_to": m.identify, "depth": self.depth, "complete_depth": self.stats["complete_depth"],
                "closed": self.stats["closed"], "states": len(self.parent), "transitions": self.stats["transitions"],
                "memory_bytes": self.memory(), "components": self.stats["components"],
                "fair_components": self.stats["fair_components"], "unreplayed": self.stats["unreplayed"],
                "examined": self.stats["examined"],
                "too_large": self.stats["too_large"], "stopped": self.stats["stopped"], "claims": list(m.claims)}

    def words(self) -> str:
        v, m = self.volume(), self.model
        starts = ((f"the two-robot start at distance 1 (σ = {exact_str(m.sigma)})" if m.identify == "isometry"
                   else "the two-robot start") if self.n == 2 else
                  f"{starts_words(self.start_kind, self.box)} up to {m.identify if m.identify != 'exact' else 'nothing'}")
        lights = ("" if not m.lights else f" with every assignment of its {len(m.lights)} lights"
                  if self.start_colours == "every" else f" with each of its {len(m.lights)} lights on every robot")
        reads = f", {m.timing.reads} reads" if m.lights else ""
        extra = (f", {m.detection} multiplicity" if m.detection != "strong" else "") + (
            f", visibility V = {v['visibility']}" if m.visibility is not None else "") + (
            f", {m.crash} crash fault(s) at any event" if m.crash else "")
        d = v["complete_depth"]
        reach = (f"every depth (no new state after {max(self.depth_of, default=0)} events)" if v["closed"] else
                 f"complete to depth {d}" if d == v["depth"] else
                 f"complete to depth {d} only (asked {v['depth']}: {v['stopped']})")
        if v["stopped"] and d == v["depth"]:
            reach += f" ({v['stopped']})"
        found = ", ".join(f"{c} ({len(cert['events'])} events)" for c, cert in sorted(self.found.items()))
        examined = "" if v["examined"] == v["components"] else f" (of the {v['examined']} examined)"
        loops = (f"; {v['components']} cycle component(s), {v['fair_components']} of them fair{examined} (every "
                 f"correct robot ends a cycle in it)" if "non-gathering" in m.claims else "") + (
            f", {v['unreplayed']} of those without a certified walk (not claimed either way)"
            if v["unreplayed"] else "") + (
            f"; {v['too_large']} transition(s) not followed, their numbers past {MAX_BITS} bits"
            if v["too_large"] else "")
        bounds = (f"{m.k}-ASYNC" if m.k is not None else "ASYNC") + (
            f", {m.k_fair}-fair," if m.k_fair is not None else "")
        timing = f"{m.instants.upper()} instants (each robot's Look and Move in the instant)" if m.instants else \
            f"{bounds} {m.timing.model}{reads}"
        return (f"n = {self.n}: {starts}{lights} ({v['start_states']} start states); {timing}, "
                f"{v['movement']} moves cut at {cuts_words(self.cuts)}, {m.frames} frames (every tie outcome)"
                f"{extra}; {v['states']:,} states up to {m.identify if m.identify != 'exact' else 'equality'} (robots by name), "
                f"{v['transitions']:,} transitions, about {v['memory_bytes'] / 2 ** 20:.1f} MB, {reach}{loops}: "
                + (f"found {found}" if found else "nothing found"))

    def report(self) -> dict:
        return {"volume": self.volume(), "words": self.words(), "found": dict(self.found),
                "complete": not (self.stats["stopped"] or "").startswith("the time budget")}


def _spec(f: dict) -> tuple:
    return (Fraction(f["cos"]), Fraction(f["sin"]), bool(f["mirror"]))




def run_exhaustive(searches: list[Exhaustive], *, jobs: int = 1, executor: str = "process", address=None,
                   budget: float | None = None) -> dict:
    """Run each search (one per n), on ``jobs`` processes or the Dask cluster at
    ``address``: the same states, transitions and certificates whatever the
    workers (the frontier is cut into chunks of a fixed size, expanded anywhere,
    merged in order). ``budget``: seconds of wall time, an outer guard only (an
    answer it cuts says so)."""
    if isinstance(jobs, bool) or not isinstance(jobs, int) or not 1 <= jobs <= MAX_JOBS:
        raise GatherlabError(f"--jobs must be an integer in [1, {MAX_JOBS}], got {jobs!r}")
    check_executor(executor, address)
    deadline = math.inf if budget is None else time.time() + budget
    registered = all(_registered(s.alg) for s in searches)
    pool = (DaskPool(address) if executor == "dask" else ProcessPool(jobs) if jobs > 1 else None) \
        if registered else None
    found, words, volumes = {}, [], []
    try:
        for s in searches:
            s.deadline = deadline
            if pool is not None:
                s.mapper = lambda m, chunks, dl: pool.map(expand, [(m, c, dl) for c in chunks])  # noqa: B023
            rep = s.run()
            words.append(rep["words"])
            volumes.append({**rep["volume"], "found": sorted(rep["found"]), "seconds": round(s.elapsed, 2)})
            for claim, cert in rep["found"].items():
                found[f"{claim}-n{s.n}"] = cert
    finally:
        if pool is not None:
            pool.close()
    cut = [f"n = {v['n']} (complete to depth {v['complete_depth']} of {v['depth']})" for v in volumes
           if (v["stopped"] or "").startswith("the time budget")]
    alg = searches[0].alg.name if searches else "?"
    head = (f"exhaustive search: {alg}: {COMPLETE}" if not cut else
            f"exhaustive search: {alg}: INCOMPLETE (the --budget of {budget:g} s ran out): {'; '.join(cut)}; "
            f"run it again without --budget (or with a larger one)")
    return {"algorithm": alg, "search": "exhaustive", "complete": not cut, "head": head, "budget_seconds": budget,
            "cut": None if not cut else {"by": f"the --budget of {budget:g} s ran out", "incomplete": cut,
                                         "to_complete": "run it again without --budget (or with a larger one)"},
            "jobs": jobs if executor == "process" else None, "executor": executor, "volume": volumes,
            "words": words, "found": found}


def _registered(alg) -> bool:
    """Whether workers can build the algorithm by its name: a built-in one (a plugin's
    code runs in this process only)."""
    return not isinstance(alg, Plugin)
