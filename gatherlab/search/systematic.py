"""Systematic search: every start of a class, every choice of the adversary, to a depth.

The random hunt samples; this search enumerates, so that its negative answer
states a volume. For one robot count ``n`` it takes

* every start with integer coordinates in ``[-b, b]²`` (multiplicities allowed,
  not gathered), one per class of similarity — translation, rotation,
  reflection, scale (:func:`grid_starts`);
* every choice of the adversary at every instant (:func:`successors`): every
  activation set its scheduler allows (``fsync``: everyone; ``round-robin``:
  the next robot of an order the adversary picked at the start; ``ssync``:
  every non-empty set in which no robot exceeds the fairness bound), every
  outcome of a frame-dependent tie among the frames of the frame policy, and
  every stop kind (``full``: whole moves only; ``all``: also exactly the σ floor,
  half-way and every occupied point of the path, where legal);

and expands breadth-first every *state* — the configuration labelled with the
scheduler's state (idle counters or turns) — reachable within ``depth``
instants, each once: states are identified up to similarity (whole moves: the
model is then scale-free) or up to isometry (partial stops: σ fixes a scale),
robots relabelled, which is sound for an algorithm that declares
``frame_invariant`` since every tie's outcomes are enumerated. Any other
algorithm's states are its exact labelled positions.

A cycle of the explored state graph is an execution that repeats forever, fair
by construction (the labels are the fairness state): it is rebuilt as a concrete
lasso, written as a non-gathering certificate and re-checked by the
independent certifier before it is reported. Every safety claim is checked on
every transition expanded. Every lasso with at most ``depth`` instants (stem and
loop) is a cycle of the explored graph, so "nothing found" is a statement about
all of them.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from fractions import Fraction
from itertools import combinations_with_replacement, permutations, product

from ..algorithms.base import capabilities, get_algorithm
from ..claims.certificate import Certificate
from ..claims.certify import Invalid, check
from ..claims.monitors import (CLAIMS, SAFETY, Analysis, check_configuration, check_invariants, check_transition,
                               refuted_by_loop)
from ..engine.transition import apply_moves, decide
from ..errors import GatherlabError
from ..guard import Timeout
from ..geometry.kernel import ExactKernel, exact_str
from ..model.configuration import Configuration
from ..policies.movement import sigma_lambda
from .adversary import fraction_on, legal, make_frame, palette, step_record
from ..geometry.canonical import GATHERED, labelled_similarity, state_key
from .starts import line_starts

EXACT = ExactKernel()
SCHEDULERS = ("fsync", "round-robin", "ssync")
STOPS = ("full", "all")
DEFAULT_BOX = {2: 2, 3: 2, 4: 1, 5: 1}  # b of [-b, b]² by n; 1 beyond
DEFAULT_DEPTH = {2: 8, 3: 8, 4: 3, 5: 2}  # instants; 2 beyond


def default_box(n: int) -> int:
    return DEFAULT_BOX.get(n, 1)


def default_depth(n: int) -> int:
    return DEFAULT_DEPTH.get(n, 2)


def _s(x) -> str:
    return exact_str(Fraction(x))


@dataclass(frozen=True)
class Adversary:
    """What the adversary of a systematic search may do (and the model it stands for)."""

    scheduler: str = "ssync"
    stops: str = "full"
    movement: str = "non-rigid"
    frames: str = "random"
    multiplicity: str = "strong"
    fairness_bound: int | None = None  # ssync: default 2n
    sigma: Fraction = Fraction(1, 64)

    def __post_init__(self):
        if self.scheduler not in SCHEDULERS:
            raise GatherlabError(f"the systematic search's scheduler is one of {', '.join(SCHEDULERS)}, "
                                 f"got {self.scheduler!r}")
        if self.stops not in STOPS:
            raise GatherlabError(f"stops are full or all, got {self.stops!r}")
        if self.stops == "all" and self.movement == "rigid":
            raise GatherlabError("partial stops need non-rigid moves")

    def bound(self, n: int) -> int:
        if self.scheduler == "fsync":
            return 1
        if self.scheduler == "round-robin":
            return n
        return int(self.fairness_bound or 2 * n)

    def model(self, n: int) -> dict:
        """The certificates' model block."""
        return {"scheduler": {"ssync": "ssync-adversary"}.get(self.scheduler, self.scheduler),
                "fairness_bound": self.bound(n), "movement": self.movement,
                "sigma": [_s(self.sigma)] * n, "multiplicity": self.multiplicity, "frames": self.frames}

    def words(self, n: int, invariant: bool = True) -> str:
        sched = {"fsync": "every robot at every instant (FSYNC)",
                 "round-robin": "round-robin in every order",
                 "ssync": f"every activation set with fairness bound {self.bound(n)}"}[self.scheduler]
        stops = "whole moves" if self.stops == "full" else (
            f"every stop kind (whole, the σ floor, half-way, on an occupied point; σ = {_s(self.sigma)})")
        frames = {"global": "one global frame", "chirality": "frames of one chirality (every tie outcome)",
                  "random": "any frames (every tie outcome)"}[self.frames]
        if not invariant and self.frames != "global":
            frames = {"chirality": "frames of one chirality: the 4 axis-aligned unit frames",
                      "random": "any frames: the 8 axis-aligned unit frames, mirrored or not"}[self.frames]
        return f"{sched}, {stops}, {frames}, {self.multiplicity} multiplicity detection"


