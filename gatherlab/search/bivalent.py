"""The impossibility for even n, made concrete for any algorithm.

From a bivalent start (n/2 robots on each of two points A and B) the adversary
hands the robots at B the frame of the robots at A turned by 180 degrees about the
midpoint M, so both groups see the same view and move symmetrically:

* the robots at A would move to M: activate only them (a full move), then the
  robots at B, each time with frames that make their view the one the first group
  had. The result is bivalent again, a quarter of the size: a loop of two steps;
* otherwise activate everyone with full moves: the result is bivalent again (or
  unchanged): a loop of one step.

Either way every robot acts in every pass and every move is a full move, legal
at every scale: the execution never gathers.
"""
from __future__ import annotations

from fractions import Fraction

from ..claims.certificate import Certificate
from ..engine.transition import decide, transition
from ..geometry.frames import Frame
from ..geometry.kernel import ExactKernel
from ..model.configuration import Configuration
from ..geometry.similarity import find_similarity

K = ExactKernel()


def _spec(f: Frame) -> dict:
    return {"cos": str(f.cos), "sin": str(f.sin), "scale": str(f.scale), "mirror": f.mirror}


def bivalent_certificate(alg, n: int, detection: str, sigma, seed, model) -> dict:
    A, B = (Fraction(0), Fraction(0)), (Fraction(4), Fraction(0))
    start = Configuration(tuple([A] * (n // 2) + [B] * (n // 2)))
    fa = Frame(A, Fraction(1), Fraction(0), Fraction(1), False)
    fb = Frame(B, Fraction(-1), Fraction(0), Fraction(1), False)  # turned by 180 degrees
    group_a, group_b = list(range(n // 2)), list(range(n // 2, n))
    _, d_a = decide(start, 0, fa, alg, K, detection)
    M = ((A[0] + B[0]) / 2, (A[1] + B[1]) / 2)
    one = Fraction(1)
    steps, configs = [], [start]

    def play(config, active, frames):
        step = transition(config, set(active), frames=frames, algorithm=alg, kernel=K,
                          detection=detection, stop=lambda r, q, d: one)
        steps.append({"active": sorted(active), "stops": {str(r): "1" for r in sorted(active)},
                      "frames": {str(r): _spec(frames[r]) for r in sorted(active)}})
        configs.append(step.after)
        return step.after

    if d_a == M:
        c1 = play(start, group_a, {r: fa for r in group_a})
        # B-robots now see {B, M}; the frame x -> fa(A - 2 (x - B)) gives them the
        # view the A-robots had of {A, B}: rotation by 180 degrees, scale 2.
        fb2 = Frame(B, -fa.cos, -fa.sin, fa.scale * 2, fa.mirror)
        play(c1, group_b, {r: fb2 for r in group_b})
        plan = "the robots at A move to the midpoint: activate one group at a time"
    else:
        frames = {r: (fa if r in group_a else fb) for r in range(n)}
        play(start, range(n), frames)
        plan = "activate everyone: the groups move symmetrically and stay two groups of n/2"
    found = find_similarity(configs[0].positions, configs[-1].positions)
    if not found:
        raise RuntimeError("the bivalent adversary did not close its loop")  # a bug, not a finding
    sim, perm = found
    return Certificate.non_gathering(
        algorithm=alg.name, n=n, model=model, start_shape="bivalent", initial=start.positions, steps=steps,
        loop_start=0, permutation=perm, similarity=sim, claims=[],
        detail=f"even n = {n}, bivalent start: {plan}", seed=seed).to_dict()
