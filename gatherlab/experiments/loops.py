"""Loops up to similarity in one run: what ``gatherlab run`` recognises under a
deterministic schedule and movement in exact arithmetic.

A run under FSYNC or round-robin with rigid moves (every robot reaches its
destination), whose decisions do not depend on the frames drawn (a global frame,
or a frame-invariant algorithm that took no frame-dependent tie), repeats for
ever once its configuration comes back *similar* to an earlier one along a
stretch of the schedule that the scheduler repeats under the similarity's
relabelling: it never gathers, even when the loop shrinks (then it converges to
a point it never reaches). Other runs are not watched: a replayed file's sets are
not a function of the instant, and a stop policy's stops need not repeat at the
next pass's scale. The exact-repeat test of
the run loop cannot see such a loop: each pass is smaller, so no state repeats,
and the exact numbers grow until the run gives up.

:class:`SimilarityLoops` watches every instant: the canonical form of the
configuration (:func:`~gatherlab.geometry.canonical.canonical_form`) is looked
up among the earlier ones; a configuration of the same form is matched by an
exact similarity (:func:`~gatherlab.geometry.similarity.find_similarity`); the
stretch between them must activate every robot (a fair loop); and the loop is
then written as a certificate (:meth:`~gatherlab.claims.certificate.Certificate.
non_gathering`, the frames of the steps the identity, which the decisions do not
depend on) and **checked by the certifier** (:func:`~gatherlab.claims.certify.
check`), which replays it and checks that the scheduler repeats it. Only a
certificate the certifier accepts ends the run, with ``cycle`` ``{"kind":
"similarity", "start", "length", "scale2", "certificate"}``; nothing is claimed
from a candidate it refuses.
"""
from __future__ import annotations

from fractions import Fraction

import numpy as np

from ..algorithms.base import capabilities
from ..claims.certificate import Certificate
from ..claims.certify import check
from ..claims.exact import Invalid
from ..geometry.canonical import canonical_form
from ..geometry.kernel import exact_str
from ..geometry.similarity import find_similarity, scale2
from ..policies.movement import expand_sigma

#: runs of more robots are not watched (a canonical form per instant costs O(n² log n) exact operations)
MAX_N = 64
#: the candidates checked by the certifier in one run: a run whose similar shapes the certifier keeps refusing
#: stops asking (its answer is then the run loop's own)
MAX_CHECKS = 32
IDENTITY = {"cos": "1", "sin": "0", "scale": "1", "mirror": False}


class SimilarityLoops:
    """The loop recogniser of one run (module docstring); ``after`` is called by the
    run loop after every instant before the robots gathered."""

    def __init__(self, algorithm, initial, model: dict, frames_matter: bool):
        self.alg, self.model = algorithm, model
        self.n = len(initial)
        self.initial = [[exact_str(x), exact_str(y)] for x, y in initial]
        self.configs = [tuple(initial)]
        self.forms: dict = {canonical_form(self.configs[0]): [0]}
        self.steps: list[dict] = []
        self.frames_matter = frames_matter  # a tie taken under drawn frames ends the watch
        self.checks = 0
        self.off = False

    def after(self, t: int, positions, active, report) -> dict | None:
        """After instant ``t - 1 -> t``: the loop found (a cycle record), or None."""
        if self.off:
            return None
        if report.step is None or (report.tie and self.frames_matter) or t != len(self.configs):
            # no per-robot stops to write, the frames drawn made a decision, or instants went unwatched (a
            # gathering that broke up: the closure claim's, not a loop's)
            self.off = True
            return None
        stops = {str(s.robot): exact_str(Fraction(s.lam)) for s in report.step.steps}
        act = [int(r) for r in active]
        self.steps.append({"active": act, "stops": {str(r): stops.get(str(r), "1") for r in act},
                           "frames": {str(r): IDENTITY for r in act}})
        config = tuple(positions)
        self.configs.append(config)
        form = canonical_form(config)
        earlier = self.forms.setdefault(form, [])
        found = None
        for i in reversed(earlier):
            found = self._loop(i, t)
            if found or self.off:
                break
        earlier.append(t)
        return found

    def _loop(self, i: int, t: int) -> dict | None:
        match = find_similarity(self.configs[i], self.configs[t])
        if not match:
            return None
        sim, perm = match
        if set().union(*(s["active"] for s in self.steps[i:t])) != set(range(self.n)):
            return None  # a robot never active in the stretch: unfair if repeated
        if scale2(sim) < 1 and self._partial(i, t):
            return None  # a stop short of its target, of length >= σ, cannot repeat at a smaller scale
        cert = Certificate.non_gathering(
            algorithm=self.alg.name, n=self.n, model=self.model, start_shape="run", initial=self.initial,
            steps=list(self.steps), loop_start=i, permutation=perm, similarity=sim, claims=[],
            detail=f"configuration {t} is similar to configuration {i}").to_dict()
        self.checks += 1
        if self.checks > MAX_CHECKS:
            self.off = True
            return None
        try:
            check(cert)
        except Invalid:
            return None  # the scheduler does not repeat this stretch under the relabelling, or a tie differs
        return {"kind": "similarity", "start": i, "length": t - i, "scale2": exact_str(scale2(sim)),
                "certificate": cert}

    def _partial(self, i: int, t: int) -> bool:
        for s, before, after in zip(self.steps[i:t], self.configs[i:t], self.configs[i + 1:t + 1]):
            for r, v in s["stops"].items():
                if Fraction(v) != 1 and after[int(r)] != before[int(r)]:
                    return True
        return False


