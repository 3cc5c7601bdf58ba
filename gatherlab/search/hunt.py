"""``gatherlab hunt``: an adversarial search for executions that break a claim of
the paper or never gather.

Exact arithmetic throughout. Each episode draws a start from
:data:`~gatherlab.search.starts.SHAPES` and plays an adversary
(:mod:`~gatherlab.search.adversary`) through the engine's own
:func:`~gatherlab.engine.transition`, with every safety monitor on every instant.
An execution that comes back to a configuration similar to an earlier one (same
multiset up to translation, rotation, scale, reflection and a relabelling of the
robots), along a loop that stays legal and fair when repeated forever, is written
as a non-gathering certificate; a safety claim that fails is written as a finite
trace. ``gatherlab certify`` re-checks both on its own.
"""
from __future__ import annotations

import math
import re
import time
from collections import deque
from dataclasses import dataclass, field
from fractions import Fraction
from pathlib import Path

import numpy as np

from .._random import check_seed, draw_seed
from ..algorithms.base import capabilities, check_detection, get_algorithm
from ..claims.artefact import artefact
from ..claims.certificate import Certificate
from ..claims.certify import Invalid, check
from ..claims.monitors import (CLAIMS, SAFETY, Analysis, check_configuration, check_invariants, check_transition,
                               refuted_by_loop)
from ..engine.backends import bits
from ..engine.transition import apply_moves, decide
from ..errors import GatherlabError, suggest
from ..experiments.runspec import DEFAULTS
from ..policies.schedulers import SCHEDULERS, make_scheduler
from ..geometry.kernel import ExactKernel, exact_str, parse_number
from ..model.configuration import Configuration
from ..model.view import detection_at_least
from .adversary import choose_active, choose_stops, make_frame, palette, step_record
from .async_hunt import COMPLETE, AsyncHunt
from .bivalent import bivalent_certificate
from .exhaustive import Exhaustive
from .pools import EXECUTORS, MAX_JOBS, DaskPool, ProcessPool, check_executor  # noqa: F401 (the hunt's names)
from ..claims.replay import compare_float
from ..geometry.canonical import canonical_form
from ..geometry.similarity import find_similarity, scale2
from .starts import SHAPES, hunt_start, line_starts
from .store import Store
from .systematic import STOPS, Adversary, Systematic, default_depth, expand_chunk, parse_starts

SEARCHES = ("auto", "systematic", "random")
AUTO_SYSTEMATIC_MAX_N = 3  # the default search is systematic first for n up to this
AUTO_MAX_STATES = 3000  # and expands at most this many states
DEFAULT_EPISODES = 200  # random episodes when --episodes is not given
MAX_EPISODES = 10 ** 9
CHUNK = 4  # episodes a worker runs per task

EXACT = ExactKernel()
TOLERANCE = 1e-9  # of the float replays
MAX_NS, MAX_N = 1000, 10_000  # robot counts a hunt takes, and their size


def _s(x) -> str:
    return exact_str(Fraction(x))


@dataclass
class Episode:
    n: int
    shape: str
    initial: list
    steps: list = field(default_factory=list)  # dicts: active, stops, frames
    configs: list = field(default_factory=list)
    cases: list = field(default_factory=list)
    end: str = ""
    shapes: dict = field(default_factory=dict)  # canonical form up to similarity -> indices in configs
    indexed: int = 0  # configs[:indexed] are in shapes


@dataclass
class Stats:
    episodes: int = 0
    instants: int = 0
    gathered: int = 0
    unfinished: int = 0
    too_large: int = 0
    cycles: int = 0
    bivalent: int = 0  # episodes from a bivalent start (they end in any of the ways below)
    cut: int = 0  # episodes the wall budget ended before their end (counted in episodes too)
    broken: int = 0  # episodes that ended on a broken safety claim (a certificate)


def parse_ns(text) -> list[int]:
    """'5', '3-9' or '3,5,7' as a list of robot counts."""
    if isinstance(text, int) and not isinstance(text, bool):
        text = str(text)
    elif isinstance(text, (list, tuple)) and all(isinstance(v, int) and not isinstance(v, bool) for v in text):
        text = ",".join(map(str, text))
    out = []
    if not re.fullmatch(r"\s*[0-9]+(\s*-\s*[0-9]+)?(\s*,\s*[0-9]+(\s*-\s*[0-9]+)?)*\s*", str(text)) \
            or len(str(text)) > 200:
        raise GatherlabError(f"--n must be a number, a range such as 3-9 or a list such as 3,5,7; got {str(text)[:40]!r}")
    try:
        for part in str(text).split(","):
            if "-" in part.strip()[1:]:
                a, b = part.split("-", 1)
                lo, hi = int(a), int(b)
                if hi < lo:
                    raise GatherlabError(f"--n: the range {part.strip()} is empty (it ends below its start)")
                if hi - lo + 1 > MAX_NS or hi > MAX_N:
                    raise GatherlabError(f"--n: the hunt takes at most {MAX_NS} robot counts of at most {MAX_N} "
                                         f"robots (exact small starts), got {text!r}")
                out.extend(range(lo, hi + 1))
            else:
                out.append(int(part))
    except GatherlabError:
        raise
    except ValueError:
        raise GatherlabError(f"--n must be a number, a range such as 3-9 or a list such as 3,5,7; got {text!r}") from None
    if not out or min(out) < 2:
        raise GatherlabError(f"--n: the hunt needs n >= 2, got {text!r}")
    if len(out) > MAX_NS or max(out) > MAX_N:
        raise GatherlabError(f"--n: the hunt takes at most {MAX_NS} robot counts of at most {MAX_N} robots "
                             f"(exact small starts), got {text!r}")
    return out


def certificate_starts(folder) -> dict[int, list]:
    """``n -> [(file name, start)]`` of every certificate in ``folder`` (artefacts
    and index files are skipped; a file that is not a certificate is an error)."""
    path = Path(folder)
    if not path.is_dir():
        raise GatherlabError(f"--from {folder}: not a folder")
    out: dict[int, list] = {}
    for f in sorted(path.glob("*.json")):
        if f.name == "index.json" or f.name.startswith("artefact") or "--artefact" in f.name:
            continue
        d = Certificate.load(f).to_dict()  # an ASYNC certificate's start is a start too
        pos = tuple((Fraction(x), Fraction(y)) for x, y in d["initial"])
        out.setdefault(len(pos), []).append((f.name, pos))
    if not out:
        raise GatherlabError(f"--from {folder}: no certificate in it")
    return out


