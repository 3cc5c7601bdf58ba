"""``gatherlab compare``: the algorithms side by side, model by model — the verdict table.

For each algorithm and each model of the hunt's lattice (:func:`~gatherlab.search.hunt.lattice_models`:
FSYNC, round-robin, SSYNC; rigid, then non-rigid moves; global frames, common
chirality, any frames; strong, then weak multiplicity where the algorithm allows
it):

* the **systematic search** (:class:`~gatherlab.search.systematic.Systematic`) of
  every odd n of ``systematic_ns`` — whole moves, and for non-rigid models every
  stop kind too — within a stated number of states per search; a never-gathering
  loop it finds is a certificate (checked by the certifier before it is kept);
* a **batch of random executions** for every n of the range (the model's
  scheduler: ``fsync``, ``round-robin`` or the random fair SSYNC one; non-rigid
  moves stop uniformly at random beyond σ = 1/20; random starts in the unit disk),
  whose outcomes, median instants and epochs to gather are reported;
* every certificate found is **replayed against every other algorithm**
  (:func:`~gatherlab.search.against.against`, as ``gatherlab certify CERT
  --against ALG`` does: Algorithm 1's lemmas are checked for Algorithm 1 and its
  variants, closure only for the others).

Luminous robots (Viglietta's two) have models of their own: two robots, SSYNC
(its instants as events), 1-ASYNC and ASYNC, rigid and non-rigid moves, any
frames, random initial lights, searched by the ASYNC hunt's episodes.

Algorithms of limited visibility (Ando et al.'s and its broken variant) have
models of their own too: V = 1, SSYNC (its instants as events) with rigid and
non-rigid moves and ASYNC with non-rigid moves, any frames. An exact algorithm is
searched by the hunt's episodes with that V (connectivity watched; certificates);
a float-only one (``ando``: its bound takes square roots) by float runs from the
hunt's start shapes scaled to a connected visibility graph, in which a broken
connectivity is reported with the run that breaks it (a float run is evidence,
not a certificate). The batch of random runs starts in the unit disk.

A cell's verdict is one of: "fails: certificate" (a loop that never gathers and
does not shrink, or a broken closure), "converges without gathering:
certificate" (a loop whose similarity shrinks the configuration: it converges to
a point it never reaches), "gathers on everything tried" with the volume
searched, or "not searched beyond the starts" when the state budget ended before
a first instant was expanded from every start. Nothing is claimed beyond the
volume stated.
"""
from __future__ import annotations

import json
import re
import statistics
import time
import warnings
from fractions import Fraction
from pathlib import Path

import numpy as np

from ..algorithms.base import Plugin, capabilities, get_algorithm
from ..claims.certificate import form
from ..errors import GatherlabError
from ..engine.outcome import Outcome
from ..experiments.run import run as run_spec
from ..experiments.runspec import RunSpec
from ..geometry.kernel import exact_str
from ..model.visibility import bottleneck2, sqrt_up
from ..outputs import write_text
from .against import against
from .async_hunt import AsyncHunt
from .exhaustive import Exhaustive
from .hunt import MAX_JOBS, ProcessPool, lattice_models, model_name, parse_ns
from .stale import MAX_N as STALE_MAX_N
from .stale import StaleSearch
from .starts import SHAPES, hunt_start, line_starts
from .systematic import Adversary, Systematic, default_depth

SCHEDULERS = {"fsync": "fsync", "round-robin": "round-robin", "ssync": "random"}
ASYNC_RUNGS = {"1-async": 1, "async": None}  # the lattice beyond SSYNC: k of k-ASYNC
ASYNC_EPISODES = 200
#: luminous robots in two more of spin-light's ASYNC models: the literature's ASYNC, the Compute's end split
#: from the Look (spin-light's full ASYNC), and LC-atomic cycles of which no two Looks are at one instant
#: (its ASYNC_LC_STRICT): each rung's name and timing model, searched with more episodes (two robots' episodes
#: are short)
SPLIT_RUNGS = {"async-split": "full", "async-strict": "lc-strict"}
SPLIT_WORDS = {"full": "ASYNC with split Compute (full)", "lc-strict": "ASYNC with strict Look-Compute (lc-strict)"}
SPLIT_EPISODES = 3000


def _name(model, alg=None) -> str:
    if alg is not None and _sees(alg):
        timing = "SSYNC" if model[0] == "ssync" else "ASYNC"
        return f"{timing}, {model[1]} moves, any frames, limited visibility V = {VISIBILITY}"
    if alg is not None and _tolerant(alg):
        crash = ", one crash at one location" if model[0].endswith(CRASH) else ", no crash"
        timing = model[0].removesuffix(CRASH).upper()
        return f"{timing}, {model[1]} moves, fixed frames, no multiplicity detection{crash}"
    if model[0] in SPLIT_RUNGS:
        return f"{SPLIT_WORDS[SPLIT_RUNGS[model[0]]]}, {model[1]} moves, any frames, strong multiplicity"
    if model[0] in ASYNC_RUNGS:
        return f"{'1-ASYNC' if model[0] == '1-async' else 'ASYNC'}, {model[1]} moves, any frames, strong multiplicity"
    return model_name(*model)


def _lit(alg) -> bool:
    return capabilities(alg).luminous


def _sees(alg) -> bool:
    """An algorithm of limited visibility: it has models of its own."""
    return capabilities(alg).needs_visibility


def _tolerant(alg) -> bool:
    """An algorithm whose gathering claim holds under a fault model (Stand-Up's crashes at one location): it
    has models of its own."""
    return bool(capabilities(alg).tolerates)


def _float(alg) -> bool:
    """A float-only algorithm that sees everything (the Weber point): searched by float runs, not the exact
    searches."""
    return capabilities(alg).float_only and not _sees(alg)


