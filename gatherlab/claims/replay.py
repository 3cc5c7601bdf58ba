"""Replaying an exact trace in float arithmetic, to find arithmetic artefacts."""
from __future__ import annotations

from fractions import Fraction

from .monitors import Analysis, check_transition
from ..engine.transition import transition
from ..geometry.frames import Frame
from ..geometry.kernel import ExactKernel, FloatKernel
from ..model.configuration import Configuration


def step_frames(step, config, kernel):
    """The frames a certificate's step gives its active robots (the identity when it names none)."""
    out = {}
    for r in step["active"]:
        f = step.get("frames", {}).get(str(r), {"cos": "1", "sin": "0", "scale": "1", "mirror": False})
        out[r] = Frame(config.positions[r], kernel.num(Fraction(f["cos"])), kernel.num(Fraction(f["sin"])),
                       kernel.num(Fraction(f["scale"])), bool(f["mirror"]))
    return out


def transitions(cert: dict, alg, detection: str, kernel):
    """The transitions (:class:`~gatherlab.engine.transition.Step`) of a
    certificate's steps under ``kernel``, one per step, in order."""
    config = Configuration(tuple((kernel.num(Fraction(x)), kernel.num(Fraction(y))) for x, y in cert["initial"]))
    for step in cert["steps"]:
        lam = {int(r): kernel.num(Fraction(v)) for r, v in step["stops"].items()}
        s = transition(config, set(step["active"]), frames=step_frames(step, config, kernel), algorithm=alg,
                       kernel=kernel, detection=detection, stop=lambda r, q, d, lam=lam: lam.get(r, kernel.num(1)))
        yield s
        config = s.after


def replay(cert: dict, alg, detection: str, kernel):
    """The configurations, cases and claim failures of a certificate's steps under ``kernel``."""
    config = Configuration(tuple((kernel.num(Fraction(x)), kernel.num(Fraction(y))) for x, y in cert["initial"]))
    configs, cases, fails = [config], [], []
    an = Analysis(config, kernel)
    for t, s in enumerate(transitions(cert, alg, detection, kernel)):
        after = Analysis(s.after, kernel)
        fails.extend((f.claim, f.instant) for f in check_transition(s, t, kernel, before=an, after=after))
        config, an = s.after, after
        configs.append(config)
        cases.append(s.case)
    return configs, cases, fails


def unrolled(cert: dict, passes: int) -> dict:
    """A non-gathering certificate with its loop repeated ``passes`` more times.

    In the next pass robot ``permutation[i]`` does what robot i did (same stop,
    same frame; frames only matter to the tie of ``choose_closest_position``)."""
    L, perm = cert["loop_start"], cert["permutation"]
    loop = cert["steps"][L:]
    steps = list(cert["steps"])
    relabel = list(range(len(perm)))
    for _ in range(passes):
        relabel = [perm[relabel[i]] for i in range(len(perm))]
        for s in loop:
            steps.append({"active": sorted(relabel[r] for r in s["active"]),
                          "stops": {str(relabel[int(r)]): v for r, v in s["stops"].items()},
                          "frames": {str(relabel[int(r)]): v for r, v in s.get("frames", {}).items()}})
    return {**cert, "steps": steps}


def compare_float(cert: dict, alg, detection: str, tolerance: float = 1e-9, instants: int = 400) -> dict | None:
    """None when the float replay follows the exact one; otherwise what differs.

    A non-gathering loop is repeated until about ``instants`` instants: the float
    run may gather where the exact one provably never does."""
    if cert.get("kind") == "non-gathering":
        L = cert["loop_start"]
        loop = len(cert["steps"]) - L
        _, e_cases, _ = replay(cert, alg, detection, ExactKernel())
        long = unrolled(cert, max(0, (instants - len(cert["steps"])) // max(1, loop)))
        f_configs, f_cases, _ = replay(long, alg, detection, FloatKernel(tolerance))
        # the exact cases repeat with the loop (a case is invariant under similarity)
        expected = [e_cases[t] if t < len(e_cases) else e_cases[L + (t - L) % loop] for t in range(len(f_cases))]
        diff = {}
        gathered = next((t for t, c in enumerate(f_configs) if c.is_gathered), None)
        if gathered is not None:
            diff["gathered"] = {"exact": "never (certified loop)", "float": f"at instant {gathered}"}
        t = next((t for t, (a, b) in enumerate(zip(expected, f_cases)) if a != b), None)
        if t is not None:
            diff["cases"] = {"instant": t, "exact": expected[t], "float": f_cases[t]}
        if not diff:
            return None
        end = (gathered if gathered is not None else t) + 1
        diff["float_trace"] = [[[float(x), float(y)] for x, y in c.positions] for c in f_configs[:end + 1]]
        return diff
    e_configs, e_cases, e_fails = replay(cert, alg, detection, ExactKernel())
    f_configs, f_cases, f_fails = replay(cert, alg, detection, FloatKernel(tolerance))
    diff = {}
    if e_cases != f_cases:
        t = next(i for i, (a, b) in enumerate(zip(e_cases, f_cases)) if a != b)
        diff["cases"] = {"instant": t, "exact": e_cases[t], "float": f_cases[t]}
    if sorted(set(e_fails)) != sorted(set(f_fails)):
        diff["claims"] = {"exact": sorted(set(e_fails)), "float": sorted(set(f_fails))}
    if e_configs[-1].is_gathered != f_configs[-1].is_gathered:
        diff["gathered"] = {"exact": e_configs[-1].is_gathered, "float": f_configs[-1].is_gathered}
    if not diff:
        return None
    diff["float_trace"] = [[[float(x), float(y)] for x, y in c.positions] for c in f_configs]
    diff["exact_trace"] = [[[str(x), str(y)] for x, y in c.positions] for c in e_configs]
    return diff
