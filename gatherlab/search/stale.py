"""The stale-view search of limited visibility.

What ASYNC adds to SSYNC for robots that see only within V is the stale view: a
robot moves on a snapshot that its neighbours have since left. Ando, Oasa, Suzuki
and Yamashita prove that their rule keeps a connected visibility graph connected
in SSYNC, where a robot that looked moves before anyone looks again; in ASYNC a
neighbour may look and move, even twice, while it is under way.

This search plays, for every n asked, from **every start of a stated class** —
the robots on one line, the gaps between neighbours each one of :data:`GAPS`
times V (one start per gap sequence up to reversal) — **every interleaving of
the cycles of two robots within V of each other**, at most ``cycles`` cycles
each, every move whole (a rigid move, which non-rigid models allow too), the
other robots idle, and watches the visibility graph after every move. Every
robot looks in the one global frame (one choice of the adversary, which any
frame model allows; the algorithms this search is for are frame-independent).

The gaps are dyadic, so a float start is exactly its exact one and no distance
of V at the start reads as more than V by a rounding. In floats (an algorithm
that runs in floats only) the execution is the float engine's: moves to a
smallest enclosing circle's centre round, so a branch ends, claiming nothing,
where a Look sees a robot within a rounding (a relative 10⁻⁹) of V but not at V
(exact arithmetic could decide otherwise there), or where a move splits the graph
without that margin. A pair's search ends at its first split, which the event
engine itself then plays (``gatherlab run --timing async --scheduler replay``,
one global frame: the very execution searched); only a replay that splits the
graph too, with the margin, is reported. A negative answer claims nothing beyond
this volume, and its words count the branches that rounding ended.
"""
from __future__ import annotations

import itertools
import math
from fractions import Fraction

from ..algorithms.base import capabilities
from ..engine.asynchrony import AsyncState, look, move
from ..errors import GatherlabError
from ..experiments.run import run as run_spec
from ..experiments.runspec import RunSpec
from ..geometry.frames import Frame
from ..geometry.kernel import ExactKernel, FloatKernel, exact_str
from ..model.configuration import Configuration
from ..model.visibility import components

#: the gaps between neighbours on the line, as fractions of V (dyadic: exact in floats)
GAPS = (Fraction(1, 4), Fraction(1, 2), Fraction(3, 4), Fraction(1))
#: a split in floats counts only if every distance across it exceeds V by this relative margin
MARGIN = 1e-9
#: the largest n searched (the class has 4^(n-1) / 2 starts)
MAX_N = 6


def line_starts(n: int, v: Fraction) -> list[tuple[tuple[Fraction, Fraction], ...]]:
    """Every start of the class: n robots on the x-axis from 0, consecutive
    gaps in ``GAPS`` times ``v``, one per gap sequence up to reversal, in the
    order of the sequences."""
    out = []
    for gaps in itertools.product(GAPS, repeat=n - 1):
        if list(gaps) > list(reversed(gaps)):
            continue
        xs = [Fraction(0)]
        for g in gaps:
            xs.append(xs[-1] + g * v)
        out.append(tuple((x, Fraction(0)) for x in xs))
    return out


def starts_words(v: Fraction) -> str:
    gaps = ", ".join(exact_str(g) for g in GAPS)
    return f"every start of n robots on a line with gaps in {{{gaps}}}·V (up to reversal)"


class _Pair:
    """The interleavings of two robots' cycles from one start (depth first)."""

    def __init__(self, alg, kernel, v, sigma, cycles: int):
        self.alg, self.k, self.v, self.sigma, self.cycles = alg, kernel, v, sigma, cycles
        self.events = 0
        self.rounding = 0  # branches ended at a distance within a rounding of V

    def near_v(self, state: AsyncState, r: int) -> bool:
        """Floats: robot ``r`` sees some robot within a rounding of V, not at V."""
        if self.k.exact:
            return False
        p, v = state.config.positions[r], float(self.v)
        return any(abs(math.dist(p, q) - v) <= v * MARGIN and math.dist(p, q) != v
                   for i, q in enumerate(state.config.positions) if i != r)

    def split(self, positions) -> bool:
        if components(positions, self.v) == 1:
            return False
        return self.k.exact or components(positions, self.v * (1 + MARGIN)) > 1

    def search(self, state: AsyncState, pair, looks: dict, played: list) -> list | None:
        for r in pair:
            ph = state.robots[r]
            if ph.moving:
                after = move(state, r, self.k.num(1), True, self.sigma, self.k)
                ev = ["move", r, "1", True]
                self.events += 1
                if components(after.config.positions, self.v) > 1:
                    # a split (or, in floats, a rounding at V: this branch ends there, nothing claimed)
                    if self.split(after.config.positions):
                        return played + [ev]
                    self.rounding += 1
                    continue
                more = dict(looks)
            elif looks[r] < self.cycles:
                if self.near_v(state, r):
                    self.rounding += 1
                    continue
                p = state.config.positions[r]
                one, zero = self.k.num(1), self.k.num(0)
                after = look(state, r, Frame(p, one, zero, one, False), self.alg, self.k, "strong", self.v)
                ev = ["look", r]
                self.events += 1
                more = {**looks, r: looks[r] + 1}
            else:
                continue
            found = self.search(after, pair, more, played + [ev])
            if found is not None:
                return found
        return None


def _across(points, v: float) -> float:
    """The least distance between robots of different components of the
    visibility graph (V = ``v``) of ``points``."""
    label = list(range(len(points)))
    changed = True
    while changed:
        changed = False
        for i, a in enumerate(points):
            for j, b in enumerate(points):
                if math.dist(a, b) <= v and label[j] > label[i]:
                    label[j], changed = label[i], True
    return min(math.dist(a, b) for i, a in enumerate(points) for j, b in enumerate(points) if label[i] != label[j])