CRASH = "-crash"  # a crash-tolerant algorithm's model with one crash
#: crash-tolerant algorithms (``tolerates``): FSYNC and SSYNC, non-rigid moves, without and with one crash at
#: one location; frames fixed for ever (Stand-Up's model; one global frame in the systematic search), no
#: multiplicity detection
CRASH_MODELS = [("fsync", "non-rigid", "fixed", "none"), ("fsync" + CRASH, "non-rigid", "fixed", "none"),
                ("ssync", "non-rigid", "fixed", "none"), ("ssync" + CRASH, "non-rigid", "fixed", "none")]
CRASH_RUNS = 100  # per n of the ASYNC range: random runs with one crash, for the FSYNC model with a crash

VISIBILITY = Fraction(1)  # V of the visibility models
#: limited visibility: SSYNC as instants of events, rigid and not, then ASYNC
VISIBILITY_MODELS = [("ssync", "rigid", "random", "strong"), ("ssync", "non-rigid", "random", "strong"),
                     ("async", "non-rigid", "random", "strong")]
FLOAT_RUNS = 100  # per n: the float search of an algorithm the hunt cannot take
VISIBILITY_NS = "3-6"  # the visibility models' random volume: the hunt's episodes (float runs) for these n
ASYNC_NS = "3,5,7"  # the ASYNC rungs' random volume: the ASYNC hunt's episodes for these (odd) n


#: luminous robots (two): FSYNC and SSYNC as instants of events, then the ASYNC rungs, rigid and not
LIGHTS_MODELS = [(t, m, "random", "strong") for t in ("fsync", "ssync", "1-async", "async", "async-strict",
                                                      "async-split") for m in ("rigid", "non-rigid")]


_SYNC = ("fsync", "round-robin", "ssync")  # fair SSYNC schedules (FSYNC and round-robin are two)
_ALL = ("fsync", "ssync", "1-async", "async", "async-strict", "async-split")  # the luminous rungs
#: each algorithm's proved (or claimed) model as the rows of the table it covers, from its ``proved`` line (for
#: spin-light's tables: the models spin-light verifies it in, from any colours): a row inside that fails is a
#: finding, and an algorithm that survives its rows and fails only beyond them is the sign that the search is
#: sound. An algorithm not named here claims no gathering model (a baseline, a broken variant, a repair).
PROOFS = {
    "dieudonne-petit-v1": lambda m: m[0] in _SYNC and m[3] == "strong",
    "gather-r2-v1": lambda m: m[0] in _SYNC and m[1] == "rigid" and m[3] == "strong",
    "gather-line-v1": lambda m: m[0] in _SYNC and m[1] == "rigid" and m[3] == "strong",
    "weighted-centre-of-gravity-v1": lambda m: m[0] == "fsync" and m[3] == "strong",
    "weber-v1": lambda m: m[3] == "strong",  # every fair schedule of the lattice is one of fair ASYNC
    "standup-v1": lambda m: m[0] in ("fsync", "fsync" + CRASH),
    "ando-v1": lambda m: m[0] == "ssync",
    "viglietta-2-v1": lambda m: m[0] in ("fsync", "ssync") and m[1] == "rigid",
    "viglietta-3-v1": lambda m: m[0] in _ALL,
    "hdt-optimal-v1": lambda m: m[0] in _ALL,
    "flo-algo3ext-v1": lambda m: m[0] in ("fsync", "ssync") and m[1] == "rigid",
    "3ext-nonqss-v1": lambda m: m[0] == "async-strict",
    "wada-4ext-v1": lambda m: m[0] == "async-strict",
    # spin-light: every model with atomic or strict Look-Compute holds, non-rigid moves too (and FSYNC and SSYNC
    # executions are LC-atomic ASYNC ones); the full model (split Compute) fails
    "wada-5ext-v1": lambda m: m[0] in ("fsync", "ssync", "1-async", "async", "async-strict"),
}


def _stem(name: str) -> str:
    """An algorithm's name as a file name: a plugin's ``path/to/file.py:attr`` as ``file.py-attr``."""
    return re.sub(r"[^A-Za-z0-9_.-]+", "-", name.rsplit("/", 1)[-1])


def _tag(model) -> str:
    return "-".join(model)


def _shrinks(cert: dict) -> bool:
    """Whether a non-gathering certificate's similarity shrinks the configuration (|z| < 1)."""
    z = cert.get("similarity", {}).get("z")
    if not z:
        return False
    a, b = Fraction(z[0]), Fraction(z[1])
    return a * a + b * b < 1


def _median(xs):
    return statistics.median(xs) if xs else None