# -- starts -------------------------------------------------------------------
# the 12 integer points of the circle x² + y² = 25, and its centre
CIRCLE = [(5, 0), (4, 3), (3, 4), (0, 5), (-3, 4), (-4, 3), (-5, 0), (-4, -3), (-3, -4), (0, -5), (3, -4),
          (4, -3), (0, 0)]
START_CLASSES = ("box", "line", "circle", "circle:K")
MAX_CIRCLE_R2 = 10 ** 6


def circle_points(r2: int) -> list[tuple[int, int]]:
    """The integer points of the circle x² + y² = r2, counter-clockwise from the
    positive x axis, then its centre."""
    pts = [(x, y) for x in range(-math.isqrt(r2), math.isqrt(r2) + 1)
           for y in {math.isqrt(r2 - x * x), -math.isqrt(r2 - x * x)} if x * x + y * y == r2]
    return sorted(pts, key=lambda p: math.atan2(p[1], p[0]) % (2 * math.pi)) + [(0, 0)]


def parse_starts(kind) -> int | None:
    """The squared radius of a circle start class (``circle`` is ``circle:25``),
    None for the box and the line; a one-line error for anything else."""
    if kind in ("box", "line"):
        return None
    if kind == "circle":
        return 25
    k = str(kind)
    r2 = k[len("circle:"):] if k.startswith("circle:") else ""
    if not (r2.isascii() and r2.isdigit()) or not 1 <= int(r2) <= MAX_CIRCLE_R2:
        raise GatherlabError(f"--starts is box, line, circle or circle:K (the integer points of x² + y² = K, "
                             f"1 <= K <= {MAX_CIRCLE_R2}), got {kind!r}")
    if len(circle_points(int(r2))) == 1:
        raise GatherlabError(f"--starts {k}: the circle x² + y² = {int(r2)} has no integer points")
    return int(r2)


def starts_words(kind: str, box: int) -> str:
    if kind == "line":
        return f"every start on the {2 * box + 1} integer points of the segment [-{box}, {box}] of one line"
    r2 = parse_starts(kind)
    if r2 is not None:
        return (f"every start on the {len(circle_points(r2)) - 1} integer points of the circle "
                f"x² + y² = {r2} and its centre")
    return f"every start with integer coordinates in [-{box}, {box}]^2"


def starts_shape(kind: str, box: int) -> str:
    if kind == "line":
        return f"line [-{box}, {box}]"
    r2 = parse_starts(kind)
    return f"circle x^2 + y^2 = {r2} and centre" if r2 is not None else f"grid [-{box}, {box}]^2"


#: how states are identified: (the group of canonical forms, whether the scale is kept) of each way
IDENTIFY = {"similarity": ("similarity", False), "isometry": ("similarity", True),
            "proper similarity": ("proper", False), "proper isometry": ("proper", True),
            "homothety": ("homothety", False), "translation": ("homothety", True), "exact": (None, False)}


