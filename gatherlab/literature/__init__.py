"""A conformance suite of published results: each case a versioned fixture
(``gatherlab/literature/cases/*.json``) with the configuration, the model, the
expected outcome and its source, checked by ``gatherlab literature`` and on every
CI run (``tests/literature/``).

A case's ``check`` is one of:

* ``run``: ``gatherlab.simulate`` with the case's configuration (or ``n`` and a
  generator) and options, for each seed; the outcome must be ``expect.outcome``;
  ``expect.within`` bounds the instants;
* ``converges``: the same runs; the diameter of the configuration must shrink
  below ``expect.shrink`` of the start's within the instants (and, with
  ``expect.not_gathered``, no run gathers; with ``expect.kept``, a list of
  claims, no run breaks one of them);
* ``certificate``: a certificate (inline) that ``gatherlab certify`` must accept,
  of the ``expect.kind`` given;
* ``bivalent``: for every algorithm named (``"*"``: every registered one of
  robots without lights, which the impossibility is about, and with unlimited
  visibility, which its certificates model) and
  every even n given, the bivalent adversary's
  certificate must be accepted: no algorithm gathers from a bivalent start;
* ``hunt``: the systematic search, with the case's adversary, start box (and
  ``starts``: its class, as ``hunt --starts``) and depth, must find
  ``expect.claim``, and its certificate must be accepted; or, with
  ``expect.nothing``, find nothing in the whole state space (every depth: an
  answer cut at a depth is not enough);
* ``async-hunt``: the ASYNC hunt's random episodes (``hunt``: its options) must
  find ``expect.claim`` (its certificate accepted), or with ``expect.nothing``
  find nothing: a negative answer, with its volume;
* ``exhaustive``: the exhaustive search of every event order of the model
  (``search``: its options, as ``hunt --search exhaustive`` takes them) must find
  ``expect.claim`` (its certificate accepted), or with ``expect.nothing`` close
  the whole state graph with nothing found (an answer cut by its state budget
  is not enough).

Fixtures are versioned (``format`` ``gatherlab-literature-1``, a ``version`` per
case): a changed expectation is a new version, with the reason in ``history``.
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass
from fractions import Fraction
from importlib import resources
from pathlib import Path

from ..algorithms.base import algorithm_names, capabilities, get_algorithm
from ..api import simulate
from ..claims.certify_async import check_async
from ..search.async_hunt import AsyncHunt
from ..claims.certify import Invalid, check
from ..errors import GatherlabError
from ..search.bivalent import bivalent_certificate
from ..search.exhaustive import Exhaustive
from ..search.systematic import Adversary, Systematic

FORMAT = "gatherlab-literature-1"
CHECKS = ("run", "converges", "certificate", "bivalent", "hunt", "async-hunt", "exhaustive")


@dataclass(frozen=True)
class CaseResult:
    id: str
    ok: bool
    observed: str
    expected: str
    source: str

    def to_dict(self) -> dict:
        return dict(self.__dict__)


def case_files() -> list[Path]:
    folder = resources.files(__package__) / "cases"
    return sorted(Path(str(p)) for p in folder.iterdir() if p.name.endswith(".json"))


def load_case(path) -> dict:
    try:
        case = json.loads(Path(path).read_text())
    except (OSError, ValueError) as e:
        raise GatherlabError(f"{path}: not a literature case ({e})") from None
    if not isinstance(case, dict) or case.get("format") != FORMAT:
        raise GatherlabError(f"{path}: not a literature case (format must be {FORMAT!r})")
    for key in ("id", "version", "source", "statement", "check", "expect"):
        if key not in case:
            raise GatherlabError(f"{path}: missing field {key!r}")
    if case["check"] not in CHECKS:
        raise GatherlabError(f"{path}: check must be one of {', '.join(CHECKS)}, got {case['check']!r}")
    return case


def load_cases() -> list[dict]:
    return [load_case(p) for p in case_files()]


def _runs(case):
    opts = dict(case.get("options", {}))
    for seed in case.get("seeds", [0]):
        if "configuration" in case:
            yield seed, simulate(case["configuration"], algorithm=case["algorithm"], seed=seed, **opts)
        else:
            yield seed, simulate(n=case["n"], algorithm=case["algorithm"], seed=seed, **opts)


def _diameter2(points) -> Fraction:
    """The squared diameter, exactly (exact coordinates are strings such as "3/4")."""
    pts = [(Fraction(x), Fraction(y)) for x, y in points]
    return max((p[0] - q[0]) ** 2 + (p[1] - q[1]) ** 2 for p in pts for q in pts)


def _run(case) -> tuple[bool, str, str]:
    want = case["expect"]["outcome"]
    within = case["expect"].get("within")
    seen = []
    ok = True
    unit = "instant"
    for seed, r in _runs(case):
        good = str(r.outcome) == want and (within is None or r.instants <= within)
        ok &= good
        unit = "event" if r.engine.startswith("async") else "instant"  # the event engine counts events
        seen.append(f"seed {seed}: {r.outcome} at {unit} {r.instants}")
    exp = want + (f" within {within} {unit}{'s' if within != 1 else ''}" if within else "") + f", every seed of {case.get('seeds', [0])}"
    most = max((int(s.rsplit(" ", 1)[1]) for s in seen), default=0)
    return ok, "; ".join(seen) if not ok else f"{len(seen)} runs: {want}" + (
        f" (at most {most} {unit}{'s' if most != 1 else ''})" if seen else ""), exp


def _converges(case) -> tuple[bool, str, str]:
    shrink = case["expect"]["shrink"]
    kept = case["expect"].get("kept", [])  # claims no run may break (e.g. connectivity)
    ratios, gathered, broken, looped = [], 0, 0, []
    for _, r in _runs(case):
        cycle = r.cycle or {}
        if cycle.get("kind") == "similarity" and Fraction(cycle["scale2"]) < 1:
            # a certified loop that shrinks the configuration, repeated for ever: its diameter goes below any
            # bound and it never gathers (the run stopped where it recognised the loop)
            looped.append(cycle["scale2"])
            ratios.append(0.0)
        else:
            ratios.append(math.sqrt(_diameter2(r.final) / _diameter2(r.parameters["initial"])))
        gathered += r.gathered
        broken += any(v["claim"] in kept for v in r.violations)
    ok = max(ratios) <= shrink and not (case["expect"].get("not_gathered") and gathered) and not broken
    obs = f"{len(ratios)} runs: final diameter / start's at most {max(ratios):.3g}; {gathered} gathered" + (
        f"; {', '.join(kept)} broken in {broken}" if kept else "") + (
        f"; {len(looped)} ended in a certified loop up to similarity that shrinks for ever (scale² "
        f"{', '.join(sorted(set(looped)))} a pass)" if looped else "")
    exp = f"diameter below {shrink:g} of the start's" + (", none gathered" if case["expect"].get("not_gathered")
                                                         else "") + (f", {', '.join(kept)} kept" if kept else "")
    return ok, obs, exp


def _certificate(case) -> tuple[bool, str, str]:
    cert = case["certificate"]
    try:
        verdict = check(cert)
    except Invalid as e:
        return False, f"rejected: {e}", f"a valid {case['expect']['kind']} certificate"
    ok = cert.get("kind") == case["expect"]["kind"] and verdict.startswith("valid")
    return ok, verdict, f"a valid {case['expect']['kind']} certificate"


def _bivalent(case) -> tuple[bool, str, str]:
    names = ([a for a in algorithm_names() if not capabilities(get_algorithm(a)).luminous
              and not capabilities(get_algorithm(a)).needs_visibility]
             if case["algorithms"] == "*" else case["algorithms"])
    bad = []
    count = 0
    for name in names:
        alg = get_algorithm(name)
        for n in case["ns"]:
            model = {"scheduler": "ssync-adversary", "fairness_bound": 2 * n, "movement": "rigid",
                     "sigma": ["1"] * n, "multiplicity": "strong", "frames": "random"}
            try:
                check(bivalent_certificate(alg, n, "strong", None, 0, model))
                count += 1
            except Invalid as e:
                bad.append(f"{name} n = {n}: {e}")
    exp = f"every algorithm ({len(names)}), every n of {case['ns']}: a certified loop from the bivalent start"
    return not bad, "; ".join(bad) if bad else f"{count} certificates, all valid", exp


def _hunt(case) -> tuple[bool, str, str]:
    claim = case["expect"].get("claim")
    h = case["hunt"]
    adv = Adversary(**h.get("adversary", {}))
    if case["expect"].get("nothing"):
        rep = Systematic(case["algorithm"], case["n"], adv, box=h.get("box"), depth=h.get("depth"),
                         starts=h.get("starts", "box")).run()
        complete = bool(rep["volume"]["closed"])  # (every reachable state expanded)
        return (not rep["found"] and complete, rep["words"],
                "the systematic search expands every reachable state and finds nothing")
    rep = Systematic(case["algorithm"], case["n"], adv, box=h.get("box"), depth=h.get("depth"),
                     starts=h.get("starts", "box"), until={claim}).run()
    exp = f"the systematic search finds {claim}"
    if claim not in rep["found"]:
        return False, rep["words"], exp
    try:
        verdict = check(rep["found"][claim])
    except Invalid as e:
        return False, f"found, but the certificate is rejected: {e}", exp
    return True, f"found {claim}: {verdict.split(';')[0]}", exp


def _async_hunt(case) -> tuple[bool, str, str]:
    rep = AsyncHunt(case["algorithm"], [case["n"]], **case.get("hunt", {})).run()
    if case["expect"].get("nothing"):
        return not rep["found"], rep["words"][0], "the ASYNC hunt finds nothing in these episodes"
    claim = case["expect"]["claim"]
    exp = f"the ASYNC hunt finds {claim}"
    cert = rep["found"].get(f"{claim}-n{case['n']}")
    if cert is None:
        return False, rep["words"][0], exp
    try:
        verdict = check_async(cert)
    except Invalid as e:
        return False, f"found, but the certificate is rejected: {e}", exp
    return True, f"found {claim}: {verdict.split(';')[0]}", exp


def _exhaustive(case) -> tuple[bool, str, str]:
    opts = dict(case.get("search", {}))
    if case["expect"].get("nothing"):
        rep = Exhaustive(case["algorithm"], case["n"], **opts).run()
        return (not rep["found"] and bool(rep["volume"]["closed"]), rep["words"],
                "the exhaustive search closes the whole state graph and finds nothing")
    claim = case["expect"]["claim"]
    rep = Exhaustive(case["algorithm"], case["n"], until={claim}, **opts).run()
    exp = f"the exhaustive search finds {claim}"
    cert = rep["found"].get(claim)
    if cert is None:
        return False, rep["words"], exp
    try:
        verdict = check_async(cert)
    except Invalid as e:
        return False, f"found, but the certificate is rejected: {e}", exp
    return True, f"found {claim}: {verdict.split(';')[0]}", exp


def run_case(case: dict) -> CaseResult:
    ok, observed, expected = {"run": _run, "converges": _converges, "certificate": _certificate,
                              "bivalent": _bivalent, "hunt": _hunt, "async-hunt": _async_hunt,
                              "exhaustive": _exhaustive}[case["check"]](case)
    return CaseResult(f"{case['id']} v{case['version']}", bool(ok), observed, expected, case["source"])


def table(results) -> str:
    lines = ["| case | result | expected | observed | source |", "| --- | --- | --- | --- | --- |"]
    for r in results:
        lines.append(f"| {r.id} | {'pass' if r.ok else '**FAIL**'} | {r.expected} | {r.observed} | {r.source} |")
    return "\n".join(lines)