class Compare:
    def __init__(self, algorithms, ns="3-11", *, systematic_ns="3", runs=10, max_states=3000, depth=None,
                 partial_depth=1, max_instants=2000, schedulers=("fsync", "round-robin", "ssync", "1-async", "async"),
                 movements=("rigid", "non-rigid"), frames=("global", "chirality", "random"),
                 multiplicities=("strong", "weak"), out=None, passes=10, seed=0, progress=None,
                 async_ns=ASYNC_NS, visibility_ns=VISIBILITY_NS, jobs: int = 1):
        names = [a for a in (algorithms.split(",") if isinstance(algorithms, str) else algorithms) if a]
        if len(names) < 1:
            raise GatherlabError("--algorithms names at least one algorithm")
        self.algs = [get_algorithm(a) for a in names]
        if len({a.name for a in self.algs}) != len(self.algs):
            raise GatherlabError("--algorithms names an algorithm twice")
        self.ns = parse_ns(ns)
        try:
            self.systematic_ns = parse_ns(systematic_ns)
        except GatherlabError as e:
            raise GatherlabError(str(e).replace("--n", "--systematic-n", 1)) from None
        self.async_ns, self.visibility_ns = parse_ns(async_ns), parse_ns(visibility_ns)
        for opt, given, got in (("--systematic-n", systematic_ns, self.systematic_ns),
                                ("--async-n", async_ns, self.async_ns)):
            if any(n % 2 == 0 for n in got):
                raise GatherlabError(f"{opt} takes odd robot counts (for even n the bivalent start defeats "
                                     f"every algorithm), got {given!r}")
        for opt, v in (("--runs", runs), ("--max-states", max_states), ("--max-instants", max_instants),
                       ("--passes", passes)):
            if isinstance(v, bool) or not isinstance(v, int) or v < (0 if opt == "--runs" else 1):
                raise GatherlabError(f"{opt} must be a whole number >= {0 if opt == '--runs' else 1}, got {v!r}")
        self.runs, self.max_states, self.max_instants, self.passes = runs, max_states, max_instants, passes
        self.depth, self.partial_depth = depth, partial_depth
        self.filters = {"scheduler": tuple(schedulers), "movement": tuple(movements), "frames": tuple(frames),
                        "multiplicity": tuple(multiplicities)}
        for key, option, allowed in (("scheduler", "--schedulers", ("fsync", "round-robin", "ssync", "1-async",
                                                                    "async")),
                                     ("movement", "--movements", ("rigid", "non-rigid")),
                                     ("frames", "--frames", ("global", "chirality", "random")),
                                     ("multiplicity", "--multiplicities", ("strong", "weak"))):
            bad = [v for v in self.filters[key] if v not in allowed]
            if bad or not self.filters[key]:
                raise GatherlabError(f"{option} takes {', '.join(allowed)} (comma-separated), "
                                     f"got {', '.join(map(repr, bad)) if bad else 'nothing'}")
        for alg in self.algs:
            if not self.models(alg):
                raise GatherlabError(f"no model of the lattice is kept for {alg.name} (it needs {alg.requires} "
                                     f"multiplicity detection): widen --schedulers, --movements, --frames or "
                                     f"--multiplicities")
        self.out = Path(out) if out is not None else None
        if self.out is not None:
            if str(out) == "":
                raise GatherlabError("--out: give a folder")
            try:
                (self.out / "verdicts").mkdir(parents=True, exist_ok=True)
                probe = self.out / "verdicts" / ".write-test"
                probe.write_text("")
                probe.unlink()
            except OSError as e:
                raise GatherlabError(f"--out: cannot write to folder {self.out}: {e.strerror or e}") from None
        self.seed = seed
        self.progress = progress
        if isinstance(jobs, bool) or not isinstance(jobs, int) or not 1 <= jobs <= MAX_JOBS:
            raise GatherlabError(f"--jobs must be an integer in [1, {MAX_JOBS}], got {jobs!r}")
        self.jobs = jobs

    def __getstate__(self):
        d = dict(self.__dict__)
        d["progress"] = None  # (a callback of the main process)
        return d

    def cell(self, alg, model) -> tuple[dict, dict | None]:
        """One cell's searches and random batch (a pure function of the cell and the seed)."""
        if isinstance(alg, str):
            alg = get_algorithm(alg)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return self.systematic(alg, model), (self.batch(alg, model) if self.runs else None)

    def models(self, alg) -> list[tuple]:
        f = self.filters
        rungs = [(s, "non-rigid", "random", "strong") for s in ASYNC_RUNGS]
        if _tolerant(alg):  # its own models: kept by --schedulers and --movements (its frames and detection are its)
            return [m for m in CRASH_MODELS if m[0].removesuffix(CRASH) in f["scheduler"] and m[1] in f["movement"]]
        models = LIGHTS_MODELS if _lit(alg) else VISIBILITY_MODELS if _sees(alg) else lattice_models(alg) + rungs
        # the split-Compute and strict rungs are ASYNC's (kept with --schedulers async)
        return [m for m in models if ("async" if m[0] in SPLIT_RUNGS else m[0]) in f["scheduler"] and m[1] in f["movement"]
                and m[2] in f["frames"] and m[3] in f["multiplicity"]]

    def float_runs(self, alg, model) -> dict:
        """A float-only algorithm that sees everything (the Weber point): float runs from the hunt's start
        shapes for every n of the ASYNC range, in the model's scheduler, movement, frames and detection; a run
        that does not gather is reported with its spec (evidence, not a certificate)."""
        sched, movement, frames, mult = model
        shapes = line_starts(alg)[1] or sorted(SHAPES)
        kind = SCHEDULERS.get(sched, "random") if sched not in ASYNC_RUNGS else \
            f"the random {'1-ASYNC' if sched == '1-async' else 'ASYNC'} scheduler"

        def specs(n):
            for k in range(FLOAT_RUNS):
                rng = np.random.default_rng(np.random.SeedSequence(self.seed, spawn_key=(n, k)))
                start = hunt_start(shapes[int(rng.integers(len(shapes)))], n, rng)
                kw = dict(config=[[exact_str(x), exact_str(y)] for x, y in start], algorithm=alg,
                          seed=self.seed * 100_003 + 1000 * n + k, scheduler=SCHEDULERS.get(sched, "random"),
                          movement="rigid" if movement == "rigid" else "random", frames=frames, multiplicity=mult,
                          max_instants=self.max_instants, arithmetic="float")
                if movement != "rigid":
                    kw["sigma"] = "1/20"
                if sched in ASYNC_RUNGS:
                    kw.update(timing="async", k=ASYNC_RUNGS[sched], max_instants=100 * n)
                yield RunSpec(**kw)

        found: dict = {}
        searches = [_series(n, specs(n), FLOAT_RUNS, "float runs", f"float runs from the hunt's start shapes, "
                            f"{kind}, {movement} moves, {frames} frames", "every one gathered", found)
                    for n in self.async_ns]
        return {"searches": searches, "found": found}

    def crash_search(self, alg, model) -> dict:
        """A crash-tolerant algorithm (Stand-Up): without a crash, the systematic search (one global frame,
        a case of fixed frames); FSYNC with one crash, random exact runs for every n of the ASYNC range, the
        crashed robot and its instant drawn, each stop drawn beyond σ (a run that does not gather on the crash
        point is reported with its spec); SSYNC with one crash, the hunt's SSYNC episodes with crashes at one
        location (certificates)."""
        sched = model[0].removesuffix(CRASH)
        if not model[0].endswith(CRASH):
            return self.lattice_search(alg, (sched, model[1], "global", model[3]))
        ns = [n for n in self.async_ns if n >= 3]
        if sched == "ssync":
            rep = AsyncHunt(alg, ns, episodes=ASYNC_EPISODES, seed=self.seed, movement=model[1], instants=True,
                            frames="fixed", multiplicity=model[3], crash=1, fault_model="one-location").run()
            return _episodes(rep, "SSYNC episodes with a crash")

        def specs(n):
            for k in range(CRASH_RUNS):
                rng = np.random.default_rng(np.random.SeedSequence(self.seed, spawn_key=(n, k, 1)))
                start = hunt_start(sorted(SHAPES)[int(rng.integers(len(SHAPES)))], n, rng)
                crash = f"{int(rng.integers(n))}@{int(rng.integers(4))}"
                yield RunSpec(config=[[exact_str(x), exact_str(y)] for x, y in start], algorithm=alg,
                              seed=self.seed * 100_003 + 1000 * n + k, scheduler="fsync", movement="random",
                              sigma="1/20", frames="fixed", multiplicity=model[3], arithmetic="exact", crash=crash,
                              fault_model="one-location", max_instants=self.max_instants)

        found: dict = {}
        searches = [_series(n, specs(n), CRASH_RUNS, "runs with a crash", "exact FSYNC runs from the hunt's start "
                            "shapes, one robot crashed at one of the instants 0..3 (both drawn), non-rigid moves "
                            "(σ = 1/20), fixed frames", "every one gathered on the crashed robot", found, exact=True)
                    for n in ns]
        return {"searches": searches, "found": found}

    def float_search(self, alg, model) -> dict:
        """Limited visibility, float only: runs from the hunt's start shapes scaled
        to a connected visibility graph, connectivity watched, for every n of the
        visibility models' range."""
        searches: list = []
        found: dict = {}
        stale_ns = [n for n in self.visibility_ns if n <= STALE_MAX_N]
        if model[0] == "async" and stale_ns and capabilities(alg).keeps_connectivity:
            # what ASYNC adds: stale views, searched first
            st = StaleSearch(alg, stale_ns, movement=model[1], seed=self.seed).run()
            searches += [{"words": w, "depth": 1, "stale": v["searched"],
                          "short": f"n = {v['n']}: stale views from {v['searched']} line starts"}
                         for w, v in zip(st["words"], st["volume"])]
            if st["found"] is not None:
                f = st["found"]
                found["connectivity"] = {"float_run": f["run"], "n": f["n"], "detail": f["detail"],
                                         "events": f["events"], "stale": True}
                return {"searches": searches, "found": found}
        for n in self.visibility_ns:
            broken = 0
            for k in range(FLOAT_RUNS):
                rng = np.random.default_rng(np.random.SeedSequence(self.seed, spawn_key=(n, k)))
                shape = sorted(SHAPES)[int(rng.integers(len(SHAPES)))]
                start = hunt_start(shape, n, rng)
                v0 = sqrt_up(bottleneck2(start))
                if v0 > 0:
                    start = [(x * VISIBILITY / v0, y * VISIBILITY / v0) for x, y in start]
                kw = dict(config=[[exact_str(x), exact_str(y)] for x, y in start], algorithm=alg,
                          visibility=exact_str(VISIBILITY), seed=self.seed * 100_003 + 1000 * n + k,
                          movement="rigid" if model[1] == "rigid" else "random", max_instants=self.max_instants)
                if model[1] != "rigid":
                    kw["sigma"] = "1/20"
                if model[0] == "async":
                    kw.update(timing="async", max_instants=100 * n)
                r = run_spec(RunSpec(**kw))
                bad = [v for v in r.violations if v["claim"] == "connectivity"]
                if bad:
                    broken += 1
                    found.setdefault("connectivity", {"float_run": r.spec, "n": n, "detail": bad[0]["detail"]})
            words = (f"n = {n}: {FLOAT_RUNS} float runs from the hunt's start shapes scaled to a connected "
                     f"visibility graph (V = {VISIBILITY}), {model[1]} moves, random frames: connectivity "
                     + (f"broken in {broken}" if broken else "never broken (nothing is claimed beyond these runs)"))
            searches.append({"words": words, "depth": 1, "short": f"n = {n}: {FLOAT_RUNS} float runs",
                             "runs": FLOAT_RUNS})
        return {"searches": searches, "found": found}

    def exhaustive(self, alg, model) -> dict:
        """The exhaustive search of the event model (n = 2 for luminous robots,
        else each n of ``systematic_ns``): every start of the default box, every
        event order of the rung (k-ASYNC for 1-ASYNC; SSYNC instants as events
        for the luminous and visibility models' SSYNC), the default cuts, at most
        ``max_states`` states."""
        k = ASYNC_RUNGS.get(model[0])
        split = SPLIT_RUNGS.get(model[0])
        searches, found = [], {}
        for n in ([2] if _lit(alg) else self.systematic_ns):
            e = Exhaustive(alg, n, async_model=split or "lc-atomic", movement=model[1], k=k,
                           instants=model[0] if model[0] in ("ssync", "fsync") else None,
                           visibility=VISIBILITY if _sees(alg) else None, max_states=self.max_states,
                           until={"closure", "cas1", "connectivity"})
            rep = e.run()
            v = rep["volume"]
            reach = "every depth" if v["closed"] else f"depth {v['complete_depth']}"
            kind = f"every {model[0].upper()} instant" if model[0] in ("ssync", "fsync") else "every event order"
            searches.append({"words": rep["words"], "depth": v["complete_depth"], "short": f"n = {n}, {kind}: "
                             f"{v['start_states']} starts, {reach}, {v['states']:,} states", "states": v["states"]})
            for claim, cert in sorted(rep["found"].items()):
                found.setdefault(claim, cert)
            if found:
                break
        return {"searches": searches, "found": found}

    def async_search(self, alg, model) -> dict:
        """An ASYNC rung (and the luminous and visibility models): the exhaustive
        search of the small n (:meth:`exhaustive`), then, if it found nothing, the
        ASYNC hunt's random episodes for each n of the rung's random range (two
        robots for luminous ones, ``visibility_ns`` with limited visibility,
        ``async_ns`` otherwise); a float-only algorithm of limited visibility, by
        float runs (:meth:`float_search`)."""
        if _sees(alg) and capabilities(alg).float_only:
            return self.float_search(alg, model)
        ex = self.exhaustive(alg, model)
        if ex["found"] or model[0] == "fsync":  # (FSYNC instants have no episodes: the exhaustive search alone)
            return ex
        k = ASYNC_RUNGS.get(model[0])
        split = SPLIT_RUNGS.get(model[0])
        ns = [2] if _lit(alg) else self.visibility_ns if _sees(alg) else self.async_ns
        rep = AsyncHunt(alg, ns, episodes=SPLIT_EPISODES if split else
                        ASYNC_EPISODES, seed=self.seed, k=k, movement=model[1], instants=model[0] == "ssync",
                        visibility=VISIBILITY if _sees(alg) else None, async_model=split or "lc-atomic").run()
        hunted = _episodes(rep, "SSYNC episodes (instants as events)" if model[0] == "ssync" else "ASYNC episodes")
        return {"searches": ex["searches"] + hunted["searches"], "found": hunted["found"]}

    # -- one algorithm, one model -----------------------------------------------------
    def systematic(self, alg, model) -> dict:
        """The searches of one cell, by the algorithm's family and the model's rung."""
        if _tolerant(alg):
            return self.crash_search(alg, model)
        if _float(alg):
            return self.float_runs(alg, model)
        if model[0] in ASYNC_RUNGS or model[0] in SPLIT_RUNGS or _lit(alg) or _sees(alg):
            return self.async_search(alg, model)
        return self.lattice_search(alg, model)

    def lattice_search(self, alg, model) -> dict:
        """The systematic search of a model of the lattice, for each n of ``systematic_ns``."""
        sched, movement, frames, mult = model
        searches, found = [], {}
        for n in self.systematic_ns:
            for stops in (["full"] if movement == "rigid" else ["full", "all"]):
                adv = Adversary(scheduler=sched, stops=stops, movement=movement, frames=frames, multiplicity=mult)
                depth = self.partial_depth if stops == "all" else (self.depth or default_depth(n))
                # an algorithm that does not declare frame_invariant has its starts taken as they are
                # (every multiset, not one per class): the box of [-1, 1]², or they fill the state budget
                box = None if stops == "full" and capabilities(alg).frame_invariant else 1
                sy = Systematic(alg, n, adv, box=box, depth=depth,
                                max_states=self.max_states, seed=self.seed, until={"non-gathering", "closure"})
                rep = sy.run()
                v = rep["volume"]
                reach = ("every depth" if v["closed"] else f"depth {v['complete_depth']}"
                         + ("" if v["complete_depth"] == v["depth"] else f" of {v['depth']}"))
                kind = "whole moves" if stops == "full" else "every stop"
                searches.append({"words": rep["words"], "depth": v["complete_depth"], "short": f"n = {n}, {kind}: "
                                 f"{v['start_classes']} starts, {reach}, {v['states']:,} states",
                                 "states": v["states"]})
                for claim in ("closure", "non-gathering"):
                    if claim in rep["found"] and claim not in found:
                        found[claim] = rep["found"][claim]
            if found:
                break
        return {"searches": searches, "found": found}

    def batch(self, alg, model) -> dict:
        sched, movement, frames, mult = model
        outcomes: dict = {}
        instants, epochs = [], []
        crash = sched.endswith(CRASH)
        sched = sched.removesuffix(CRASH)
        for n in ([2] if _lit(alg) else [n for n in self.ns if n >= 3] if crash else self.ns):
            for k in range(self.runs):
                kw = dict(n=n, init="collinear" if capabilities(alg).on_a_line else "disk",
                          seed=self.seed * 100_003 + 1000 * n + k, algorithm=alg,
                          scheduler=SCHEDULERS.get(sched, "random"),
                          movement="rigid" if movement == "rigid" else "random",
                          frames=frames, multiplicity=mult, max_instants=self.max_instants)
                if crash:  # one robot crashed, at one of the first instants
                    kw.update(crash=f"{k % n}@{k % 4}", fault_model="one-location")
                if _float(alg):
                    kw["arithmetic"] = "float"
                if _tolerant(alg):
                    kw["arithmetic"] = "exact"
                if sched in ASYNC_RUNGS:  # events, not instants: a budget that grows with n
                    kw.update(timing="async", k=ASYNC_RUNGS[sched], max_instants=100 * n)
                if sched in SPLIT_RUNGS:
                    kw.update(timing="async", async_model=SPLIT_RUNGS[sched], max_instants=100 * n)
                if movement != "rigid":
                    kw["sigma"] = "1/20"
                if _lit(alg):
                    kw["colours"] = "random"
                if _sees(alg):
                    kw["visibility"] = exact_str(VISIBILITY)
                    if not capabilities(alg).float_only:
                        kw["arithmetic"] = "exact"
                    if sched == "async":
                        kw.update(timing="async", max_instants=100 * n)
                r = run_spec(RunSpec(**kw))
                outcomes[str(r.outcome)] = outcomes.get(str(r.outcome), 0) + 1
                if r.gathered:
                    instants.append(r.instants)
                    epochs.append(r.epochs)
        return {"runs": sum(outcomes.values()), "outcomes": outcomes, "median_instants": _median(instants),
                "median_epochs": _median(epochs)}

    # -- the whole table ------------------------------------------------------------------
    def run(self) -> dict:
        t0 = time.monotonic()
        rows = []
        certs = []
        cert_dir = self.out / "verdicts" if self.out else None
        if cert_dir:
            cert_dir.mkdir(parents=True, exist_ok=True)
        cells = [(alg, model) for alg in self.algs for model in self.models(alg)]
        pool = ProcessPool(self.jobs) if self.jobs > 1 and not any(isinstance(a, Plugin) for a in self.algs) \
            else None
        try:  # every cell anywhere, the rows in order: the same table with any --jobs
            futures = [pool.submit(_work, self, alg.name, model) for alg, model in cells] if pool else None
            for c, (alg, model) in enumerate(cells):
                sy, ba = futures[c].result() if futures else self.cell(alg, model)
                row = {"algorithm": alg.name, "model": _name(model, alg), "tag": _tag(model),
                       "searches": sy["searches"], "batch": ba}
                if alg.name in PROOFS:
                    row["proved"] = PROOFS[alg.name](model)  # a row of its proved model
                closure, loop = sy["found"].get("closure"), sy["found"].get("non-gathering")
                cert = closure or sy["found"].get("connectivity") or loop or sy["found"].get("cas1")
                if cert is not None and "float_run" in cert:  # a run that breaks a claim: evidence, no certificate
                    row["verdict"] = "fails in an exact run" if cert.get("exact") else "fails in a float run"
                    row["broken"] = {"non-gathering": "does not gather"}.get(cert.get("claim"), "connectivity")
                    row["float_run"] = cert
                    name = f"{_stem(alg.name)}--{_tag(model)}-n{cert['n']}.json"
                    row["run"] = f"verdicts/runs/{name}"  # its spec: gatherlab run --spec FILE plays it again
                    if cert_dir:
                        try:
                            (cert_dir / "runs").mkdir(exist_ok=True)
                        except OSError as e:
                            raise GatherlabError(f"--out: cannot make {cert_dir / 'runs'}: {e.strerror or e}") from None
                        write_text(cert_dir / "runs" / name, json.dumps(cert["float_run"], indent=1) + "\n", "run")
                elif cert is None and _sees(alg) and capabilities(alg).float_only:
                    row["verdict"] = "keeps connectivity on everything tried"  # what its float runs watch
                elif cert is None:
                    row["verdict"] = ("gathers on everything tried" if any(s["depth"] >= 1 for s in sy["searches"])
                                      else "not searched beyond the starts")
                else:
                    row["verdict"] = ("converges without gathering" if cert is loop and _shrinks(cert) else "fails")
                    if cert is not loop:
                        row["broken"] = {"cas1": "Lemma cas1", "connectivity": "connectivity"}.get(
                            cert.get("claim"), "closure")
                    name = f"{_stem(alg.name)}--{_tag(model)}-n{cert['n']}.json"
                    row["certificate"] = f"verdicts/{name}"
                    if cert_dir:
                        write_text(cert_dir / name, json.dumps(cert, indent=1) + "\n", "certificate")
                    certs.append((row, cert))
                rows.append(row)
                if self.progress:
                    self.progress(f"{alg.name}, {row['model']}: {row['verdict']}")
        except BaseException:  # interrupted: the cells in flight are given up, at once
            if pool is not None:
                pool.close(interrupted=True)
                pool = None
            raise
        finally:
            if pool is not None:
                pool.close()
        replays = self.replays(certs)
        return {"algorithms": [a.name for a in self.algs], "ns": self.ns, "systematic_ns": self.systematic_ns,
                "async_ns": self.async_ns, "visibility_ns": self.visibility_ns,
                "runs_per_n": self.runs, "max_states": self.max_states, "max_instants": self.max_instants,
                "passes": self.passes,
                "seed": self.seed, "rows": rows, "replays": replays, "seconds": round(time.monotonic() - t0, 1)}

    def replays(self, certs) -> list:
        out = []
        for row, cert in certs:
            if form(cert) == "async":
                continue  # certify --against replays SSYNC schedules only
            for other in self.algs:
                if other.name == row["algorithm"] or _lit(other) or _sees(other) or _float(other) \
                        or capabilities(other).on_a_line:
                    # (an SSYNC schedule without lights says nothing of luminous robots; the replay is exact, and
                    # a start in the plane is not one of robots on a line)
                    continue
                r = against(cert, other, self.passes)
                out.append({"certificate": row["certificate"], "of": row["algorithm"], "model": row["model"],
                            "against": other.name, "outcome": r["outcome"], "instant": r.get("instant")})
        return out