class StaleSearch:
    """The stale-view search (module docstring) of one algorithm of limited
    visibility, for each n of ``ns`` (at most :data:`MAX_N`), stopping at the
    first split found."""

    def __init__(self, algorithm, ns, *, visibility=Fraction(1), cycles: int = 2, movement: str = "non-rigid",
                 sigma=Fraction(1, 20), seed: int = 0):
        self.alg = algorithm
        caps = capabilities(algorithm)
        if not caps.needs_visibility or not caps.keeps_connectivity:
            raise GatherlabError(f"{algorithm.name}: the stale-view search is for algorithms of limited visibility "
                                 f"that claim to keep the visibility graph connected")
        self.ns = [int(n) for n in ns]
        if not self.ns or any(not 2 <= n <= MAX_N for n in self.ns):
            raise GatherlabError(f"the stale-view search takes n from 2 to {MAX_N}, got {self.ns}")
        if isinstance(cycles, bool) or not isinstance(cycles, int) or not 1 <= cycles <= 4:
            raise GatherlabError(f"cycles must be a whole number from 1 to 4, got {cycles!r}")
        if movement not in ("rigid", "non-rigid"):
            raise GatherlabError(f"movement is rigid or non-rigid, got {movement!r}")
        self.v, self.cycles, self.movement = Fraction(visibility), cycles, movement
        self.sigma, self.seed = Fraction(sigma), seed
        self.float = caps.float_only
        self.kernel = FloatKernel() if self.float else ExactKernel()

    def _num(self, p):
        return tuple(self.kernel.num(c) for c in p)

    def run(self) -> dict:
        """{"found": the engine's replay of the first split (its ``run`` spec,
        which ``gatherlab run --spec`` plays again; or None), "volume":
        one dict per n searched, "words": what was searched}."""
        volume, found = [], None
        for n in self.ns:
            starts = line_starts(n, self.v)
            vol = {"n": n, "starts": len(starts), "searched": 0, "pairs": 0, "events": 0, "splits": 0,
                   "unconfirmed": 0, "rounding": 0}
            for pos in starts:
                vol["searched"] += 1
                found = self._one(n, pos, vol)
                if found is not None:
                    break
            volume.append(vol)
            if found is not None:
                break
        return {"found": found, "volume": volume, "words": [self.words(v) for v in volume]}

    def _one(self, n: int, pos, vol: dict) -> dict | None:
        state = AsyncState.start(Configuration(tuple(self._num(p) for p in pos)))
        v2 = self.v * self.v
        pairs = [(i, j) for i in range(n) for j in range(i + 1, n)
                 if (pos[i][0] - pos[j][0]) ** 2 + (pos[i][1] - pos[j][1]) ** 2 <= v2]
        for pair in pairs:
            vol["pairs"] += 1
            p = _Pair(self.alg, self.kernel, self.kernel.num(self.v), self.kernel.num(self.sigma), self.cycles)
            events = p.search(state, pair, {r: 0 for r in pair}, [])
            vol["events"] += p.events
            vol["rounding"] += p.rounding
            if events is None:
                continue
            vol["splits"] += 1
            confirmed = self.replay(pos, events)
            if confirmed is not None:
                return confirmed
            vol["unconfirmed"] += 1
        return None

    def replay(self, pos, events) -> dict | None:
        """The events played by the event engine from ``pos``: the run (its spec
        and the engine's connectivity report), or None if the engine's replay
        does not split the graph (with the margin, in floats)."""
        kw = dict(config=[[exact_str(x), exact_str(y)] for x, y in pos], algorithm=self.alg,
                  visibility=exact_str(self.v), timing="async", scheduler="replay", frames="global",
                  events=tuple(tuple(e) for e in events), seed=self.seed,
                  movement="rigid" if self.movement == "rigid" else "random",
                  **({} if self.movement == "rigid" else {"sigma": exact_str(self.sigma)}),
                  **({} if self.float else {"arithmetic": "exact"}))
        r = run_spec(RunSpec(**kw))
        bad = [x for x in r.violations if x["claim"] == "connectivity"]
        final = [tuple(float(Fraction(str(c))) for c in p) for p in r.final or []]
        if not bad or (self.float and components(final, float(self.v) * (1 + MARGIN)) == 1):
            return None
        gap = _across(final, float(self.v)) if self.float else None
        return {"run": r.spec,
                "n": len(pos), "detail": bad[0]["detail"], "events": len(events),
                **({"closest_across": gap} if gap is not None else {})}

    def words(self, vol: dict) -> str:
        confirmed = vol["splits"] - vol["unconfirmed"]
        got = ("split (the event engine's replay splits it too)" if confirmed else
               "never split (nothing is claimed beyond this volume)")
        if vol["unconfirmed"]:
            got += f"; {vol['unconfirmed']} split(s) found that the engine's replay did not confirm"
        if vol["rounding"]:
            got += f"; {vol['rounding']:,} branch(es) ended at a distance within a rounding of V"
        part = "" if vol["searched"] == vol["starts"] else f", stopped at start {vol['searched']} of {vol['starts']}"
        return (f"n = {vol['n']}: stale views, {starts_words(self.v)} ({vol['starts']} starts{part}), every "
                f"interleaving of two robots' cycles within V = {exact_str(self.v)} (at most {self.cycles} each, "
                f"whole moves, the others idle, one global frame; each pair until its first split; "
                f"{vol['pairs']} pairs, {vol['events']:,} events): connectivity {got}")