class _Done(Exception):
    """The lattice walk replaces the other searches."""


def lattice_models(alg) -> list[tuple]:
    """The models of ``--lattice``, weakest adversary first: FSYNC, round-robin,
    SSYNC; rigid, then non-rigid moves; global frames, common chirality, then
    full disorientation; strong, then weak multiplicity detection where the
    algorithm allows it."""
    mults = ["strong"] + (["weak"] if detection_at_least("weak", alg.requires) else [])
    return [(s, m, f, d) for s in ("fsync", "round-robin", "ssync") for m in ("rigid", "non-rigid")
            for f in ("global", "chirality", "random") for d in mults]


def model_name(sched, movement, frames, mult) -> str:
    return (f"{ {'fsync': 'FSYNC', 'round-robin': 'round-robin', 'ssync': 'SSYNC'}[sched] }, "
            f"{movement} moves, "
            f"{ {'global': 'global frames', 'chirality': 'common chirality', 'random': 'any frames'}[frames] }, "
            f"{mult} multiplicity")


def _hunt_scheduler(name, search: str, lattice: bool, fairness_bound) -> str:
    """A scheduler the random episodes can take (the systematic search and the
    lattice enumerate every schedule of their models themselves)."""
    if not isinstance(name, str) or name not in SCHEDULERS:
        raise GatherlabError(f"--scheduler: unknown scheduler {suggest(str(name), SCHEDULERS)}")
    cls = SCHEDULERS[name]
    if "ssync" not in cls.timings:
        raise GatherlabError(f"--scheduler {name} schedules ASYNC events only; the hunt takes SSYNC schedulers")
    if name == "replay":
        raise GatherlabError("--scheduler replay plays a file of activation sets: run it with gatherlab run")
    if search == "systematic" or lattice:
        raise GatherlabError("--scheduler is for the random episodes: the systematic search and --lattice "
                             "enumerate every schedule of their models")
    if fairness_bound is not None and "fairness_bound" not in getattr(cls, "options", ()):
        raise GatherlabError(f"--fairness-bound does not apply to the {name} scheduler (it states its own)")
    return name


class Interrupted(Exception):
    """Ends a hunt from outside (the CLI raises it on SIGTERM) with an exit code."""

    from_signal = True  # (a plugin's code it stops is not blamed for it)

    def __init__(self, code: int = 143):
        super().__init__(f"interrupted ({code})")
        self.code = code