def _series(n: int, specs, count: int, label: str, what: str, done: str, found: dict, exact: bool = False) -> dict:
    """Random runs of ``n`` robots as a cell's search: each run played, the ways they ended counted, a run that
    gets stuck or repeats (it never gathers) kept in ``found`` with its spec; a budget claims nothing."""
    failed: dict = {}
    for spec in specs:
        r = run_spec(spec)
        if not r.gathered:
            failed[str(r.outcome)] = failed.get(str(r.outcome), 0) + 1
        if r.outcome == Outcome.CYCLE:
            found.setdefault("non-gathering", {"float_run": r.spec, "n": n, "detail": str(r.outcome),
                                               "claim": "non-gathering", **({"exact": True} if exact else {})})
    words = (f"n = {n}: {count} {what}: " + (", ".join(f"{v} {o}" for o, v in sorted(failed.items())) if failed
                                             else done) + " (nothing is claimed beyond these runs, nor from a budget)")
    return {"words": words, "depth": 1, "short": f"n = {n}: {count} {label}" + (
        f" ({sum(failed.values())} not gathered: {', '.join(sorted(failed))})" if failed else ""), "runs": count}


def _episodes(rep: dict, kind: str) -> dict:
    """An ASYNC hunt's report as a cell's searches (one per n, its volume in words) and its first certificate
    of each claim."""
    searches = [{"words": w, "depth": 1, "short": f"n = {v['n']}: {v['episodes']} {kind}, {v['events']:,} events",
                 "episodes": v["episodes"]} for w, v in zip(rep["words"], rep["volume"])]
    found: dict = {}
    for cert in rep["found"].values():
        found.setdefault(cert["claim"], cert)
    return {"searches": searches, "found": found}