#: float runs: two shapes are the same when their pairwise squared distances, over the largest, agree to this
FLOAT_DIGITS = 9


class FloatLoops:
    """A float run's suspicion of a loop up to similarity: no proof (the rounding
    may hide a difference), so the run goes on, and what it saw is kept in
    ``suspected`` — the first instant whose shape (its pairwise squared distances
    over the largest, to :data:`FLOAT_DIGITS` digits) equals an earlier one's along
    a stretch that activates every robot — for the report to say where to look and
    how to check it exactly."""

    def __init__(self, initial):
        self.n = len(initial)
        self.forms: dict = {}
        self.actives: list[set] = []
        self.d2max: list[float] = []
        self.suspected: dict | None = None
        self._shape(0, initial)

    def _shape(self, t: int, positions) -> None:
        P = np.asarray(positions, dtype=float)
        with np.errstate(all="ignore"):  # (a run near the float range: its rescaler decides, not this)
            d2 = ((P[:, None, :] - P[None, :, :]) ** 2).sum(axis=2)[np.triu_indices(self.n, 1)]
        top = float(d2.max()) if d2.size else 0.0
        self.d2max.append(top)
        if top <= 0 or not np.isfinite(top):
            return
        with np.errstate(all="ignore"):
            form = tuple(np.round(np.sort(d2) / top, FLOAT_DIGITS).tolist())
        for i in reversed(self.forms.get(form, [])):
            if set().union(*self.actives[i:t]) == set(range(self.n)):
                self.suspected = {"start": i, "at": t, "length": t - i, "scale2": top / self.d2max[i],
                                  "digits": FLOAT_DIGITS}
                return
        self.forms.setdefault(form, []).append(t)

    def after(self, t: int, positions, active, report) -> dict | None:
        if self.suspected is None and t == len(self.d2max):
            self.actives.append({int(r) for r in active})
            self._shape(t, positions)
        return None  # a suspicion never ends the run


#: the schedulers whose schedule the certifier checks a loop repeats (their activation sets are a function of
#: the instant alone): a loop of theirs, with whole moves, is the run's own for ever. (A replayed file's sets,
#: or a stop policy whose stops the next, smaller pass would not repeat, are not: those runs are not watched.)
SCHEDULES = ("fsync", "round-robin")


def watched(spec, alg, n: int) -> bool:
    """Whether a run of ``spec`` is watched for loops up to similarity: a scheduler of :data:`SCHEDULES`,
    rigid moves, frames that do not decide (global, or a frame-invariant algorithm), at most :data:`MAX_N`
    robots (in exact arithmetic a loop is certified; in float arithmetic one is only suspected)."""
    invariant = capabilities(alg).frame_invariant
    return (spec.scheduler in SCHEDULES and spec.movement == "rigid" and n <= MAX_N
            and spec.frames in ("global", "chirality", "random") and (spec.frames == "global" or invariant))


def watch(spec, alg, n: int, kernel, scheduler, movement, frames, start) -> SimilarityLoops | FloatLoops | None:
    """The recogniser of a run built from ``spec`` (:class:`FloatLoops` in float
    arithmetic), or None when :func:`watched` says the run is not one it can watch."""
    if not watched(spec, alg, n):
        return None
    if not kernel.exact:
        return FloatLoops(start.positions)
    model = {"timing": "ssync", "scheduler": spec.scheduler, "fairness_bound": int(scheduler.bound),
             "movement": "rigid" if spec.movement == "rigid" else "non-rigid",
             # (rigid moves never stop short: the searches' σ of 1/64 then, which no step uses)
             "sigma": [exact_str(Fraction(s)) for s in expand_sigma(spec.value("sigma") or "1/64", n)],
             "multiplicity": spec.multiplicity, "frames": spec.frames}
    return SimilarityLoops(alg, start.positions, model, frames_matter=spec.frames != "global")
