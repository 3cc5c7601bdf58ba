"""The paper's algorithm takes random odd-n starts from every generator to gathering.

Every generator (co-located robots included), fsync and random schedulers, every
movement policy, both arithmetics. Exact runs use n >= 5: with n = 3 every robot
stays on the SEC and each partial move makes a new centre whose numbers double
(see test_exact_growth_is_reported below).
"""

import pytest

import gatherlab
from gatherlab.experiments.generators import GENERATORS


@pytest.mark.parametrize("arithmetic", ["float", "exact"])
@pytest.mark.parametrize("movement", ["rigid", "sigma", "random"])
@pytest.mark.parametrize("scheduler", ["fsync", "random"])
@pytest.mark.parametrize("init", sorted(GENERATORS))
def test_odd_n_gathers(init, scheduler, movement, arithmetic):
    for n, seed in [(5, 0), (9, 1), (11, 2)]:
        r = gatherlab.simulate(n=n, init=init, seed=seed, scheduler=scheduler, movement=movement,
                               arithmetic=arithmetic, max_instants=20_000,
                               **({"sigma": "0.05"} if movement != "rigid" else {}))
        assert r.outcome == "gathered", (n, seed, r.outcome, r.cases)
        assert not r.violations
        # every instant before gathering was in one case of the algorithm
        assert sum(r.case_instants.values()) == r.instants
        # every robot ends on the gathering point
        assert all(p == r.point for p in r.final)


@pytest.mark.parametrize("init", sorted(GENERATORS))
def test_float_follows_exact(init):
    """Same seed, same frames, scheduler and stop draws: the float execution
    follows the exact one (same cases, outcome and instants, close positions)."""
    for scheduler, movement in [("fsync", "rigid"), ("random", "rigid"), ("random", "random"),
                                ("round-robin", "sigma")]:
        kw = dict(n=9, init=init, seed=4, scheduler=scheduler, movement=movement,
                  **({"sigma": "0.1"} if movement != "rigid" else {}))
        e = gatherlab.simulate(arithmetic="exact", **kw)
        f = gatherlab.simulate(arithmetic="float", **kw)
        assert (f.outcome, f.cases, f.case_instants, f.instants, f.epochs) == (
            e.outcome, e.cases, e.case_instants, e.instants, e.epochs), (scheduler, movement)
        for (fx, fy), (ex, ey) in zip(f.final, e.final):
            assert abs(fx - float(gatherlab.geometry.parse_number(ex))) < 1e-6
            assert abs(fy - float(gatherlab.geometry.parse_number(ey))) < 1e-6


def test_exact_growth_is_reported_not_a_hang():
    r = gatherlab.simulate(n=3, init="disk", seed=0, scheduler="random", movement="sigma",
                           arithmetic="exact", sigma="0.05", max_bits=2048)
    assert r.outcome == "exact numbers too large" and r.max_bits > 2048
    f = gatherlab.simulate(n=3, init="disk", seed=0, scheduler="random", movement="sigma",
                           arithmetic="float", sigma="0.05")
    assert f.outcome == "gathered"


def test_round_robin_and_replay_gather():
    r = gatherlab.simulate(n=7, init="clusters", seed=3, scheduler="round-robin", movement="sigma")
    assert r.gathered and r.epochs == -(-r.instants // 7)
    r = gatherlab.simulate(n=5, init="disk", seed=3, scheduler="replay",
                           replay=[[0, 1], [2], [3, 4], [0, 2, 4]], movement="random")
    assert r.gathered and r.fairness["bound"] == 4  # robot 1: active at 0, then at 4


def test_even_n_warns_and_bivalent_start_is_impossible():
    with pytest.warns(gatherlab.api.ModelWarning, match="even"):
        r = gatherlab.simulate(n=6, init="bivalent", seed=0)
    assert r.outcome == "bivalent: impossible" and r.instants == 0 and not r.gathered


@pytest.mark.filterwarnings("ignore:n = .* is even")
def test_a_bivalent_start_is_run_under_fsync():
    # the adversary cannot split the groups: the centre of gravity gathers (Pactole's Peleg.v) ...
    for engine in ("faithful", "fast"):
        r = gatherlab.simulate(n=6, init="bivalent", seed=0, scheduler="fsync", engine=engine,
                               algorithm="weighted-centre-of-gravity", movement="rigid")
        assert r.outcome == "gathered" and r.instants == 1
    # ... and Algorithm 1 keeps both maximal points: nobody moves; under random, the shortcut
    r = gatherlab.simulate(n=6, init="bivalent", seed=0, scheduler="fsync")
    assert r.outcome == "cycle detected" and not r.gathered