def _work(cmp: Compare, alg: str, model) -> tuple:
    """A worker's task: one cell (:meth:`Compare.cell`)."""
    return cmp.cell(alg, model)


#: the verdicts of a cell without a finding
UNSEARCHED = "not searched beyond the starts"
NOTHING_FOUND = ("gathers on everything tried", UNSEARCHED, "keeps connectivity on everything tried")


def _cell(row) -> str:
    if row["verdict"] in ("keeps connectivity on everything tried", UNSEARCHED):
        return row["verdict"] + " (" + "; ".join(s["short"] for s in row["searches"]) + ")"
    if row["verdict"] in NOTHING_FOUND:
        return "gathers on everything tried (" + "; ".join(s["short"] for s in row["searches"]) + ")"
    if row["verdict"] in ("fails in a float run", "fails in an exact run"):
        run = f": [run]({row['run']})" if row.get("run") else ""
        f = row["float_run"]
        why = "no certificate: float arithmetic" if row["verdict"] == "fails in a float run" else \
            "a run, not a loop: no certificate"
        what = "connectivity" if row.get("broken", "connectivity") == "connectivity" else f"{f['detail']}"
        return f"{row['verdict']} ({what}, n = {f['n']}; {why}){run}"
    broken = f" ({row['broken']})" if row.get("broken") else ""
    return f"{row['verdict']}{broken}: [certificate]({row['certificate']})"


