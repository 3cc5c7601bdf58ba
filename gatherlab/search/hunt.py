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
from dataclasses import dataclass, field
from fractions import Fraction
from pathlib import Path


from .._random import draw_seed, streams
from ..algorithms.base import check_detection, get_algorithm
from ..claims.artefact import artefact
from ..claims.certificate import Certificate
from ..claims.monitors import CLAIMS, SAFETY, Analysis, check_configuration, check_transition, progress_failures
from ..engine.backends import bits
from ..engine.transition import apply_moves, decide_step
from ..errors import GatherlabError
from ..geometry.kernel import ExactKernel, exact_str, parse_number
from ..model.configuration import Configuration
from .adversary import choose_active, choose_stops, make_frame, palette
from .bivalent import bivalent_certificate
from ..claims.replay import compare_float
from .canonical import canonical_form
from .similarity import find_similarity, scale2
from .starts import SHAPES, hunt_start
from .store import Store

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
    bivalent: int = 0


def parse_ns(text) -> list[int]:
    """'5', '3-9' or '3,5,7' as a list of robot counts."""
    if isinstance(text, int):
        return [text]
    out = []
    if not re.fullmatch(r"\s*[0-9]+(\s*-\s*[0-9]+)?(\s*,\s*[0-9]+(\s*-\s*[0-9]+)?)*\s*", str(text)) \
            or len(str(text)) > 200:
        raise GatherlabError(f"--n must be a number, a range such as 3-9 or a list such as 3,5,7; got {str(text)[:40]!r}")
    try:
        for part in str(text).split(","):
            if "-" in part.strip()[1:]:
                a, b = part.split("-", 1)
                lo, hi = int(a), int(b)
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


class Interrupted(Exception):
    """Ends a hunt from outside (the CLI raises it on SIGTERM) with an exit code."""

    def __init__(self, code: int = 143):
        super().__init__(f"interrupted ({code})")
        self.code = code