class Hunt:
    def __init__(self, algorithm="dieudonne-petit", ns="3-9", *, movement="non-rigid", sigma=None,
                 frames="random", multiplicity="strong", force=False, fairness_bound=None,
                 seed=None, budget=None, episodes=None, out=None, max_steps=40, max_bits=512,
                 shapes=None, tries=4, lookahead=1, progress=None, overwrite=False, search="auto",
                 box=None, depth=None, max_states=200_000, stops="full", jobs=1, executor="process",
                 address=None, lattice=False, starts="box", seed_from=None, partial_depth=2, scheduler=None):
        self.alg = get_algorithm(algorithm)
        self.ns = parse_ns(ns)
        if movement not in ("non-rigid", "rigid"):
            raise GatherlabError(f"--movement for the hunt is non-rigid or rigid, got {movement!r}")
        self.rigid = movement == "rigid"
        if sigma is not None and self.rigid:
            raise GatherlabError("--sigma does not apply to rigid moves (every move reaches its destination)")
        try:
            # under rigid moves σ only fills the certificates' model: 1/64 as for non-rigid
            self.sigma = parse_number("1/64" if sigma is None else sigma, where="sigma")
        except GatherlabError:
            raise GatherlabError(f"--sigma must be a number such as 1/64, got {sigma!r}") from None
        if self.sigma <= 0:
            raise GatherlabError(f"--sigma must be > 0, got {sigma}")
        if frames == "fixed":
            # the adversary hands out a frame per activation; a loop with a
            # relabelling would give robots other frames on the next pass
            raise GatherlabError("--frames fixed is not supported by the hunt (its loops relabel robots, "
                                 "which would change their fixed frames); use random, chirality or global")
        if frames not in ("random", "chirality", "global"):
            raise GatherlabError(f"--frames for the hunt is random, chirality or global, got {frames!r}")
        self.frames, self.palette = frames, palette(frames)
        check_detection(self.alg, multiplicity, force)
        self.multiplicity = multiplicity
        self.fairness_bound = fairness_bound
        # a registered SSYNC scheduler gives every instant's active robots (the adversary keeps
        # the frames and the stops); None: the adversary chooses them too
        self.scheduler = None if scheduler is None else _hunt_scheduler(scheduler, search, lattice, fairness_bound)
        # the wall budget is an outer guard only: the volume searched is counted
        # (episodes, states, depth), and an answer the budget cut says so
        if budget is not None and (isinstance(budget, bool) or not isinstance(budget, (int, float))
                                   or not 0 < budget < math.inf):
            raise GatherlabError(f"--budget must be a finite number of seconds > 0, got {budget!r}")
        self.budget = None if budget is None else float(budget)
        if episodes is not None and (isinstance(episodes, bool) or not isinstance(episodes, int)
                                     or not 1 <= episodes <= MAX_EPISODES):
            raise GatherlabError(f"--episodes must be an integer in [1, {MAX_EPISODES:,}], got {str(episodes)[:30]}")
        self.episodes = DEFAULT_EPISODES if episodes is None else int(episodes)
        self.seed = draw_seed() if seed is None else check_seed(seed)
        self.rng = self._episode_rng(0)
        if search not in SEARCHES:
            raise GatherlabError(f"--search is one of {', '.join(SEARCHES)} (exhaustive: the event core's, "
                                 f"hunt --search exhaustive), got {search!r}")
        self.search = search
        if stops not in STOPS:
            raise GatherlabError(f"--stops is full or all, got {stops!r}")
        if stops == "all" and self.rigid:
            raise GatherlabError("--stops all needs non-rigid moves (rigid moves always reach their destination)")
        self.stops = stops
        for name, v, lo in (("--box", box, 1), ("--depth", depth, 1), ("--max-states", max_states, 1),
                            ("--jobs", jobs, 1), ("--lookahead", lookahead, 1), ("--tries", tries, 1)):
            if v is not None and (isinstance(v, bool) or not isinstance(v, int) or v < lo):
                raise GatherlabError(f"{name} must be an integer >= {lo}, got {v!r}")
        if jobs > MAX_JOBS:
            raise GatherlabError(f"--jobs is at most {MAX_JOBS}, got {jobs}")
        if box is not None and box > 6:
            raise GatherlabError(f"--box is at most 6 (the starts are every multiset of the box), got {box}")
        self.box, self.depth, self.max_states = box, depth, int(max_states)
        if isinstance(partial_depth, bool) or not isinstance(partial_depth, int) or partial_depth < 1:
            raise GatherlabError(f"--partial-depth must be an integer >= 1, got {partial_depth!r}")
        self.partial_depth = partial_depth
        self.jobs = int(jobs)
        check_executor(executor, address)
        self.executor, self.address = executor, address
        self.lattice = bool(lattice)
        if self.lattice and not any(n % 2 for n in self.ns):
            raise GatherlabError("--lattice searches odd n (for even n the bivalent start already "
                                 "breaks every algorithm)")
        parse_starts(starts)
        starts, shapes = line_starts(self.alg, starts, shapes)
        self.start_kind = starts
        # the starts of a folder of certificates: searched first by the systematic
        # search, and a start shape of their own for the episodes
        self.seed_starts = (dict(seed_from) if isinstance(seed_from, dict)
                            else certificate_starts(seed_from) if seed_from else {})
        if self.seed_starts:
            self.shapes = list(dict.fromkeys(["certificates"] + list(shapes or SHAPES)))
        self.first_failure: dict[tuple, dict] = {}  # (claim, n) -> the first lattice model that breaks it
        self.out = Path(out) if out else None
        self.parameters = {"algorithm": self.alg.name, "seed": self.seed, "n": self.ns,
                           "movement": movement, "frames": frames, "multiplicity": multiplicity,
                           **({"scheduler": self.scheduler} if self.scheduler else {})}
        # an unusable folder fails now, not after the search; files go out as found
        self.store = Store(self.out, overwrite=overwrite, about=self.parameters) if self.out else None
        self.deadline = float("inf")
        self.cut: list[str] = []  # what the wall budget left unsearched (empty: the answer is complete)
        self.interrupted: int | None = None
        self.max_steps, self.max_bits = int(max_steps), int(max_bits)
        if not self.seed_starts:
            self.shapes = list(shapes or SHAPES)
        self.tries, self.lookahead = int(tries), int(lookahead)
        self.invariant = capabilities(self.alg).frame_invariant
        # the claims the algorithm is held to (Algorithm 1's lemmas for it and the algorithms on its rules)
        self.held = capabilities(self.alg).claims
        self.safety = {c: SAFETY[c] for c in SAFETY if c in self.held}
        self.invariants = capabilities(self.alg).invariants  # the algorithm's own, watched as its claims
        self.labels = {**CLAIMS, **{inv.claim: inv.label for inv in self.invariants}}
        self._cache: dict = {}
        self.progress = progress
        self.stats = {n: Stats() for n in self.ns}
        self.found: dict[tuple, dict] = {}   # (claim, n) -> certificate (shortest)
        self.artefacts: list[dict] = []
        self.impossibility: dict[int, dict] = {}
        self.systematic: list[dict] = []  # the volume of every systematic search
        self.seen_shapes: set[int] = set()  # hashes of the canonical forms the episodes met
        # what a worker process needs to run the same episodes
        self.params = {"algorithm": self.alg.name, "ns": self.ns, "movement": movement, "sigma": _s(self.sigma),
                       "frames": frames, "multiplicity": multiplicity, "force": force,
                       "fairness_bound": fairness_bound, "seed": self.seed, "max_steps": self.max_steps,
                       "max_bits": self.max_bits, "shapes": self.shapes, "tries": self.tries,
                       "lookahead": self.lookahead, "seed_from": self.seed_starts or None,
                       "scheduler": self.scheduler}
        if self.rigid:
            self.params["sigma"] = None

    def _episode_rng(self, k: int):
        """Episode k's own stream: the same episode whatever process runs it."""
        return np.random.default_rng(np.random.SeedSequence(self.seed, spawn_key=(k,)))

    # -- certificates -----------------------------------------------------
    def model(self, n) -> dict:
        return {"scheduler": self.scheduler or "ssync-adversary", "fairness_bound": self.bound(n),
                "movement": "rigid" if self.rigid else "non-rigid",
                "sigma": [_s(self.sigma)] * n, "multiplicity": self.multiplicity, "frames": self.frames}

    def bound(self, n) -> int:
        if self.scheduler is not None:  # the scheduler's own stated bound
            return int(self._make_scheduler(n, np.random.default_rng(0)).bound)
        return int(self.fairness_bound or 2 * n)

    def _make_scheduler(self, n: int, rng):
        cls = SCHEDULERS[self.scheduler]
        options = {o: (self.fairness_bound if o == "fairness_bound" else DEFAULTS.get(o))
                   for o in getattr(cls, "options", ())}
        return make_scheduler(self.scheduler, n, rng, **options)

    def _base(self, ep: Episode, steps) -> dict:
        """The arguments every certificate of an episode shares."""
        return {"algorithm": self.alg.name, "n": ep.n, "model": self.model(ep.n), "start_shape": ep.shape,
                "initial": ep.initial, "steps": steps, "seed": self.seed}

    def _safety(self, ep: Episode, steps, failure) -> dict:
        return Certificate.safety(**self._base(ep, steps), claim=failure.claim, instant=failure.instant,
                                  label=self.labels[failure.claim], detail=failure.detail).to_dict()

    def _record(self, key, steps: int, build):
        """Keep the shortest certificate of each (claim, n); ``build`` makes it
        (through :class:`~gatherlab.claims.certificate.Certificate`) only when kept."""
        old = self.found.get(key)
        if old is None or steps < len(old["steps"]):
            self.found[key] = build()
            if self.store:
                claim, n = key
                self.store.put(f"{claim}-n{n}", f"{claim}-n{n}", self.found[key])

    # -- one episode ------------------------------------------------------
    def episode(self, n: int, shape: str, k: int | None = None) -> Episode:
        """One episode; ``k`` (the episode's number) picks its own random stream."""
        if k is not None:
            self.rng = self._episode_rng(k)
        rng = self.rng
        if shape == "certificates":
            mine = self.seed_starts.get(n) or []
            if not mine:
                shape = "clusters"  # no certificate of this n
            else:
                label, pos = mine[int(rng.integers(len(mine)))]
                shape = f"the start of {label}"
        start = list(pos) if shape.startswith("the start of") else hunt_start(shape, n, rng)
        ep = Episode(n, shape, start)
        config = Configuration(tuple(start))
        ep.configs.append(config)
        stats = self.stats[n]
        if config.is_bivalent:
            stats.bivalent += 1
        an = Analysis(config, EXACT)
        for f in [*(check_configuration(config, 0, EXACT, analysis=an) if "sechull" in self.held else ()),
                  *check_invariants(self.invariants, None, config, 0)]:
            self._record((f.claim, n), 0, lambda f=f: self._safety(ep, [], f))
        idle = [0] * n
        bound = self.bound(n)
        sigma = [self.sigma] * n
        gathered_for = 0
        sched = None if self.scheduler is None else self._make_scheduler(n, rng)
        for t in range(self.max_steps):
            if time.time() > self.deadline:  # the budget holds inside an episode too
                ep.end = "cut by the budget"
                stats.cut += 1
                break
            if config.is_gathered:
                gathered_for += 1
                if gathered_for > 2:
                    ep.end = "gathered"
                    break
            # try a few moves of the adversary (random moves first, then every "one
            # point's robots all go the whole way"); keep one that breaks a claim if
            # there is one, otherwise, half of the time, the one that scores best
            # (see _score: what the lookahead finds, robots kept on the SEC, whole
            # moves), else the first
            tries = []
            if sched is not None:  # the scheduler's robots: the adversary tries frames and stops for them
                given = {int(i) for i in sched.active(t)}
                plans: list = [None] * self.tries + [given]
            else:
                given = None
                forced = {i for i in range(n) if idle[i] >= bound - 1}
                plans = [None] * self.tries + [
                    {i for i in range(n) if config.positions[i] == p} | forced for p in config.points]
            for group in plans:
                active, specs, lam, step = self._try(config, idle, bound, sigma, group, given)
                after = Analysis(step.after, EXACT)
                fails = check_transition(step, t, EXACT, claims=self.safety, invariants=self.invariants, before=an, after=after)
                tries.append((active, specs, lam, step, after, fails))
                if fails:
                    break
            if tries[-1][5]:
                chosen = tries[-1]
            elif rng.random() < 0.5:
                scores = [self._score(ep, c, idle, bound, sigma, t) for c in tries]
                chosen = tries[scores.index(max(scores))]
            else:
                chosen = tries[0]
            active, specs, lam, step, after, fails = chosen
            for i in range(n):
                idle[i] = 0 if i in active else idle[i] + 1
            ep.steps.append(step_record(active, lam, specs))
            ep.cases.append(step.case)
            stats.instants += 1
            config, an = step.after, after
            ep.configs.append(config)
            if fails:
                for f in fails:
                    self._record((f.claim, n), len(ep.steps), lambda f=f: self._safety(ep, list(ep.steps), f))
                ep.end = "claim failed"
                break
            if max(bits(p) for p in config.points) > self.max_bits:
                ep.end = "exact numbers too large"
                stats.too_large += 1
                break
            if not config.is_gathered and self._loop(ep):
                stats.cycles += 1
                ep.end = "non-gathering loop"
                break
        else:
            ep.end = ep.end or ("gathered" if config.is_gathered else "unfinished")
        if ep.end == "gathered":
            stats.gathered += 1
        elif ep.end == "unfinished":
            stats.unfinished += 1
        elif ep.end == "claim failed":
            stats.broken += 1
        stats.episodes += 1
        return ep

    def _score(self, ep: Episode, cand, idle, bound, sigma, t) -> tuple:
        """How promising a candidate move is: (what ``lookahead - 1`` further random
        instants find — 2 a broken claim, 1 a shape the episode met before, 0
        nothing —, robots on the SEC after it, whether every move is whole)."""
        active, _specs, lam, step, after, _fails = cand
        on_sec = sum(1 for p in step.after.positions if after.on_sec(p))
        whole = all(v == 1 for v in lam.values())
        ahead = 0
        # (with a scheduler of its own the next instants are the scheduler's: no lookahead)
        if self.lookahead > 1 and not step.after.is_gathered and self.scheduler is None:
            seen = {canonical_form(c.positions) for c in ep.configs}
            config, an = step.after, after
            idle = [0 if i in active else idle[i] + 1 for i in range(config.n)]
            for u in range(self.lookahead - 1):
                a2, _, _, st = self._try(config, idle, bound, sigma)
                an2 = Analysis(st.after, EXACT)
                if check_transition(st, t + 1 + u, EXACT, claims=self.safety, invariants=self.invariants, before=an, after=an2):
                    ahead = 2
                    break
                if st.after.is_gathered:
                    break
                if canonical_form(st.after.positions) in seen:
                    ahead = 1
                    break
                idle = [0 if i in a2 else idle[i] + 1 for i in range(config.n)]
                config, an = st.after, an2
        return (ahead, on_sec, whole)

    def _decide(self, config, r, spec):
        """Look and Compute for robot r in the frame ``spec``. Robots on one point
        in one frame see one view, so it is computed once per configuration; an
        algorithm that declares itself frame-invariant decides the same in every
        frame unless it breaks a tie, so its untied decisions are shared by all
        frames (``check-algorithm`` tests the declaration of the registered ones;
        ``certify`` replays every frame a certificate records)."""
        cache = self._cache
        if cache.get("config") is not config:
            cache.clear()
            cache["config"] = config
        p = config.positions[r]
        hit = cache.get((p, spec)) or cache.get(p)
        if hit is None:
            decision, dest = decide(config, r, make_frame(p, spec), self.alg, EXACT, self.multiplicity)
            hit = (decision, dest)
            cache[(p, spec)] = hit
            if self.invariant and not decision.tie:
                cache[p] = hit
        return hit

    def _try(self, config, idle, bound, sigma, group=None, given=None):
        """One candidate move of the adversary: random, or ``group`` active with
        full moves; ``given``: the scheduler's active robots, with random stops."""
        rng, n = self.rng, config.n
        active = group if group is not None else given if given is not None else choose_active(
            rng, n, idle, bound, config)
        specs = {r: self.palette[int(rng.integers(len(self.palette)))] for r in active}
        decided = [(r, *self._decide(config, r, specs[r])) for r in sorted(active)]
        moves = {r: (config.positions[r], d) for r, _, d in decided}
        lam = ({r: Fraction(1) for r in active} if group is not None
               else choose_stops(rng, config, moves, sigma, self.rigid))
        return active, specs, lam, apply_moves(config, decided, kernel=EXACT, stop=lambda r, q, d: lam[r])

    def _loop(self, ep: Episode) -> bool:
        """Is the last configuration similar to an earlier one along a loop that is
        legal and fair forever? If so, record the certificate."""
        last = ep.configs[-1]
        n = ep.n
        form = None
        while ep.indexed < len(ep.configs):  # the shape of every configuration, computed once
            form = canonical_form(ep.configs[ep.indexed].positions)
            ep.shapes.setdefault(form, []).append(ep.indexed)
            ep.indexed += 1
        if form is None:
            form = canonical_form(last.positions)
        same = [i for i in ep.shapes[form] if i < len(ep.configs) - 1]
        for i in reversed(same):  # only the configurations of the same shape, the latest first
            old = ep.configs[i]
            found = find_similarity(old.positions, last.positions)
            if not found:
                continue
            sim, perm = found
            loop = ep.steps[i:]
            if set().union(*(s["active"] for s in loop)) != set(range(n)):
                continue  # not every robot acts in a pass: unfair if repeated
            if scale2(sim) < 1 and self._has_partial(ep, i):
                continue  # a partial stop of length >= σ cannot repeat at a smaller scale
            cases = list(dict.fromkeys(ep.cases))
            claims = [f.claim for f in refuted_by_loop(self.held, n, cases + [Analysis(last, EXACT).case], 0, "")]

            def build(i=i, perm=perm, sim=sim, claims=claims):
                return Certificate.non_gathering(
                    **self._base(ep, list(ep.steps)), loop_start=i, permutation=perm, similarity=sim, claims=claims,
                    detail=f"configuration {len(ep.configs) - 1} is similar to configuration {i}").to_dict()
            if self.scheduler is not None:  # repeated with its relabelling, is it still the scheduler's schedule?
                try:
                    check(build())
                except Invalid:
                    continue
            self._record(("non-gathering", n), len(ep.steps), build)
            return True
        return False

    @staticmethod
    def _has_partial(ep: Episode, i: int) -> bool:
        for s, before, after in zip(ep.steps[i:], ep.configs[i:], ep.configs[i + 1:]):
            for r, v in s["stops"].items():
                if Fraction(v) != 1 and after.positions[int(r)] != before.positions[int(r)]:
                    return True
        return False

    # -- even n: the impossibility from a bivalent start -----------------
    def bivalent_adversary(self, n: int) -> dict:
        """For any algorithm: from a bivalent start, a loop that never gathers."""
        cert = bivalent_certificate(self.alg, n, self.multiplicity, self.sigma, self.seed, self.model(n))
        self.impossibility[n] = cert
        if self.store:
            self.store.put(f"bivalent-n{n}", f"bivalent-n{n}", cert)
        return cert

    # -- float replay -------------------------------------------------------
    def float_check(self, cert: dict):
        diff = compare_float(cert, self.alg, self.multiplicity, TOLERANCE)
        if diff:
            self.artefacts.append(artefact(cert, diff, TOLERANCE))
            if self.store:
                j = len(self.artefacts) - 1
                self.store.put(f"artefact-{j}", f"artefact-{j}", self.artefacts[-1])

    # -- the search ------------------------------------------------------------
    def run(self) -> dict:
        """Search the counted volume (the systematic search's starts, depth and
        states, then ``episodes`` random episodes), unless the wall budget (an
        outer guard, none by default) or an interrupt (KeyboardInterrupt,
        :class:`Interrupted`) ends it first: what was found is on disk as it was
        found, the summary is written either way, and an answer cut short says so
        (``complete`` is false, ``cut`` says what was not searched).

        First the systematic search of every odd n it applies to (``search``:
        auto for n <= 3 with at most AUTO_MAX_STATES states, systematic for every
        odd n, random for none), then the random episodes (none when
        ``search="systematic"``)."""
        t0 = time.monotonic()
        self.deadline = float("inf") if self.budget is None else time.time() + self.budget
        self.t0 = t0
        pool = None
        try:
            for n in self.ns:
                # the impossibility hands the two groups frames turned by 180°: not
                # an execution of the global-frame model
                if n % 2 == 0 and self.frames != "global" and self.scheduler is None:
                    self.bivalent_adversary(n)  # (its schedule is the adversary's, not a given scheduler's)
            pool = self._pool()
            if self.lattice:
                self.run_lattice(pool)
                raise _Done
            systematic = [n for n in self.ns if n % 2 == 1 and self.scheduler is None and (
                self.search == "systematic" or (self.search == "auto" and n <= AUTO_SYSTEMATIC_MAX_N))]
            # in auto mode the systematic search expands at most AUTO_MAX_STATES
            # states (a counted volume: the same answer on any machine)
            for n in systematic:
                self.run_systematic(n, pool, self.deadline)
            if self.search != "systematic":
                self.run_episodes(pool)
            for cert in list(self.found.values()):
                self.float_check(cert)
        except _Done:
            pass
        except KeyboardInterrupt:
            self.interrupted = 130
        except Interrupted as e:
            self.interrupted = e.code
        finally:
            if pool is not None:
                pool.close(interrupted=self.interrupted is not None)
        rep = self.report(time.monotonic() - t0)
        if self.store:
            self.store.finish(rep)
        return rep

    def _pool(self):
        if self.executor == "dask":
            return DaskPool(self.address)
        if self.jobs > 1:
            return ProcessPool(self.jobs)
        return None

    def run_systematic(self, n: int, pool, deadline: float) -> None:
        """The systematic search of n (whole moves; then every stop kind when
        ``stops="all"``), its findings recorded as the episodes' are."""
        passes = ["full"] + (["all"] if self.stops == "all" else [])
        for stops in passes:
            adv = Adversary(scheduler="ssync", stops=stops, movement="rigid" if self.rigid else "non-rigid",
                            frames=self.frames, multiplicity=self.multiplicity,
                            fairness_bound=self.fairness_bound, sigma=self.sigma)
            mapper = None
            if pool is not None:
                mapper = lambda chunks, adv=adv, name=self.alg.name: pool.map(  # noqa: E731
                    expand_chunk, [(name, adv, c) for c in chunks])
            depth = self.partial_depth if stops == "all" else (
                self.depth if self.depth is not None else default_depth(n))
            box = self.box if self.box is not None else (None if stops == "full" else 1)
            states = self.max_states if self.search == "systematic" else min(self.max_states, AUTO_MAX_STATES)
            sy = Systematic(self.alg, n, adv, box=box, depth=depth, max_states=states,
                            deadline=deadline, mapper=mapper, seed=self.seed,
                            progress=self._systematic_progress, starts=self.start_kind,
                            extra_starts=self.seed_starts.get(n, ()))
            rep = sy.run()
            self._time_cut(rep, f"the systematic search of n = {n}{', every stop kind' if stops == 'all' else ''}")
            self.systematic.append({**rep["volume"], "words": rep["words"],
                                    "found": sorted(rep["found"]), "seconds": round(sy.elapsed, 2)})
            for claim, cert in rep["found"].items():
                self._record((claim, n), len(cert["steps"]), lambda cert=cert: cert)

    def run_lattice(self, pool) -> None:
        """The weakest model that breaks each claim: the systematic search in every
        model of :func:`lattice_models`, weakest first; each claim's first failure
        is kept with its certificate, every model's volume is reported."""
        models = lattice_models(self.alg)
        ns = [n for n in self.ns if n % 2 == 1]
        todo = [(n, m) for n in ns for m in models]
        # non-rigid models: whole moves first (deep, up to similarity), then every stop kind
        todo = [(n, m, stops) for n, m in todo for stops in (["full"] if m[1] == "rigid" else ["full", "all"])]
        for n, (sched, movement, frames, mult), stops in todo:
            adv = Adversary(scheduler=sched, stops=stops, movement=movement, frames=frames, multiplicity=mult,
                            fairness_bound=self.fairness_bound, sigma=self.sigma)
            mapper = None if pool is None else (lambda chunks, adv=adv, name=self.alg.name: pool.map(
                expand_chunk, [(name, adv, c) for c in chunks]))
            if time.time() > self.deadline:
                self.cut.append(f"the models of the walk from {model_name(sched, movement, frames, mult)} "
                                f"(n = {n}{', every stop kind' if stops == 'all' else ''}) on")
                return
            depth = self.partial_depth if stops == "all" else (
                self.depth if self.depth is not None else default_depth(n))
            box = self.box if self.box is not None else (None if stops == "full" else 1)
            states = self.max_states if self.search == "systematic" else min(self.max_states, AUTO_MAX_STATES)
            sy = Systematic(self.alg, n, adv, box=box, depth=depth, max_states=states,
                            deadline=self.deadline, mapper=mapper, seed=self.seed,
                            progress=self._systematic_progress,
                            starts=self.start_kind, extra_starts=self.seed_starts.get(n, ()))
            rep = sy.run()
            name = model_name(sched, movement, frames, mult)
            self._time_cut(rep, f"the systematic search of n = {n} in {name}"
                                f"{', every stop kind' if stops == 'all' else ''}")
            broken = []
            for claim, cert in rep["found"].items():
                broken += [claim] + list(cert.get("claims", []))
                for c in [claim] + list(cert.get("claims", [])):
                    if (c, n) not in self.first_failure:
                        file = None
                        if self.store:
                            tag = f"lattice-{claim}-n{n}-{sched}-{movement}-{frames}-{mult}"
                            self.store.put(tag, tag, cert)
                            file = self.store.path(tag)
                        self.first_failure[(c, n)] = {"model": name, "certificate": file,
                                                      "instants": len(cert["steps"])}
                self._record((claim, n), len(cert["steps"]), lambda cert=cert: cert)
            self.systematic.append({**rep["volume"], "words": rep["words"], "model": name,
                                    "found": sorted(set(broken)), "seconds": round(sy.elapsed, 2)})
        self.run_async_rungs(ns)

    def _time_cut(self, rep: dict, what: str) -> None:
        """Notes a systematic search the wall budget cut (its words say how deep it got)."""
        stopped = rep["volume"].get("stopped") or ""
        if stopped.startswith("the time budget"):
            d = rep["volume"]["complete_depth"]
            self.cut.append(f"{what} ({'its starts not all enumerated' if d < 0 else f'complete to depth {d}'}"
                            f" of {rep['volume']['depth']})")

    #: the ASYNC rungs of the lattice: random ASYNC episodes per odd n, where the exhaustive search found nothing
    ASYNC_EPISODES = 100

    def run_async_rungs(self, ns) -> None:
        """The lattice beyond SSYNC: 1-ASYNC, then ASYNC (non-rigid moves, any
        frames). Each rung is searched exhaustively first (every start of the
        box [-1, 1]², every event order, lc-atomic, moves cut at {σ, 1/2, whole},
        as many states as an SSYNC model of the walk); where that finds nothing,
        by the ASYNC hunt's random episodes. Every volume is stated."""
        exact = not capabilities(self.alg).float_only
        for n in ns:
            for k in (1, None):
                name = f"{'1-ASYNC' if k == 1 else 'ASYNC'}, non-rigid moves, any frames, strong multiplicity"
                if time.time() > self.deadline:
                    self.cut.append(f"the ASYNC rungs from {name} (n = {n}) on")
                    return
                t0 = time.monotonic()
                found: dict = {}
                words = []
                watched: set = set()
                if exact and n <= 6:
                    states = self.max_states if self.search == "systematic" else min(self.max_states, AUTO_MAX_STATES)
                    ex = Exhaustive(self.alg, n, movement="non-rigid", k=k, max_states=states, box=1,
                                    sigma=self.sigma, deadline=self.deadline, until={"closure", "cas1"})
                    rep = ex.run()
                    words.append(rep["words"])
                    if not rep["complete"]:
                        self.cut.append(f"the exhaustive search of {name} (n = {n}): complete to depth "
                                        f"{rep['volume']['complete_depth']} only")
                    found = {claim: cert for claim, cert in sorted(rep["found"].items())}
                    watched = set(rep["volume"]["claims"])
                if not exact or n > 6 or not watched <= set(found):  # the episodes, for what is still unbroken
                    rep = AsyncHunt(self.alg, [n], episodes=self.ASYNC_EPISODES, seed=self.seed or 0, k=k,
                                    deadline=self.deadline).run()
                    words.append(rep["words"][0])
                    if not rep["complete"]:
                        self.cut.append(f"{name} (n = {n}): {rep['volume'][0]['episodes_run']} of "
                                        f"{self.ASYNC_EPISODES} episodes")
                    for cert in rep["found"].values():
                        found.setdefault(cert["claim"], cert)
                for claim, cert in found.items():
                    if (claim, n) not in self.first_failure:
                        file = None
                        if self.store:
                            key = f"lattice-async-{claim}-n{n}-{'k1' if k == 1 else 'async'}"
                            self.store.put(key, key, cert)
                            file = self.store.path(key)
                        self.first_failure[(claim, n)] = {"model": name, "certificate": file,
                                                          "instants": len(cert["events"]), "unit": "events"}
                self.systematic.append({"n": n, "model": name, "words": "; then ".join(words),
                                        "found": sorted(found), "seconds": round(time.monotonic() - t0, 2)})

    def _systematic_progress(self, line: str) -> None:
        if self.progress and time.monotonic() - getattr(self, "_last", 0) >= 2:
            self._last = time.monotonic()
            self.progress(line)

    def run_episodes(self, pool) -> None:
        """Random episodes, numbered from 0; each has its own stream, so the same
        seed and episode count give the same findings whatever the number of
        jobs: results are taken in the episodes' order."""
        last = time.monotonic()
        k = 0
        if pool is None:
            while time.time() < self.deadline and k < self.episodes:
                self._merge(run_episodes_here(self, [k]))
                k += 1
                if self.progress and time.monotonic() - last >= 2:
                    last = time.monotonic()
                    self.progress(self.progress_line(time.monotonic() - self.t0))
            return
        pending: deque = deque()
        while True:
            while len(pending) < 2 * pool.size and time.time() < self.deadline and k < self.episodes:
                ks = list(range(k, min(k + CHUNK, self.episodes)))
                pending.append(pool.submit(episode_chunk, self.params, ks, self.deadline))
                k = ks[-1] + 1
            if not pending:
                return
            self._merge(pending.popleft().result())
            if self.progress and time.monotonic() - last >= 2:
                last = time.monotonic()
                self.progress(self.progress_line(time.monotonic() - self.t0))

    def _merge(self, res: dict) -> None:
        """A chunk's results, in the episodes' order: the shortest certificate of
        each (claim, n) is kept, the earlier episode on a tie."""
        for n, st in res["stats"].items():
            mine = self.stats[int(n)]
            for f, v in st.items():
                setattr(mine, f, getattr(mine, f) + v)
        for key, cert in res["found"]:
            self._record(tuple(key), len(cert["steps"]), lambda cert=cert: cert)
        for art in res["artefacts"]:
            self.artefacts.append(art)
            if self.store:
                j = len(self.artefacts) - 1
                self.store.put(f"artefact-{j}", f"artefact-{j}", art)
        self.seen_shapes.update(res["shapes"])

    def progress_line(self, elapsed) -> str:
        eps = sum(s.episodes for s in self.stats.values())
        inst = sum(s.instants for s in self.stats.values())
        found = ", ".join(f"{c} (n={n})" for c, n in sorted(self.found)) or "nothing"
        return (f"[{elapsed:5.1f}s] {eps} episodes, {len(self.seen_shapes)} shapes, {inst} instants "
                f"({inst / max(elapsed, 1e-9):.0f}/s); found: {found}")

    def _complete(self) -> bool:
        return not self._cut_list() and self.interrupted is None

    def _cut_list(self) -> list[str]:
        cut = list(self.cut)
        if not self.lattice and self.search != "systematic":
            done = sum(s.episodes for s in self.stats.values())
            inside = sum(s.cut for s in self.stats.values())
            if done < self.episodes or inside:
                cut.append(f"the random episodes: {done - inside} of {self.episodes} run to their end"
                           + (f", {inside} cut inside" if inside else ""))
        return cut

    def report(self, elapsed) -> dict:
        files = {}
        if self.store:
            for claim, n in list(self.found) + [("bivalent", n) for n in self.impossibility]:
                files[(claim, n)] = self.store.path(f"{claim}-n{n}")
        claims = {}
        for c in [*(c for c in CLAIMS if c in self.held), *(inv.claim for inv in self.invariants)]:
            hits = sorted((n, cert) for (cl, n), cert in self.found.items()
                          if cl == c or (cl == "non-gathering" and c in cert.get("claims", [])))
            if hits:
                n, cert = hits[0]
                key = (c, n) if (c, n) in self.found else ("non-gathering", n)
                claims[c] = {"status": "broken", "n": [h[0] for h in hits], "instants": len(cert["steps"]),
                             "certificate": files.get(key), "detail": cert.get("detail", "")}
            elif not self._complete():  # a cut search holds nothing beyond what it searched
                claims[c] = {"status": "no counterexample in the part searched (incomplete)"}
            else:
                claims[c] = {"status": "held" if c in SAFETY or c not in CLAIMS else "no counterexample found"}
        cut = self._cut_list()
        complete = not cut and self.interrupted is None
        why = None if complete else ("interrupted" if self.interrupted is not None else
                                     f"the --budget of {self.budget:g} s ran out")
        out = {"algorithm": self.alg.name, "seed": self.seed, "budget_seconds": self.budget,
                "complete": complete, "cut": None if complete else {
                    "by": why, "incomplete": cut,
                    "to_complete": "run it again without --budget (or with a larger one)"
                    if self.interrupted is None else "run it again to its end"},
                "episodes": None if self.lattice or self.search == "systematic" else self.episodes,
                "elapsed_seconds": round(elapsed, 2),
                "model": self.model(0) | {"sigma": _s(self.sigma),
                                          "fairness_bound": self.fairness_bound or "2n"},
                "lattice": {c: {str(n): v for (c2, n), v in sorted(self.first_failure.items()) if c2 == c}
                            for c in [*(c for c in CLAIMS if c in self.held), *(inv.claim for inv in self.invariants)]}
                if self.lattice else None,
                "search": "lattice" if self.lattice else self.search,
                "jobs": self.jobs if self.executor == "process" else None,
                "executor": self.executor, "systematic": self.systematic, "shapes_met": len(self.seen_shapes),
                "by_n": {n: vars(s) for n, s in self.stats.items()}, "claims": claims,
                "impossibility": {n: files.get(("bivalent", n), "found") for n in self.impossibility},
                "artefacts": len(self.artefacts), "interrupted": self.interrupted,
                "out": str(self.out) if self.out else None}
        out["head"] = hunt_head(out)
        return out


