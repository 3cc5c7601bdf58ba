"""The words of a run's answer: the report ``gatherlab run`` prints (and the lab
shows), exact numbers rounded for reading where they are long."""
from __future__ import annotations

from fractions import Fraction

from ..policies.faults import FAULT_MODELS, gathers_at_crashes


#: an exact number longer than this is printed rounded, as ``≈`` and 7 significant digits (``--json`` keeps it)
EXACT_SHOWN = 16
ROUNDED_NOTE = "(≈: an exact number rounded for reading; --json has it exactly)"


def _num(x) -> str:
    if isinstance(x, float):
        return f"{x:.6g}"
    text = str(x)
    if len(text) > EXACT_SHOWN:
        try:
            return f"≈{float(Fraction(text)):.7g}"
        except (ValueError, ZeroDivisionError, OverflowError):
            return text
    return text


def summary(r, plot_file=None, held=None) -> str:
    """The human-readable report of ``gatherlab run``."""
    p = r.parameters
    sched = p["scheduler"] + (f" (p = {p['p']})" if "p" in p else "")
    move = f"{p['movement']} movement"
    if "sigma" in p:
        sigma = p["sigma"]
        if isinstance(sigma, list) and sigma and all(x == sigma[0] for x in sigma):
            sigma = sigma[0]  # one σ for every robot (the event engine lists one per robot)
        each = "per robot: " + ", ".join(map(_num, sigma[:6])) + (", ..." if len(sigma) > 6 else "") \
            if isinstance(sigma, list) else _num(sigma)
        move += f" (σ = {each})"
    lines = [
        f"{p['algorithm']}: n = {r.n} ({p['init']}), {sched}, {move}, {p['arithmetic']} arithmetic, "
        f"{p['frames']} frames, {p['multiplicity']} multiplicity, seed {r.seed}",
    ]
    unit = r.unit
    if r.gathered:
        lines.append(f"outcome: gathered at {unit} {r.instants} (epoch {r.epochs}), "
                     f"at ({_num(r.point[0])}, {_num(r.point[1])})")
    elif r.cycle and r.cycle.get("kind") == "similarity":
        shrinks = Fraction(r.cycle["scale2"]) < 1
        lines.append(f"outcome: cycle up to similarity from {unit} {r.cycle['start']} (length {r.cycle['length']}, "
                     f"scale² {r.cycle['scale2']}): it repeats for ever and never gathers"
                     + (" (it converges to a point it never reaches)" if shrinks else "")
                     + "; its certificate passes the certifier (run --certificate FILE writes it)")
    elif r.cycle:
        lines.append(f"outcome: cycle detected ({r.cycle['kind']}, from {unit} {r.cycle['start']}, "
                     f"length {r.cycle['length']}) after {r.instants} {unit}s")
    else:
        lines.append(f"outcome: {r.outcome} ({r.instants} {unit}s, {r.epochs} epochs)")
    if r.suspected and not r.gathered:
        sp = r.suspected
        lines.append(f"loop suspected: the shape at {unit} {sp['at']} is that of {unit} {sp['start']} to "
                     f"{sp['digits']} digits (scale² ≈ {sp['scale2']:.6g}), every robot active in between; float "
                     f"arithmetic proves nothing: run it again with --arithmetic exact (and --certificate FILE) to "
                     f"have the loop recognised and certified")
    if r.cases:
        lines.append("cases: " + " -> ".join(r.cases))
    if p.get("crash"):
        lines.append("crash faults: " + ", ".join(f"robot {rb} before event {ev}" for rb, ev in p["crash"])
                     + (f" (fault model {p['fault_model']}: each when it allows it)" if "fault_model" in p else "")
                     + ("; the correct robots gather on the crashed robots' point"
                        if gathers_at_crashes(FAULT_MODELS.get(p.get("fault_model", "crash"))) else
                        "; gathering is of the correct robots"))
    if r.visibility is not None:
        graph = r.visibility["components"]
        lines.append(f"visibility V = {_num(r.visibility['V'])}: the visibility graph had {graph[0][1]} component(s) "
                     f"at the start, {graph[-1][1]} at the end" + (f", changing {len(graph) - 1} times"
                                                                    if len(graph) > 1 else ", throughout"))
    if r.colours is not None:
        lines.append(f"lights: {', '.join(p.get('colours', []))} at the start; {', '.join(r.colours)} at the end")
    lines.append(f"distance travelled: {r.distance:.6g}; activations: {r.activations}; "
                 f"{r.engine} engine, {r.wall_seconds:.3g} s"
                 + (f"; largest exact number: {r.max_bits} bits" if r.max_bits is not None else ""))
    if r.rescaled:
        said = ", ".join(f"by 2^{e['exponent']} at instant {e['instant']}" for e in r.rescaled[:3])
        more = f" and {len(r.rescaled) - 3} more times" if len(r.rescaled) > 3 else ""
        lines.append(f"float range: the coordinates were rescaled {said}{more} (exactly; reported in true units)")
    for v in r.violations:
        lines.append(f"claim failed: {v['claim']} at {unit} {v['instant']}: {v['detail']}")
    if p.get("check_claims") and not r.violations:
        who = r.spec['algorithm'] if r.spec else 'the algorithm'
        if "claims_watched" in p:  # the event loop checks the claims that have a meaning for one event
            # SSYNC as instants without faults: the claims are checked on each instant (as the SSYNC loop does)
            when = "after every instant" if p.get("timing") == "ssync" and "visibility" not in p and "crash" not in p \
                else "after every event"
            lines.append(f"claims: every monitored claim held on this execution ({', '.join(p['claims_watched'])} "
                         f"{when}, of the claims {who} is held to: {', '.join(held or ())})")
        else:
            lines.append("claims: every monitored claim held on this execution"
                         + (f" ({', '.join(held)}: the claims {who} is held to)" if held else ""))
    if plot_file:
        lines.append(f"plot: {plot_file}")
    if any("≈" in line for line in lines[1:3]):
        lines.append(ROUNDED_NOTE)
    return "\n".join(lines)


def _pt(p) -> str:
    return f"({_num(p[0])}, {_num(p[1])})"