class Hunt:
    def __init__(self, algorithm="dieudonne-petit", ns="3-9", *, movement="non-rigid", sigma=None,
                 frames="random", multiplicity="strong", force=False, fairness_bound=None,
                 seed=None, budget=30.0, episodes=None, out=None, max_steps=40, max_bits=512,
                 shapes=None, lookahead=4, progress=None, overwrite=False):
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
        if budget is None or not 0 < budget < math.inf:
            raise GatherlabError(f"--budget must be a finite number of seconds > 0, got {budget!r}")
        self.budget = float(budget)
        if episodes is not None and episodes < 1:
            raise GatherlabError(f"--episodes must be >= 1, got {episodes}")
        self.episodes = episodes
        self.seed = draw_seed() if seed is None else seed
        self.rng = streams(self.seed).init
        self.out = Path(out) if out else None
        self.parameters = {"algorithm": self.alg.name, "seed": self.seed, "n": self.ns,
                           "movement": movement, "frames": frames, "multiplicity": multiplicity}
        # an unusable folder fails now, not after the search; files go out as found
        self.store = Store(self.out, overwrite=overwrite, about=self.parameters) if self.out else None
        self.deadline = float("inf")
        self.interrupted: int | None = None
        self.max_steps, self.max_bits = int(max_steps), int(max_bits)
        self.shapes = list(shapes or SHAPES)
        self.lookahead = max(1, int(lookahead))
        self.progress = progress
        self.stats = {n: Stats() for n in self.ns}
        self.found: dict[tuple, dict] = {}   # (claim, n) -> certificate (shortest)
        self.artefacts: list[dict] = []
        self.impossibility: dict[int, dict] = {}

    # -- certificates -----------------------------------------------------
    def model(self, n) -> dict:
        return {"scheduler": "ssync-adversary", "fairness_bound": self.bound(n),
                "movement": "rigid" if self.rigid else "non-rigid",
                "sigma": [_s(self.sigma)] * n, "multiplicity": self.multiplicity, "frames": self.frames}

    def bound(self, n) -> int:
        return int(self.fairness_bound or 2 * n)

    def _base(self, ep: Episode, steps) -> dict:
        """The arguments every certificate of an episode shares."""
        return {"algorithm": self.alg.name, "n": ep.n, "model": self.model(ep.n), "start_shape": ep.shape,
                "initial": ep.initial, "steps": steps, "seed": self.seed}

    def _safety(self, ep: Episode, steps, failure) -> dict:
        return Certificate.safety(**self._base(ep, steps), claim=failure.claim, instant=failure.instant,
                                  label=CLAIMS[failure.claim], detail=failure.detail).to_dict()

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
    def episode(self, n: int, shape: str) -> Episode:
        rng = self.rng
        start = hunt_start(shape, n, rng)
        ep = Episode(n, shape, start)
        config = Configuration(tuple(start))
        ep.configs.append(config)
        stats = self.stats[n]
        if config.is_bivalent:
            stats.bivalent += 1
        an = Analysis(config, EXACT)
        for f in check_configuration(config, 0, EXACT, analysis=an):
            self._record((f.claim, n), 0, lambda f=f: self._safety(ep, [], f))
        idle = [0] * n
        bound = self.bound(n)
        sigma = [self.sigma] * n
        gathered_for = 0
        for t in range(self.max_steps):
            if time.monotonic() > self.deadline:  # the budget holds inside an episode too
                ep.end = "unfinished"
                break
            if config.is_gathered:
                gathered_for += 1
                if gathered_for > 2:
                    ep.end = "gathered"
                    break
            # look ahead: try a few moves of the adversary, keep one that breaks a
            # claim if there is one, otherwise the first
            # (random moves first, then every "one point's robots all go the whole way")
            tries = []
            forced = {i for i in range(n) if idle[i] >= bound - 1}
            plans = [None] * self.lookahead + [
                {i for i in range(n) if config.positions[i] == p} | forced for p in config.points]
            for group in plans:
                active, specs, lam, step = self._try(config, idle, bound, sigma, group)
                after = Analysis(step.after, EXACT)
                fails = check_transition(step, t, EXACT, before=an, after=after)
                tries.append((active, specs, lam, step, after, fails))
                if fails:
                    break
            active, specs, lam, step, after, fails = tries[-1] if tries[-1][5] else tries[0]
            for i in range(n):
                idle[i] = 0 if i in active else idle[i] + 1
            ep.steps.append({
                "active": sorted(active),
                "stops": {str(r): _s(lam[r]) for r in sorted(active)},
                "frames": {str(r): {"cos": str(specs[r][0]), "sin": str(specs[r][1]), "scale": "1",
                                    "mirror": specs[r][2]} for r in sorted(active)}})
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
        stats.episodes += 1
        return ep

    def _try(self, config, idle, bound, sigma, group=None):
        """One candidate move of the adversary: random, or ``group`` active with full moves."""
        rng, n = self.rng, config.n
        active = group if group is not None else choose_active(rng, n, idle, bound, config)
        specs = {r: self.palette[int(rng.integers(len(self.palette)))] for r in active}
        frames = {r: make_frame(config.positions[r], specs[r]) for r in active}
        decided = decide_step(config, active, frames=frames, algorithm=self.alg, kernel=EXACT,
                              detection=self.multiplicity)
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
            claims = [f.claim for f in progress_failures(n, cases + [Analysis(last, EXACT).case], 0, "")]
            self._record(("non-gathering", n), len(ep.steps), lambda i=i, perm=perm, sim=sim, claims=claims: Certificate.non_gathering(
                **self._base(ep, list(ep.steps)), loop_start=i, permutation=perm, similarity=sim, claims=claims,
                detail=f"configuration {len(ep.configs) - 1} is similar to configuration {i}").to_dict())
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

    def run(self) -> dict:
        """Search until the budget or the episode count is spent, or an interrupt
        (KeyboardInterrupt, :class:`Interrupted`) ends it: what was found is on
        disk as it was found, and the summary is written either way."""
        t0 = time.monotonic()
        self.deadline = t0 + self.budget
        last = t0
        try:
            for n in self.ns:
                # the impossibility hands the two groups frames turned by 180°: not
                # an execution of the global-frame model
                if n % 2 == 0 and self.frames != "global":
                    self.bivalent_adversary(n)
            k = 0
            while time.monotonic() < self.deadline and (self.episodes is None or k < self.episodes):
                n = self.ns[k % len(self.ns)]
                shape = self.shapes[(k // len(self.ns)) % len(self.shapes)]
                ep = self.episode(n, shape)
                if k % 10 == 0 and ep.steps:
                    self.float_check(Certificate.trace(**self._base(ep, list(ep.steps)),
                                                       detail="a sample of the search").to_dict())
                k += 1
                if self.progress and time.monotonic() - last >= 2:
                    last = time.monotonic()
                    self.progress(self.progress_line(time.monotonic() - t0))
            for cert in list(self.found.values()):
                self.float_check(cert)
        except KeyboardInterrupt:
            self.interrupted = 130
        except Interrupted as e:
            self.interrupted = e.code
        rep = self.report(time.monotonic() - t0)
        if self.store:
            self.store.finish(rep)
        return rep

    def progress_line(self, elapsed) -> str:
        eps = sum(s.episodes for s in self.stats.values())
        inst = sum(s.instants for s in self.stats.values())
        found = ", ".join(f"{c} (n={n})" for c, n in sorted(self.found)) or "nothing"
        return f"[{elapsed:5.1f}s] {eps} episodes, {inst} instants; found: {found}"

    def report(self, elapsed) -> dict:
        files = {}
        if self.store:
            for claim, n in list(self.found) + [("bivalent", n) for n in self.impossibility]:
                files[(claim, n)] = self.store.path(f"{claim}-n{n}")
        claims = {}
        for c in CLAIMS:
            hits = sorted((n, cert) for (cl, n), cert in self.found.items()
                          if cl == c or (cl == "non-gathering" and c in cert.get("claims", [])))
            if hits:
                n, cert = hits[0]
                key = (c, n) if (c, n) in self.found else ("non-gathering", n)
                claims[c] = {"status": "broken", "n": [h[0] for h in hits], "instants": len(cert["steps"]),
                             "certificate": files.get(key), "detail": cert.get("detail", "")}
            else:
                claims[c] = {"status": "held" if c in SAFETY else "no counterexample found"}
        return {"algorithm": self.alg.name, "seed": self.seed, "budget_seconds": self.budget,
                "elapsed_seconds": round(elapsed, 2),
                "model": self.model(0) | {"sigma": _s(self.sigma),
                                          "fairness_bound": self.fairness_bound or "2n"},
                "by_n": {n: vars(s) for n, s in self.stats.items()}, "claims": claims,
                "impossibility": {n: files.get(("bivalent", n), "found") for n in self.impossibility},
                "artefacts": len(self.artefacts), "interrupted": self.interrupted,
                "out": str(self.out) if self.out else None}


def format_report(rep: dict) -> str:
    lines = [f"hunt: {rep['algorithm']}, {rep['elapsed_seconds']} s, seed {rep['seed']}",
             "", f"{'n':>3} {'episodes':>9} {'instants':>9} {'gathered':>9} {'unfinished':>10} "
                 f"{'too large':>9} {'loops':>6}"]
    for n, s in rep["by_n"].items():
        lines.append(f"{n:>3} {s['episodes']:>9} {s['instants']:>9} {s['gathered']:>9} {s['unfinished']:>10} "
                     f"{s['too_large']:>9} {s['cycles']:>6}")
    lines += ["", f"{'claim':18} status"]
    for c, v in rep["claims"].items():
        if v["status"] == "broken":
            where = f" -> {v['certificate']}" if v.get("certificate") else ""
            lines.append(f"{c:18} BROKEN for n in {v['n']} ({v['instants']} instants){where}")
        else:
            lines.append(f"{c:18} {v['status']}")
    for n, f in rep["impossibility"].items():
        lines.append(f"even n = {n}: a bivalent start never gathers (certificate {f})")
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