def identification(frames: str, scaled: bool, invariant: bool = True) -> str:
    """How a search identifies states under a frame policy: disoriented robots
    (random frames) up to every similarity, robots of one chirality up to the
    proper ones (a mirror image breaks its ties the other way), robots of one
    global frame up to translations and scalings (a turned one breaks them
    otherwise); ``scaled`` (σ fixes a scale) keeps distances too; an algorithm
    that does not declare frame_invariant is not identified at all."""
    if not invariant:
        return "exact"
    if frames == "global":
        return "translation" if scaled else "homothety"
    if frames == "chirality":
        return "proper isometry" if scaled else "proper similarity"
    return "isometry" if scaled else "similarity"


def identity_key(positions, labels, identify: str) -> tuple:
    """The key two states share when the search identifies them (:data:`IDENTIFY`):
    up to a group of similarities, or (``exact``) only when their labelled
    positions are the same multiset."""
    group, scaled = IDENTIFY[identify]
    if group is None:
        return tuple(sorted(zip(positions, labels))) if labels is not None else tuple(sorted(positions))
    return state_key(positions, labels, isometry=scaled, group=group)


def grid_starts(n: int, box: int, kind: str = "box", identify: str = "similarity",
                deadline: float = float("inf")) -> tuple[list[tuple], int, bool]:
    """One start per class (``identify``: of similarity, of isometry, or every
    multiset) of the not-gathered multisets of ``n`` integer points of
    ``[-box, box]²`` (or, when ``kind`` is "line", of the integer points of
    ``[-box, box] × {0}``: robots on a line; when it is "circle:K", of the integer points of
    x² + y² = K and its centre; "circle" is K = 25, :data:`CIRCLE`), how many
    multisets were looked at, and whether all were (the deadline may cut it).

    Of the box, up to similarity or isometry, only multisets touching its left
    and bottom sides are generated: every multiset of the box is a translate of
    one of them."""
    r2 = parse_starts(kind)
    if box < 1:
        raise GatherlabError(f"--box must be >= 1, got {box}")
    known = _GRID.get((n, box, kind, identify))
    if known is not None:  # the same starts for every model of a walk (counted once per process)
        return list(known[0]), known[1], True
    translate = r2 is None and identify != "exact"
    line = kind == "line"
    pts = circle_points(r2) if r2 is not None else [(x, 0) for x in range(-box, box + 1)] if line else \
        [(x, y) for x in range(-box, box + 1) for y in range(-box, box + 1)]
    seen: dict = {}
    looked = 0
    for combo in combinations_with_replacement(pts, n):
        if combo[0] == combo[-1] or translate and (combo[0][0] != -box or not line and min(p[1] for p in combo) != -box):
            continue
        looked += 1
        if looked % 4096 == 0 and time.time() > deadline:
            return list(seen.values()), looked, False
        positions = tuple((Fraction(x), Fraction(y)) for x, y in combo)
        key = identity_key(positions, None, identify)
        if key not in seen:
            seen[key] = positions
    _GRID[(n, box, kind, identify)] = (tuple(seen.values()), looked)
    return list(seen.values()), looked, True


_GRID: dict = {}  # (n, box, kind, identify) -> (the starts, multisets looked at) of a finished enumeration


# -- the adversary's choices at one state --------------------------------------
def initial_labels(adv: Adversary, positions, identify: str = "similarity") -> list[tuple]:
    n = len(positions)
    if adv.scheduler == "round-robin":
        # label = instants since the robot's turn; the robot labelled n-1 goes next.
        # Every order, up to the symmetries of the start that the search identifies.
        seen, out = set(), []
        for order in permutations(range(n)):
            lab = tuple(n - 1 - order.index(i) for i in range(n))
            key = identity_key(positions, lab, identify)
            if key not in seen:
                seen.add(key)
                out.append(lab)
        return out
    return [tuple([0] * n)]