# -- running episodes anywhere -------------------------------------------------------
_SCRATCH: dict = {}


def _scratch(params: dict, algorithm=None) -> Hunt:
    """A hunt without a folder that runs episodes for another (one per process;
    in the hunt's own process it takes the hunt's algorithm object)."""
    key = repr(sorted(params.items()))
    h = _SCRATCH.get(key)
    if h is None or (algorithm is not None and h.alg is not algorithm):
        _SCRATCH.clear()
        h = _SCRATCH[key] = Hunt(**{**params, "algorithm": algorithm or params["algorithm"]}, search="random")
    return h


def run_episodes_here(h: Hunt, ks: list[int]) -> dict:
    """Episodes ``ks`` of hunt ``h``'s parameters, run in this process on a
    scratch hunt: what they found, their counts and the shapes they met, for
    :meth:`Hunt._merge`."""
    return _run_on(_scratch(h.params, h.alg), ks, h.deadline)


def _run_on(w: Hunt, ks, deadline) -> dict:
    w.deadline = deadline
    w.found, w.artefacts, w.stats = {}, [], {n: Stats() for n in w.ns}
    shapes: set = set()
    for k in ks:
        if time.time() >= deadline:
            break
        n = w.ns[k % len(w.ns)]
        shape = w.shapes[(k // len(w.ns)) % len(w.shapes)]
        ep = w.episode(n, shape, k)
        shapes.update(hash(f) for f in ep.shapes if f[0] != "gathered")
        if k % 10 == 0 and ep.steps:
            w.float_check(Certificate.trace(**w._base(ep, list(ep.steps)), detail="a sample of the search").to_dict())
    return {"found": [(list(key), cert) for key, cert in w.found.items()],
            "stats": {n: vars(st) for n, st in w.stats.items()}, "artefacts": list(w.artefacts),
            "shapes": shapes}


def episode_chunk(params: dict, ks: list[int], deadline: float) -> dict:
    """A worker's task: episodes ``ks`` of the hunt with these parameters."""
    return _run_on(_scratch(params), ks, deadline)


def hunt_head(rep: dict) -> str:
    """The answer's first line: complete, or INCOMPLETE with what was cut and how to complete it."""
    if rep.get("complete", True):
        return f"hunt: {rep['algorithm']}, seed {rep['seed']}: {COMPLETE}"
    c = rep["cut"]
    return (f"hunt: {rep['algorithm']}, seed {rep['seed']}: INCOMPLETE ({c['by']}): "
            f"{'; '.join(c['incomplete']) or 'stopped before its end'}; {c['to_complete']}")



def format_report(rep: dict) -> str:
    lines = [hunt_head(rep), f"  ({rep['elapsed_seconds']} s)",
             "", "random episodes, by how each ended (the columns after instants add up to the episodes; "
                 "bivalent: how many started from a bivalent start):",
             f"{'n':>3} {'episodes':>9} {'instants':>9} {'gathered':>9} {'loops':>6} {'claim broken':>12} "
             f"{'too large':>9} {'unfinished':>10} {'cut':>5} {'bivalent':>9}"]
    for n, s in rep["by_n"].items():
        lines.append(f"{n:>3} {s['episodes']:>9} {s['instants']:>9} {s['gathered']:>9} {s['cycles']:>6} "
                     f"{s.get('broken', 0):>12} {s['too_large']:>9} {s['unfinished']:>10} {s.get('cut', 0):>5} "
                     f"{s.get('bivalent', 0):>9}")
    if rep.get("systematic"):
        lines += ["", "systematic search:"]
        lines += [f"  {v['model'] + ': ' if v.get('model') else ''}{v['words']} ({v['seconds']} s)"
                  for v in rep["systematic"]]
    if rep.get("lattice"):
        lines += ["", "the weakest model searched that breaks each claim (the first of the walk, weakest first):"]
        for c, by_n in rep["lattice"].items():
            if not by_n:
                lines.append(f"  {c:18} none of the models searched (volumes above)")
            for n, v in by_n.items():
                where = f" -> {v['certificate']}" if v.get("certificate") else ""
                lines.append(f"  {c:18} n = {n}: {v['model']} ({v['instants']} {v.get('unit', 'instants')}){where}")
        lines.append("  (an execution of a weaker model is one of every stronger model too: round-robin and "
                     "FSYNC are SSYNC schedules, SSYNC ones are ASYNC schedules, a whole move is a legal "
                     "non-rigid move, global frames are frames a disoriented robot may have; the claims below "
                     "are for the hunt's own model)")
    lines += ["", f"{'claim':18} status"]
    for c, v in rep["claims"].items():
        if v["status"] == "broken":
            where = f" -> {v['certificate']}" if v.get("certificate") else ""
            lines.append(f"{c:18} BROKEN for n in {v['n']} ({v['instants']} instants){where}")
        else:
            lines.append(f"{c:18} {v['status']}")
    for n, f in rep["impossibility"].items():
        lines.append(f"even n = {n}: a bivalent start never gathers under some fair SSYNC scheduler, whatever the "
                     f"algorithm (certificate {f}): the impossibility every gathering claim excludes, not a "
                     f"counterexample to the claims above")
    if rep["artefacts"]:
        lines.append(f"float versus exact: {rep['artefacts']} disagreement(s) written as artefact-*.json")
    else:
        lines.append("float versus exact: the float replays followed the exact runs")
    if rep.get("interrupted"):
        lines.append(f"interrupted (exit {rep['interrupted']}): the counts above are what was searched; "
                     "everything found was written as it was found")
    if rep.get("out"):
        lines.append(f"files and index: {rep['out']}/index.json")
    return "\n".join(lines)
