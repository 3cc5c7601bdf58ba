"""The pure transition and the Simulation shell: outcomes, clocks, checks."""
import math
from fractions import Fraction

import numpy as np
import pytest

import gatherlab
from gatherlab.algorithms.base import Decision
from gatherlab.engine import FairnessError, Simulation
from gatherlab.engine.transition import transition
from gatherlab.model.frames import FrameSource
from gatherlab.geometry.kernel import ExactKernel, FloatKernel
from gatherlab.model.configuration import Configuration
from gatherlab.policies.movement import make_stop_policy as Movement

EXACT = ExactKernel()


def conf(k, raw):
    return Configuration(tuple(k.point(x, y) for x, y in raw))


@pytest.mark.parametrize("scheduler", ["fsync", "round-robin", "random"])
def test_closure_gathered_start_stays_gathered_for_an_epoch(scheduler, kernel):
    r = gatherlab.simulate([(1, 2)] * 5, scheduler=scheduler, arithmetic=kernel.name, seed=0)
    assert r.outcome == "gathered" and r.instants == 0 and r.epochs == 0
    assert r.activations >= 5 and not r.violations  # closure was checked on a whole epoch


class Restless:
    """A broken algorithm: a robot on a gathered point steps away (breaks closure)."""
    name, requires, summary, cases, frame_invariant = "restless", "none", "", ("x",), True

    def compute(self, view, kernel):
        if len(view.points) == 1:
            return Decision((kernel.num(1), kernel.num(0)), "gathered", "leave")
        return gatherlab.get_algorithm("sec-centre").compute(view, kernel)


def test_closure_violation_is_reported():
    r = gatherlab.simulate([(0, 0)] * 3, algorithm=Restless(), scheduler="fsync", movement="rigid",
                           arithmetic="exact", seed=0, max_instants=5)
    assert r.violations and r.violations[0]["claim"] == "closure" and r.violations[0]["instant"] == 1


def test_transition_is_pure_and_moves_only_active_robots():
    c = conf(EXACT, [(0, 0), (4, 0), (0, 4)])
    src = FrameSource("random", EXACT, 12345)
    frames = {0: src.frame(0, c.positions[0])}
    alg = gatherlab.get_algorithm("dieudonne-petit")
    s1 = transition(c, {0}, frames=frames, algorithm=alg, kernel=EXACT, detection="strong",
                    stop=lambda r, q, d: Fraction(1, 2))
    s2 = transition(c, {0}, frames=frames, algorithm=alg, kernel=EXACT, detection="strong",
                    stop=lambda r, q, d: Fraction(1, 2))
    assert s1 == s2 and s1.before == c
    assert s1.after.positions == ((1, 1), (4, 0), (0, 4))  # halfway to the centre (2, 2)
    assert s1.case == "sec-no-inside" and s1.steps[0].destination == (2, 2)


def test_float_robots_that_meet_share_coordinates():
    """Different frames round the SEC centre differently; the robots must still
    form one multiplicity there."""
    k = FloatKernel(1e-9)
    c = conf(k, [(0.1, 0.0), (4.3, 0.0), (0.1, 4.3)] * 3)
    r = gatherlab.simulate([(float(x), float(y)) for x, y in c.positions], scheduler="fsync",
                           movement="rigid", seed=3)
    assert r.outcome == "gathered" and r.instants == 1 and len({tuple(p) for p in r.final}) == 1


def test_distance_travelled(kernel):
    r = gatherlab.simulate([(0, 0), (4, 0), (0, 4)], scheduler="fsync", movement="rigid",
                           arithmetic=kernel.name, seed=0)
    assert r.gathered and r.instants == 1 and r.distance == pytest.approx(3 * 2 * math.sqrt(2))


def test_budget_runs_out_honestly():
    r = gatherlab.simulate(n=7, init="disk", algorithm="centroid", scheduler="round-robin",
                           movement="rigid", arithmetic="exact", seed=1, max_instants=30)
    assert r.outcome == "not gathered within budget" and r.instants == 30 and not r.gathered
    assert r.epochs == 5  # 30 instants of round-robin over 7 robots: 4 whole epochs and a partial one


@pytest.mark.filterwarnings("ignore:n = 6 is even")
def test_even_n_reaching_bivalence_is_a_fixed_point():
    # n = 6, all active: (1,0) joins (0,0) and (3,0) joins (4,0) at the same
    # instant: then 3 + 3, and nobody moves again. (Activated one at a time, the
    # first to arrive makes a unique maximum and the robots gather.)
    cfg = [(0, 0), (0, 0), (4, 0), (4, 0), (1, 0), (3, 0)]
    r = gatherlab.simulate(cfg, scheduler="random", p=1.0, movement="rigid", arithmetic="exact", seed=0)
    assert r.outcome == "cycle detected" and r.cycle["length"] == 0 and "fixed point" in r.cycle["kind"]
    f = gatherlab.simulate(cfg, scheduler="fsync", movement="rigid", arithmetic="exact", seed=0)
    assert f.outcome == "cycle detected" and f.cycle == {
        "start": 2, "length": 0, "kind": "fixed point: no robot moved in a whole epoch"}
    g = gatherlab.simulate(cfg, scheduler="round-robin", movement="rigid", arithmetic="exact", seed=0)
    assert g.outcome == "gathered"