def activations(adv: Adversary, positions, labels) -> list[list[int]]:
    """The activation sets the scheduler allows at this state, up to the symmetry
    of robots sharing a point and a label."""
    n = len(positions)
    if adv.scheduler == "fsync":
        return [list(range(n))]
    if adv.scheduler == "round-robin":
        return [[labels.index(n - 1)]]
    bound = adv.bound(n)
    groups: dict = {}
    for i, (p, lab) in enumerate(zip(positions, labels)):
        groups.setdefault((p, lab), []).append(i)
    ranges = [range(len(g), len(g) + 1) if lab >= bound - 1 else range(len(g) + 1)
              for (p, lab), g in groups.items()]
    out = []
    for counts in product(*ranges):
        if any(counts):
            out.append(sorted(i for g, c in zip(groups.values(), counts) for i in g[:c]))
    return out


def next_labels(adv: Adversary, labels, active) -> tuple:
    if adv.scheduler == "fsync":
        return labels
    a = set(active)
    return tuple(0 if i in a else lab + 1 for i, lab in enumerate(labels))


def _stop_options(adv: Adversary, config, q, d) -> list[Fraction]:
    if adv.stops == "full" or q == d:
        return [Fraction(1)]
    d2 = (d[0] - q[0]) ** 2 + (d[1] - q[1]) ** 2
    out = [Fraction(1)]
    floor = sigma_lambda(d2, adv.sigma, EXACT)
    cands = [floor, Fraction(1, 2)]
    for p in config.counts:
        t = fraction_on(p, q, d) if p not in (q, d) else None
        if t is not None:
            cands.append(t)
    for lam in cands:
        if lam not in out and legal(lam, d2, adv.sigma):
            out.append(lam)
    return out


class Expander:
    """Computes the successors of a state (a pure function of the state)."""

    def __init__(self, algorithm, adv: Adversary):
        self.alg = get_algorithm(algorithm) if isinstance(algorithm, str) else algorithm
        self.adv = adv
        self.palette = palette(adv.frames)
        self.invariant = capabilities(self.alg).frame_invariant
        self.held = capabilities(self.alg).claims  # the claims the algorithm is held to
        self.safety = {c: SAFETY[c] for c in SAFETY if c in self.held}
        self.invariants = capabilities(self.alg).invariants  # the algorithm's own, watched as its claims
        self.labels = {**CLAIMS, **{inv.claim: inv.label for inv in self.invariants}}
        # states (and starts) are identified up to similarity when every move is
        # whole, up to isometry when σ fixes a scale, and not at all for an
        # algorithm that does not declare itself frame-invariant
        # (and, under chirality or a global frame, only by the similarities that keep it: identification)
        self.identify = identification(adv.frames, adv.stops == "all", self.invariant)

    def key(self, positions, labels) -> tuple:
        if len(set(positions)) == 1:
            # gathered: where does not matter, the labels do (a gathered state is
            # expanded too: the closure claim is about what follows it)
            return (GATHERED, len(positions), tuple(sorted(labels)))
        return identity_key(positions, labels, self.identify)

    def outcomes(self, config, r, cache) -> list[tuple]:
        """``(decision, destination, frame spec)`` for every distinct destination
        robot r can be led to by the frames of the policy."""
        p = config.positions[r]
        if p in cache:
            return cache[p]
        out, seen = [], set()
        specs = self.palette
        if self.invariant:
            spec = self.palette[0]
            decision, dest = decide(config, r, make_frame(p, spec), self.alg, EXACT, self.adv.multiplicity)
            if not decision.tie:
                specs = []
                out.append((decision, dest, spec))
                seen.add(dest)
        for spec in specs:
            decision, dest = decide(config, r, make_frame(p, spec), self.alg, EXACT, self.adv.multiplicity)
            if dest not in seen:
                seen.add(dest)
                out.append((decision, dest, spec))
        cache[p] = out
        return out

    def successors(self, positions, labels, t: int = 0, analysis=None):
        """Every successor: ``(step, positions, labels, key, failures, case)``
        with ``step`` as the certificates write it and ``failures`` the safety
        claims the transition breaks."""
        config = Configuration(tuple(positions))
        before = analysis or Analysis(config, EXACT)
        cache: dict = {}
        analyses: dict = {}
        out = []
        seen_keys: set = set()
        for active in activations(self.adv, config.positions, labels):
            # robots sharing a point and a label are interchangeable: their choices
            # are taken as a multiset
            groups: dict = {}
            for r in active:
                groups.setdefault((config.positions[r], labels[r]), []).append(r)
            per_group = []
            for (q, _), rs in groups.items():
                options = [(dec, d, spec, lam) for dec, d, spec in self.outcomes(config, rs[0], cache)
                           for lam in _stop_options(self.adv, config, q, d)]
                per_group.append([list(c) for c in combinations_with_replacement(options, len(rs))])
            new_labels = next_labels(self.adv, labels, active)
            for choice in product(*per_group):
                decided, lam, frames = [], {}, {}
                for rs, opts in zip(groups.values(), choice):
                    for r, (dec, d, spec, la) in zip(rs, opts):
                        decided.append((r, dec, d))
                        lam[r] = la
                        frames[r] = spec
                decided.sort(key=lambda x: x[0])
                step = apply_moves(config, decided, kernel=EXACT, stop=lambda r, q, d, lam=lam: lam[r])
                key = self.key(step.after.positions, new_labels)
                after = analyses.get(step.after.positions)
                if after is None:
                    after = analyses[step.after.positions] = Analysis(step.after, EXACT)
                # every choice's transition is checked (the claims read the moves,
                # not only the configurations); a successor reached again by other
                # choices is listed again only when it breaks a claim
                fails = check_transition(step, t, EXACT, claims=self.safety, invariants=self.invariants, before=before, after=after)
                if key in seen_keys and not fails:
                    continue
                seen_keys.add(key)
                record = step_record(active, lam, frames)
                out.append((record, step.after.positions, new_labels, key,
                            [(f.claim, f.detail) for f in fails], step.case))
        return out