def _searched(rows) -> str:
    """The volume behind a "survives": states, episodes and runs of every model."""
    total = {k: sum(s.get(k, 0) for r in rows for s in r["searches"]) for k in ("states", "episodes", "runs",
                                                                                 "stale")}
    batch = sum((r["batch"] or {}).get("runs", 0) for r in rows)
    parts = [f"{total['states']:,} states searched exhaustively" if total["states"] else "",
             f"{total['episodes']:,} random episodes" if total["episodes"] else "",
             f"{total['stale']:,} line starts searched for stale views" if total["stale"] else "",
             f"{total['runs'] + batch:,} random runs" if total["runs"] + batch else ""]
    return f"{len(rows)} models: " + ", ".join(p for p in parts if p) + "; each model's volume below"


def _proof(rows) -> str:
    """The headline's last column: how the algorithm fares in the rows of its proved model."""
    inside = [r for r in rows if r.get("proved")]
    if not any("proved" in r for r in rows):
        return "none claimed"
    if not inside:
        return "no row of the table"
    bad = [r for r in inside if r["verdict"] not in NOTHING_FOUND]
    if bad:
        return f"broken in {len(bad)} of its {len(inside)} rows (a finding)"
    unsearched = sum(r["verdict"] == UNSEARCHED for r in inside)
    if unsearched:
        return (f"survives the {len(inside) - unsearched} of its {len(inside)} rows searched ({unsearched} not "
                f"searched beyond the starts)")
    return f"survives all {len(inside)} of its rows"


