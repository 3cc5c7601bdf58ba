"""The event core runs SSYNC: an SSYNC run played as events (``engine="events"``:
each instant's activation set Looks together, then each active robot's Move
ends at its stop policy's stop) is the same execution as the SSYNC engine's —
the same configuration after every instant, the same gathering point — for
every scheduler, stop policy, frame policy and start drawn here. So the SSYNC
run loop and its backends are a faster way to run what the core runs."""
import warnings

from hypothesis import given, settings
from hypothesis import strategies as st

import gatherlab

ALGORITHMS = ["dieudonne-petit", "centroid", "sec-centre", "gather-r2", "weighted-centre-of-gravity",
              "centre-of-gravity", "dp-ignore-closest", "dp-careless-maxp2", "dieudonne-petit-repaired"]
INSTANTS = 40


@settings(max_examples=80, deadline=None)
@given(st.sampled_from(ALGORITHMS), st.integers(2, 7), st.integers(0, 2 ** 32 - 1),
       st.sampled_from(["random", "fsync", "round-robin"]), st.sampled_from(["rigid", "sigma", "random"]),
       st.sampled_from(["random", "chirality", "global", "fixed"]),
       st.sampled_from(["disk", "clusters", "collinear", "polygon", "bivalent"]))
def test_an_ssync_run_on_the_event_core_is_the_same_execution(alg, n, seed, scheduler, movement, frames, init):
    kw = dict(n=n, seed=seed, algorithm=alg, arithmetic="exact", movement=movement, scheduler=scheduler,
              frames=frames, init=init, record=True)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # even n: no theorem
        ssync = gatherlab.simulate(engine="faithful", max_instants=INSTANTS, max_bits=3000, **kw)
        # the same budget of instants, and one long enough for the core's checkpoints to meet a loop
        same = gatherlab.simulate(engine="events", max_instants=INSTANTS, max_bits=3000, **kw)
        core = gatherlab.simulate(engine="events", max_instants=3 * INSTANTS, max_bits=3000, **kw)
    assert [c.positions for c in same.trajectory] == [c.positions for c in core.trajectory][:len(same.trajectory)]
    if ssync.outcome == "bivalent: impossible":
        assert same.outcome == core.outcome == ssync.outcome
        return
    assert core.engine == "async" and core.parameters["engine"] == "events"
    a = [c.positions for c in ssync.trajectory]
    b = [c.positions for c in core.trajectory]
    m = min(len(a), len(b))
    assert m >= 2 or ssync.instants == 0
    assert a[:m] == b[:m]
    if ssync.gathered:  # the same point (the event core confirms it after its own closure epoch)
        assert core.gathered and core.point == ssync.point
    if ssync.outcome == same.outcome and ssync.outcome != "exact numbers too large":
        # counted alike: the instant it gathered (or the instants played) and the epochs begun then
        # (numbers that outgrow the bound stop the core at the move that made them, inside its instant)
        assert (same.instants, same.epochs) == (ssync.instants, ssync.epochs)
    # a repeated state under a deterministic schedule: both loops' CycleDetector finds it (the core's
    # budget covers as many instants), and a cycle the core finds is no execution the SSYNC engine gathers
    if ssync.outcome == "cycle detected" and ssync.cycle["kind"] == "exact repeat":
        assert core.outcome == "cycle detected" and core.cycle["kind"] == "exact repeat"
    if core.outcome == "cycle detected":
        assert ssync.outcome in ("cycle detected", "not gathered within budget")


def test_the_event_core_finds_the_loop_and_refutes_the_same_claims():
    # a broken variant under round-robin: the SSYNC engine finds an exact repeat of 12 instants; the core
    # finds the same loop, 24 events (each instant one Look and one Move), and the same claims refuted
    kw = dict(n=3, seed=1, algorithm="dp-restless", arithmetic="exact", movement="rigid", scheduler="round-robin",
              init="polygon", frames="global", check_claims=True)
    ssync = gatherlab.simulate(engine="faithful", max_instants=200, **kw)
    core = gatherlab.simulate(engine="events", max_instants=200, **kw)
    assert ssync.outcome == core.outcome == "cycle detected"
    assert (ssync.cycle["length"], core.cycle["length"]) == (12, 24)
    claims = {v["claim"] for v in ssync.violations}
    assert {"closure", "theorem"} <= claims and {v["claim"] for v in core.violations} == claims


def test_the_event_core_counts_an_ssync_budget_in_instants():
    kw = dict(algorithm="dieudonne-petit", scheduler="round-robin", movement="sigma", arithmetic="exact", seed=0,
              n=5, max_instants=300)
    ssync, core = gatherlab.simulate(engine="faithful", **kw), gatherlab.simulate(engine="events", **kw)
    assert ssync.outcome == core.outcome == "gathered" and ssync.point == core.point
    # in instants, not events: both say at which instant the robots gathered, and the epochs begun then
    assert (core.instants, core.epochs) == (ssync.instants, ssync.epochs)
    cut = dict(kw, max_instants=7)
    ssync, core = gatherlab.simulate(engine="faithful", **cut), gatherlab.simulate(engine="events", **cut)
    assert ssync.outcome == core.outcome == "not gathered within budget"
    assert (core.instants, core.epochs) == (ssync.instants, ssync.epochs) == (7, 2)