# -- the search -----------------------------------------------------------------
_WORKER: dict = {}


def expand_chunk(algorithm, adv: Adversary, states) -> list:
    """Successors of a chunk of ``(positions, labels, depth)`` (for worker processes)."""
    key = (algorithm if isinstance(algorithm, str) else id(algorithm), adv)
    ex = _WORKER.get(key)
    if ex is None:
        _WORKER.clear()
        ex = _WORKER[key] = Expander(algorithm, adv)
    return [ex.successors(p, lab, t) for p, lab, t in states]


@dataclass
class Graph:
    keys: list = field(default_factory=list)
    positions: list = field(default_factory=list)
    labels: list = field(default_factory=list)
    depth: list = field(default_factory=list)
    parent: list = field(default_factory=list)
    step: list = field(default_factory=list)
    root: list = field(default_factory=list)  # the start's index in starts
    edges: list = field(default_factory=list)
    index: dict = field(default_factory=dict)

    def add(self, key, positions, labels, depth, parent, step, root) -> int:
        i = len(self.keys)
        self.keys.append(key)
        self.positions.append(tuple(positions))
        self.labels.append(tuple(labels))
        self.depth.append(depth)
        self.parent.append(parent)
        self.step.append(step)
        self.root.append(root)
        self.edges.append([])
        self.index[key] = i
        return i

    def path_nodes(self, i) -> list[int]:
        """The tree path from the state's start to the state."""
        out = [i]
        while self.parent[i] is not None:
            i = self.parent[i]
            out.append(i)
        return out[::-1]

    def path(self, i) -> list:
        return [self.step[u] for u in self.path_nodes(i)[1:]]

    def gathered(self, i) -> bool:
        return self.keys[i][0] == GATHERED


