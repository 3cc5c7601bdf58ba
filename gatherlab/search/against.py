"""``gatherlab certify CERT --against ALG``: one certificate's adversary, another algorithm.

The certificate's start and its scheduler's choices — who is active at each
instant, each active robot's frame, each stop λ — are played against another
algorithm, the loop of a non-gathering certificate repeated with its relabelling
(pass k activates robot ``perm^k(r)`` where the certificate activates r). Where
the other algorithm's move differs, the same λ is kept when it is legal for that
move (``|d - q| > σ`` and ``λ |d - q| >= σ``) and the move is whole otherwise.
The safety claims the algorithm is held to (:func:`claims_of`: Algorithm 1's
lemmas for it, its variants and its repair; closure for every other algorithm)
are checked at every instant, exactly.

The answer is one of: it gathers at instant k; it follows the certificate's own
execution (the same loop); it comes back to a configuration similar to an
earlier one at the same point of the repeated schedule, with every robot active
in between (a loop candidate: not certified, since the similarity's relabelling
is not checked against the schedule's); a claim breaks at instant t; or none of
these within the passes played.
"""
from __future__ import annotations

from fractions import Fraction

from ..algorithms.base import capabilities, get_algorithm, named_in_file
from ..claims.certificate import Certificate
from ..claims.certify import Invalid, check, replay
from ..claims.replay import step_frames, unrolled
from ..claims.monitors import SAFETY, Analysis, check_transition
from ..engine.transition import apply_moves, decide_step
from ..errors import GatherlabError
from ..geometry.kernel import ExactKernel
from ..model.configuration import Configuration
from .adversary import legal
from ..geometry.canonical import canonical_form
from ..geometry.similarity import find_similarity

EXACT = ExactKernel()


def claims_of(alg) -> dict:
    """The safety claims an algorithm is held to: Algorithm 1's lemmas for it and
    the algorithms built on its rules (its variants, its repair), closure (a
    gathered configuration stays gathered) for every other algorithm."""
    held = capabilities(alg).claims
    return {c: SAFETY[c] for c in SAFETY if c in held}


def against(cert: dict, algorithm, passes: int = 30, claims=None) -> dict:
    """What ``algorithm`` does on the certificate's start and schedule; ``claims``:
    the safety claims checked at every instant (default: :func:`claims_of`)."""
    check(cert)  # a certificate that does not hold is not replayed against anything
    alg = get_algorithm(algorithm)
    if claims is None:
        claims = claims_of(alg)
    model = cert["model"]
    n = len(cert["initial"])
    sigma = [Fraction(s) for s in model["sigma"]]
    rigid = model["movement"] == "rigid"
    detection = model["multiplicity"]
    own, _, _, _ = replay(cert)  # the certified algorithm's own configurations
    config = Configuration(tuple((Fraction(x), Fraction(y)) for x, y in cert["initial"]))
    configs = [config]
    seen: dict = {}
    same = True
    adjusted = 0
    an = Analysis(config, EXACT)
    base = {"algorithm": alg.name, "certificate_algorithm": cert["algorithm"], "n": n}
    L = cert.get("loop_start") if cert["kind"] == "non-gathering" else None
    period = len(cert["steps"]) - L if L is not None else None
    actives: list = []
    # the loop repeated with its relabelling, as the float replays repeat it
    steps = unrolled(cert, passes - 1)["steps"] if L is not None else cert["steps"]
    for t, s in enumerate(steps):
        if config.is_gathered:
            return {**base, "outcome": "gathers", "instant": t,
                    "text": f"{alg.name} gathers at instant {t} on this schedule"}
        active = s["active"]
        decided = decide_step(config, active, frames=step_frames(s, config, EXACT), algorithm=alg, kernel=EXACT,
                              detection=detection)
        lam = {}
        for r, _, d in decided:
            q = config.positions[r]
            want = Fraction(s["stops"].get(str(r), "1"))
            d2 = (d[0] - q[0]) ** 2 + (d[1] - q[1]) ** 2
            if want != 1 and (rigid or not legal(want, d2, sigma[r])):
                want = Fraction(1)
                adjusted += 1
            lam[r] = want
        step = apply_moves(config, decided, kernel=EXACT, stop=lambda r, q, d, lam=lam: lam[r])
        after = Analysis(step.after, EXACT)
        fails = check_transition(step, t, EXACT, claims=claims, before=an, after=after)
        if fails:
            f = fails[0]
            return {**base, "outcome": "claim broken", "claim": f.claim, "instant": f.instant,
                    "text": f"{alg.name} breaks claim {f.claim} at instant {f.instant}: {f.detail}"}
        config, an = step.after, after
        configs.append(config)
        actives.append(set(active))
        if same and t + 1 < len(own) and config.positions != own[t + 1]:
            same = False
        if same and t + 1 == len(own) and L is not None:
            return {**base, "outcome": "same loop", "instant": t + 1,
                    "text": f"{alg.name} makes the same moves as {cert['algorithm']} here: the same loop, "
                            f"from instant {L}, never gathers"}
        # a loop of its own: the same shape at the same point of the schedule
        if L is not None and t + 1 > L and not config.is_gathered:
            phase = (t + 1 - L) % period
            form = canonical_form(config.positions)
            for i in seen.get((form, phase), []):
                if set().union(*actives[i:]) == set(range(n)) and find_similarity(
                        configs[i].positions, config.positions):
                    return {**base, "outcome": "similar again", "instant": t + 1, "loop_start": i,
                            "text": f"{alg.name} comes back to a similar configuration: configuration {t + 1} is "
                                    f"similar to configuration {i} at the same point of the schedule, every robot "
                                    f"active in between (a loop of its own if the similarity's relabelling is the "
                                    f"schedule's; not certified here: the stops of {adjusted} move(s) made whole)"}
            seen.setdefault((form, phase), []).append(t + 1)
    if config.is_gathered:
        return {**base, "outcome": "gathers", "instant": len(configs) - 1,
                "text": f"{alg.name} gathers at instant {len(configs) - 1} on this schedule"}
    played = len(configs) - 1
    return {**base, "outcome": "undecided", "instant": played,
            "text": f"{alg.name} neither gathers, nor loops, nor breaks a claim in the {played} instants played "
                    f"({passes} passes of the loop)" if L is not None else
                    f"{alg.name} has not gathered after the certificate's {played} instants, and breaks no claim"}


def against_file(path, algorithm, passes: int = 30) -> dict:
    typed = Certificate.load(path)
    if typed.events is not None:
        raise GatherlabError(f"{path} is a certificate of events: --against replays executions of SSYNC instants "
                             f"only")
    cert = typed.to_dict()
    named_in_file(cert.get("algorithm"), f"the certificate {path}")  # a plugin runs only with --trust
    try:
        return against(cert, algorithm, passes)
    except Invalid as e:
        raise GatherlabError(f"{path} is not a valid certificate ({e}): nothing to replay") from None