def test_no_cycle_claimed_when_a_tie_could_go_either_way():
    # (2,3) is equidistant from the two maximal points: a frame-dependent tie.
    # Random frames may keep breaking it differently, so no cycle can be claimed
    # from a repeat that involved it; the run must still end honestly.
    cfg = [(0, 0), (0, 0), (4, 0), (4, 0), (2, 3)]
    r = gatherlab.simulate(cfg, scheduler="fsync", movement="rigid", arithmetic="exact", seed=0)
    assert r.outcome == "gathered"  # the tie-breaker joins one point: 3 vs 2


class Swap:
    """Two robots that trade places forever: a genuine cycle, not a fixed point."""
    name, requires, summary, cases, frame_invariant = "swap", "none", "", ("swap",), True

    def compute(self, view, kernel):
        return Decision(1 - view.me, "swap", "swap") if len(view.points) == 2 else Decision(view.me, "swap", "stay")


def test_exact_repeat_is_a_cycle():
    start = [(0, 0), (0, 0), (1, 0)]
    r = gatherlab.simulate(start, algorithm=Swap(), scheduler="fsync", movement="rigid", seed=0)
    # the configuration of instant 1 comes back at instant 3
    assert r.outcome == "cycle detected" and r.cycle == {"start": 1, "length": 2, "kind": "exact repeat"}
    # under a random scheduler a repeat proves nothing: the run goes on (here the
    # first lone activation lets them meet)
    r = gatherlab.simulate(start, algorithm=Swap(), scheduler="random", movement="rigid",
                           seed=0, max_instants=50)
    assert r.outcome != "cycle detected"


class Rotate:
    """Each robot moves to the next occupied point counter-clockwise about the
    centroid of the points (frame-dependent: run it with global frames)."""
    name, requires, summary, cases, frame_invariant = "rotate", "none", "", ("rotate",), False

    def compute(self, view, kernel):
        pts = view.points
        cx = sum(p[0] for p in pts) / len(pts)
        cy = sum(p[1] for p in pts) / len(pts)
        order = sorted(range(len(pts)), key=lambda i: math.atan2(float(pts[i][1] - cy), float(pts[i][0] - cx)))
        return Decision(order[(order.index(view.me) + 1) % len(order)], "rotate", "rotate")


@pytest.mark.parametrize("k", [3, 5, 7])
def test_long_cycles_are_found_with_constant_memory(k):
    start = [(math.cos(2 * math.pi * i / k), math.sin(2 * math.pi * i / k)) for i in range(k)]
    r = gatherlab.simulate(start, algorithm=Rotate(), scheduler="fsync", movement="rigid",
                           frames="global", seed=0, max_instants=1000)
    assert r.outcome == "cycle detected" and r.cycle["length"] == k
    # the same algorithm under random frames proves nothing: no cycle is claimed
    r = gatherlab.simulate(start, algorithm=Rotate(), scheduler="fsync", movement="rigid",
                           frames="random", seed=0, max_instants=200)
    assert r.outcome != "cycle detected"


class Starve:
    """A scheduler that states bound 2 but never activates robot 0."""
    name, deterministic, bound, period = "starve", True, 2, 1

    def activate(self, t):
        return frozenset({1, 2})

    def active(self, t):
        return np.array([1, 2])

    def describe(self):
        return {}


def test_fairness_bound_is_verified():
    c = conf(EXACT, [(0, 0), (4, 0), (0, 4)])
    sim = Simulation(c, algorithm=gatherlab.get_algorithm("dieudonne-petit"), scheduler=Starve(),
                     movement=Movement("sigma", "1/10", 3, EXACT, 0),
                     frames=FrameSource("global", EXACT, 0), kernel=EXACT)
    with pytest.raises(FairnessError, match="idle 2 instants"):
        sim.run()


def test_epochs_and_replay_exactness():
    a = gatherlab.simulate(n=9, init="clusters", seed=11, movement="random", arithmetic="exact")
    b = gatherlab.simulate(n=9, init="clusters", seed=11, movement="random", arithmetic="exact")
    strip = lambda d: {k: v for k, v in d.items() if k != "wall_seconds"}  # noqa: E731
    assert strip(a.to_dict()) == strip(b.to_dict())  # the seed replays the run exactly
    assert a.parameters["seed"] == 11 and a.parameters["initial"]
    c = gatherlab.simulate(n=9, init="clusters", seed=None)
    assert isinstance(c.seed, int)  # a drawn seed is reported


def test_recorded_trajectory():
    r = gatherlab.simulate(n=5, seed=2, record=True, scheduler="fsync", movement="sigma", sigma=0.2)
    assert len(r.trajectory) >= r.instants + 1 and r.trajectory[0].n == 5