def _range(ns) -> str:
    if not ns:
        return "(none)"
    return f"{ns[0]}..{ns[-1]}" if list(ns) == list(range(ns[0], ns[-1] + 1)) and len(ns) > 1 else \
        ", ".join(map(str, ns))


def markdown(rep: dict, command: str) -> str:
    """``docs/verdicts.md`` from a :meth:`Compare.run` report."""
    algs = rep["algorithms"]
    lines = ["# Verdicts: the algorithms side by side", "",
             f"Generated by `{command}` ({rep['seconds']} s); the JSON beside it has every figure. Do not edit "
             "by hand: run the command again.", "",
             "What was searched, for every algorithm and every model of the lattice: the systematic search of n = "
             f"{', '.join(map(str, rep['systematic_ns'])) or '(none)'} (every start of the default box up to similarity, "
             "every fair activation set, every tie outcome, whole moves to the default depth and, for non-rigid "
             f"models, every stop kind to depth 1; at most {rep['max_states']:,} states per search; each search's "
             f"volume in the JSON; states identified up to similarity with any frames, up to proper similarity "
             f"under common chirality, up to translation and scale under a global frame), and "
             f"{rep['runs_per_n']} random executions for each n of "
             f"{rep['ns'][0]}..{rep['ns'][-1]} (random starts in the unit disk, at most {rep['max_instants']} "
             "instants each). Beyond SSYNC, two ASYNC rungs (1-ASYNC, then ASYNC: non-rigid moves, any frames): "
             "the exhaustive search of the event model for each n searched systematically (every start of the "
             "default box, every event order, lc-atomic, moves cut at {σ, 1/2, whole}, at most "
             f"{rep['max_states']:,} states; closure, loops as fair cycles of the state graph, and Algorithm 1's "
             "Lemma cas1 for it and the algorithms on its rules), then, when it found nothing, "
             f"the ASYNC hunt's {ASYNC_EPISODES} random episodes for each n of "
             f"{_range(rep.get('async_ns'))}, and the random executions with "
             "the random ASYNC scheduler, at most 100 n events each. Luminous robots have models of their own "
             "(two robots, FSYNC and SSYNC as instants, 1-ASYNC, ASYNC, rigid and non-rigid, every assignment of "
             "lights at the start: the exhaustive search, then, but in FSYNC, the ASYNC hunt's episodes; and two "
             "more of spin-light's ASYNC models, LC-atomic cycles no two of which look at one instant (its "
             "ASYNC_LC_STRICT) and the Compute's end split from the Look (the literature's ASYNC, its full model): "
             f"{SPLIT_EPISODES} episodes each after the exhaustive search), "
             "and so do algorithms of limited visibility (V = 1; SSYNC as instants, rigid and non-rigid, and "
             "ASYNC, non-rigid: the exhaustive search of n = 3 then the hunt's episodes with V for each n of "
             f"{_range(rep.get('visibility_ns'))} for an exact algorithm, "
             f"{FLOAT_RUNS} float runs per n of {_range(rep.get('visibility_ns'))} from the hunt's start shapes "
             "scaled to a connected visibility graph, "
             "connectivity watched, for a float-only one; in ASYNC, first, the stale-view search of each n of "
             f"{_range([n for n in rep.get('visibility_ns') or [] if n <= STALE_MAX_N])}: every start on a line "
             "with gaps in {1/4, 1/2, 3/4, 1}·V, every interleaving of two neighbours' cycles, at most two each, "
             "whole moves, until the first split, which the event engine replays, and the float runs only if it "
             "finds none; the run's spec, in `verdicts/runs/`, is played again by `gatherlab run --spec FILE`). "
             "An algorithm of robots on a line is searched from starts on one line (the systematic search's "
             "line class, collinear random starts). A float-only algorithm that sees everything (the Weber point) "
             f"is searched by {FLOAT_RUNS} float runs per n of {_range(rep.get('async_ns'))} from the hunt's "
             "start shapes in each model, a run that gets stuck or repeats being reported with its spec (a run "
             "that meets a budget claims nothing). A crash-tolerant algorithm (Stand-Up) has four models: FSYNC "
             "and SSYNC, non-rigid moves, no multiplicity detection, frames fixed for ever, without a crash (the "
             "systematic search under one global frame, one case of fixed frames) and with one crash at one "
             f"location ({CRASH_RUNS} exact FSYNC runs per n of {_range(rep.get('async_ns'))}, the crashed robot "
             f"and its instant 0..3 drawn; in SSYNC, the hunt's {ASYNC_EPISODES} SSYNC episodes with a crash, "
             "certificates). "
             "\"gathers on everything tried\" and \"keeps "
             "connectivity on everything tried\" claim nothing beyond that volume.", "",
             "## Headline: the weakest model that defeats each algorithm", "",
             "| algorithm | weakest model with a certificate | verdict there | models without one | its proved model |",
             "| --- | --- | --- | ---: | --- |"]
    sound, partly, broken = [], [], []
    for a in algs:
        rows = [r for r in rep["rows"] if r["algorithm"] == a]
        bad = [r for r in rows if r["verdict"] not in NOTHING_FOUND]
        proof = _proof(rows)
        if bad:
            lines.append(f"| `{a}` | {bad[0]['model']} | {_cell(bad[0])} | {len(rows) - len(bad)} of {len(rows)} | "
                         f"{proof} |")
        elif not rows:
            lines.append(f"| `{a}` | no model of the lattice kept | — | 0 of 0 | {proof} |")
        else:
            lines.append(f"| `{a}` | none: survives everything tried ({_searched(rows)}) | — | "
                         f"{len(rows)} of {len(rows)} | {proof} |")
        inside = [r for r in rows if r.get("proved")]
        if inside and any(r["verdict"] not in NOTHING_FOUND for r in inside):
            broken.append(a)
        elif inside and any(r["verdict"] == UNSEARCHED for r in inside):
            partly.append(a)
        elif inside:
            sound.append(a)
    lines += ["", "*Its proved model*: the rows of the table inside the model its source proves (or claims) it "
              "gathers in; a baseline, a repair or a broken variant claims none. "
              + (f"Survive every row of their proved model, and fail (if at all) only beyond it: "
                 f"{', '.join(f'`{a}`' for a in sound)} — the positive controls, the sign that the searches do "
                 f"not break what is proved. " if sound else "")
              + (f"Survive every row of their proved model that was searched, one or more of its rows not searched "
                 f"beyond the starts (the state budget): {', '.join(f'`{a}`' for a in partly)}. " if partly else "")
              + (f"Broken inside the model their source claims: {', '.join(f'`{a}`' for a in broken)} (each a "
                 f"finding, docs/findings.md)." if broken else "")]
    for a in algs:
        lines += ["", f"## `{a}`", "",
                  "| model | verdict | random runs: gathered / runs | median instants | median epochs |",
                  "| --- | --- | ---: | ---: | ---: |"]
        for r in (r for r in rep["rows"] if r["algorithm"] == a):
            b = r["batch"] or {}
            model = r["model"] + (" (*its proved model*)" if r.get("proved") else "")
            g = b.get("outcomes", {}).get("gathered", 0)
            others = ", ".join(f"{k}: {v}" for k, v in sorted(b.get("outcomes", {}).items()) if k != "gathered")
            lines.append(f"| {model} | {_cell(r)} | {g} / {b.get('runs', 0)}"
                         + (f" ({others})" if others else "") + f" | {b.get('median_instants') or '—'} | "
                         f"{b.get('median_epochs') or '—'} |")
    if rep["replays"]:
        lines += ["", "## Certificates across algorithms", "",
                  "Each certificate's start and schedule played against the other algorithms, as "
                  "`gatherlab certify CERT --against ALG` plays them (Algorithm 1's lemmas checked for it and its "
                  "variants, closure for the others; the loop repeated for "
                  f"{rep.get('passes', 10)} passes). *gathers at k*: it gathers at instant k on that schedule; "
                  "*same loop*: it makes the certified algorithm's very moves; *similar again*: it comes back to "
                  "a configuration similar to an earlier one at the same point of the schedule, every robot "
                  "active in between (a loop candidate, not certified); *claim broken at k*; *undecided*: none of "
                  "these within the passes played.", "",
                  "| certificate | " + " | ".join(f"`{a}`" for a in algs) + " |",
                  "| --- | " + " | ".join("---" for _ in algs) + " |"]
        by_cert: dict = {}
        for r in rep["replays"]:
            by_cert.setdefault((r["certificate"], r["of"]), {})[r["against"]] = r
        for (c, of), res in by_cert.items():
            cells = []
            for a in algs:
                if a == of:
                    cells.append("(its own)")
                else:
                    x = res.get(a)
                    cells.append("—" if x is None else f"{x['outcome']}" + (
                        f" at {x['instant']}" if x["outcome"] in ("gathers", "claim broken") else ""))
            lines.append(f"| [{of}, {Path(c).stem.split('--')[1]}]({c}) | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"