class Systematic:
    """The systematic search of one robot count (see the module's text)."""

    def __init__(self, algorithm, n: int, adv: Adversary | None = None, *, box: int | None = None,
                 depth: int | None = None, max_states: int = 200_000, deadline: float = float("inf"),
                 mapper=None, chunk: int = 64, seed: int | None = None, progress=None, starts: str = "box",
                 until=(), extra_starts=()):
        self.alg = get_algorithm(algorithm) if isinstance(algorithm, str) else algorithm
        self.n = int(n)
        if self.n < 2:
            raise GatherlabError(f"the systematic search needs n >= 2, got {n}")
        self.adv = adv or Adversary()
        self.box = default_box(self.n) if box is None else int(box)
        parse_starts(starts)
        self.start_kind, _ = line_starts(self.alg, starts)
        self.until = set(until)  # stop once one of these claims is broken (after the block that broke it)
        # (label, positions) searched first, before the class's starts: e.g. the starts of certificates
        self.extra_starts = [(str(lab), tuple(pos)) for lab, pos in extra_starts if len(pos) == self.n]
        self.labels_of: dict[int, str] = {}
        self.depth = default_depth(self.n) if depth is None else int(depth)
        if self.depth < 1:
            raise GatherlabError(f"--depth must be >= 1, got {depth}")
        if max_states < 1:
            raise GatherlabError(f"--max-states must be >= 1, got {max_states}")
        self.max_states = int(max_states)
        self.deadline = deadline
        self.mapper = mapper  # f(list of chunks) -> list of results, in order; None: in-process
        self.chunk = chunk
        self.seed = seed
        self.progress = progress
        self.ex = Expander(self.alg, self.adv)
        self.found: dict[str, dict] = {}  # claim -> certificate (the shortest)
        self.graph = Graph()
        self.stats = {"transitions": 0, "complete_depth": 0, "stopped": None, "closed": False}
        self.starts: list = []
        self.looked = 0

    # -- certificates ----------------------------------------------------------
    def _base(self, root: int, steps) -> dict:
        return {"algorithm": self.alg.name, "n": self.n, "model": self.adv.model(self.n),
                "start_shape": (f"the start of {self.labels_of[root]}" if root in self.labels_of else
                                f"{starts_shape(self.start_kind, self.box)}, class {root - self.extra}"),
                "initial": [list(p) for p in self.starts[root]], "steps": steps, "seed": self.seed}

    def _keep(self, claim: str, cert: dict) -> None:
        old = self.found.get(claim)
        if old is None or len(cert["steps"]) < len(old["steps"]):
            self.found[claim] = cert

    def _safety(self, root, steps, claim, detail) -> None:
        if claim in self.found and len(self.found[claim]["steps"]) <= len(steps):
            return
        cert = Certificate.safety(**self._base(root, steps), claim=claim, instant=len(steps),
                                  label=self.ex.labels[claim], detail=detail).to_dict()
        self._keep(claim, cert)

    # -- the search --------------------------------------------------------------
    def run(self) -> dict:
        t0 = time.monotonic()
        g = self.graph
        grid, self.looked, enumerated = grid_starts(self.n, self.box, self.start_kind, self.ex.identify,
                                                    self.deadline)
        if not enumerated:
            self.stats["stopped"] = "the time budget was spent enumerating the starts"
            self.stats["complete_depth"] = -1
            self.elapsed = time.monotonic() - t0
            return self.report()
        self.starts = []
        seen = set()
        for lab, pos in self.extra_starts:
            key = identity_key(pos, None, self.ex.identify)
            if key not in seen and len(set(pos)) > 1:
                seen.add(key)
                self.labels_of[len(self.starts)] = lab
                self.starts.append(pos)
        self.extra = len(self.starts)
        self.grid_classes = len(grid)
        self.starts += [p for p in grid if identity_key(p, None, self.ex.identify) not in seen]
        frontier = []
        for root, positions in enumerate(self.starts):
            config = Configuration(positions)
            for f in [*(check_configuration(config, 0, EXACT) if "sechull" in self.ex.held else ()),
                      *check_invariants(self.ex.invariants, None, config, 0)]:
                self._safety(root, [], f.claim, f.detail)
            for lab in initial_labels(self.adv, positions, self.ex.identify):
                key = self.ex.key(positions, lab)
                if key not in g.index:
                    frontier.append(g.add(key, positions, lab, 0, None, None, root))
        for d in range(self.depth):
            todo = frontier
            if not todo:  # every reachable state was expanded: the graph is closed
                self.stats["complete_depth"] = self.depth
                self.stats["closed"] = True
                break
            if len(g.keys) >= self.max_states:
                self.stats["stopped"] = f"the state budget ({self.max_states}) was spent"
                break
            if time.time() > self.deadline:
                self.stats["stopped"] = "the time budget was spent"
                break
            frontier = []
            complete = True
            for start in range(0, len(todo), self.chunk * 4):
                block = todo[start:start + self.chunk * 4]
                if time.time() > self.deadline or len(g.keys) >= self.max_states:
                    complete = False
                    self.stats["stopped"] = ("the time budget was spent" if time.time() > self.deadline
                                             else f"the state budget ({self.max_states}) was spent")
                    break
                chunks = [[(g.positions[i], g.labels[i], d) for i in block[j:j + self.chunk]]
                          for j in range(0, len(block), self.chunk)]
                results = self.mapper(chunks) if self.mapper else [
                    expand_chunk(self.alg, self.adv, c) for c in chunks]
                flat = [s for res in results for s in res]
                for i, succs in zip(block, flat):
                    for record, positions, labels, key, fails, _case in succs:
                        self.stats["transitions"] += 1
                        for claim, detail in fails:
                            self._safety(g.root[i], g.path(i) + [record], claim, detail)
                        j = g.index.get(key)
                        if j is None:
                            j = g.add(key, positions, labels, d + 1, i, record, g.root[i])
                            frontier.append(j)
                        g.edges[i].append(j)
                if self.progress:
                    self.progress(self.progress_line(time.monotonic() - t0, d))
                if self.until & set(self.found):
                    complete = False
                    self.stats["stopped"] = f"{', '.join(sorted(self.until & set(self.found)))} was found"
                    break
            if not complete:
                break
            self.stats["complete_depth"] = d + 1
        self._cycles()
        self.elapsed = time.monotonic() - t0
        return self.report()

    def progress_line(self, elapsed, d) -> str:
        found = ", ".join(sorted(self.found)) or "nothing"
        rate = len(self.graph.keys) / max(elapsed, 1e-9)
        return (f"[{elapsed:5.1f}s] systematic n={self.n}: depth {d + 1}/{self.depth}, "
                f"{len(self.graph.keys)} states ({rate:.0f}/s); found: {found}")

    # -- lassos --------------------------------------------------------------------
    def _cycles(self, tries: int = 40) -> None:
        """Cycles of the explored graph (the first ``tries`` back edges of a
        depth-first walk), rebuilt as lassos and certified; the shortest valid
        one of them is kept."""
        g = self.graph
        colour = [0] * len(g.keys)  # 0 new, 1 on the stack, 2 done
        back = []
        for root in range(len(g.keys)):
            if g.parent[root] is not None or colour[root]:
                continue
            stack = [(root, 0)]
            colour[root] = 1
            while stack and len(back) < tries:
                v, k = stack[-1]
                if k < len(g.edges[v]):
                    stack[-1] = (v, k + 1)
                    w = g.edges[v][k]
                    if g.gathered(w):
                        continue
                    if colour[w] == 1:
                        back.append([u for u, _ in stack[[u for u, _ in stack].index(w):]])
                    elif colour[w] == 0:
                        colour[w] = 1
                        stack.append((w, 0))
                else:
                    colour[v] = 2
                    stack.pop()
            if len(back) >= tries:
                break
        back.sort(key=lambda c: g.depth[c[0]] + len(c))
        for cycle in back:
            cert = self._lasso(cycle)
            if cert is not None:
                self._keep("non-gathering", cert)
                return

    def _lasso(self, cycle) -> dict | None:
        g = self.graph
        v = cycle[0]
        nodes = g.path_nodes(v)
        steps = [g.step[u] for u in nodes[1:]]
        seen = [g.positions[u] for u in nodes]
        L = len(steps)
        positions, labels = g.positions[v], g.labels[v]
        # the same choices from the concrete configuration, state by state; the
        # cycle is gone round again (its relabelling may hand the turns on) until
        # every robot has acted in the loop
        for _ in range(self.n):
            for nxt in cycle[1:] + [v]:
                for record, pos2, lab2, key, _fails, _case in self.ex.successors(positions, labels):
                    if key == g.keys[nxt]:
                        steps.append(record)
                        positions, labels = pos2, lab2
                        seen.append(pos2)
                        break
                else:
                    return None
            if set().union(*(s["active"] for s in steps[L:])) == set(range(self.n)):
                break
        else:
            return None
        if self.ex.invariant:
            found = labelled_similarity(g.positions[v], g.labels[v], positions, labels,
                                        IDENTIFY[self.ex.identify][0] or "similarity")
        else:
            found = ((Fraction(1), Fraction(0)), False, (Fraction(0), Fraction(0))), list(range(self.n))
        if found is None:
            return None
        sim, perm = found
        cases = list(dict.fromkeys(Analysis(Configuration(p), EXACT).case for p in seen))
        claims = [f.claim for f in refuted_by_loop(self.ex.held, self.n, cases, 0, "", self.adv.multiplicity)]
        try:
            cert = Certificate.non_gathering(**self._base(g.root[v], steps), loop_start=L, permutation=perm,
                                             similarity=sim, claims=claims,
                                             detail=f"configuration {len(steps)} is similar to configuration {L}"
                                             ).to_dict()
            check(cert)  # the independent certifier: nothing unchecked is reported
        except Timeout:  # a loop found is never dropped for a time limit: the search stops, and says why
            raise
        except (Invalid, GatherlabError):
            return None
        return cert

    # -- the answer ------------------------------------------------------------------
    def volume(self) -> dict:
        g = self.graph
        if getattr(self, "_shapes", (None,))[0] != len(g.keys):  # counted once per graph size
            self._shapes = (len(g.keys), len({state_key(p, None) for p, k in zip(g.positions, g.keys)
                                              if k[0] != GATHERED}))
        shapes = self._shapes[1]
        return {"n": self.n, "starts": self.start_kind, "box": self.box if parse_starts(self.start_kind) is None else None,
                "start_classes": len(self.starts), "multisets": self.looked,
                "depth": self.depth, "complete_depth": self.stats["complete_depth"],
                "states": len(g.keys), "shapes": shapes, "transitions": self.stats["transitions"],
                "scheduler": self.adv.scheduler, "fairness_bound": self.adv.bound(self.n),
                "stops": self.adv.stops, "movement": self.adv.movement, "frames": self.adv.frames,
                "multiplicity": self.adv.multiplicity,
                "identified_up_to": self.ex.identify,
                "stopped": self.stats["stopped"], "closed": self.stats["closed"]}

    def report(self) -> dict:
        return {"volume": self.volume(), "words": self.words(), "found": dict(self.found)}

    def words(self) -> str:
        v = self.volume()
        d = v["complete_depth"]
        if d < 0:
            return (f"n = {self.n}: {starts_words(self.start_kind, self.box)}: the time budget was spent "
                    f"enumerating the starts ({v['multisets']} multisets looked at): nothing is claimed")
        reach = ("every depth (no new state after "
                 f"{max(self.graph.depth, default=0)} instants: every reachable state was expanded)"
                 if v["closed"] else f"to depth {d}" if d == v["depth"] else
                 f"to depth {d} only (asked {v['depth']}: {v['stopped']})")
        found = ", ".join(f"{c} ({len(cert['steps'])} instants)" for c, cert in sorted(self.found.items()))
        extra = f", the starts of {self.extra} certificate(s) first" if getattr(self, "extra", 0) else ""
        up_to = {"similarity": "up to similarity", "isometry": "up to isometry (σ fixes a scale)",
                 "proper similarity": "up to proper similarity (common chirality: no mirror)",
                 "proper isometry": "up to proper isometry (common chirality: no mirror; σ fixes a scale)",
                 "homothety": "up to translation and scale (a global frame: no turn, no mirror)",
                 "translation": "up to translation (a global frame: no turn, no mirror; σ fixes a scale)",
                 "exact": "(not identified: the algorithm does not declare frame_invariant)"
                 }[self.ex.identify]
        return (f"n = {self.n}: {starts_words(self.start_kind, self.box)} {up_to} "
                f"({getattr(self, 'grid_classes', v['start_classes'])} classes){extra}; "
                f"{self.adv.words(self.n, self.ex.invariant)}; {reach}: "
                f"{v['states']} states ({v['shapes']} shapes) expanded: "
                + (f"found {found}" if found else "no counterexample"))
