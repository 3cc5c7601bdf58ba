"""Movement policies (σ floor) and schedulers (fairness)."""
import json
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gatherlab.errors import GatherlabError
from gatherlab.geometry.kernel import ExactKernel, FloatKernel
from gatherlab.policies.movement import expand_sigma, make_stop_policy as Movement
from gatherlab.policies.schedulers import make_scheduler

EXACT = ExactKernel()
coords = st.fractions(min_value=-20, max_value=20, max_denominator=50)


@settings(max_examples=200, deadline=None)
@given(st.tuples(coords, coords), st.tuples(coords, coords),
       st.fractions(min_value=Fraction(1, 100), max_value=5, max_denominator=100),
       st.sampled_from(["sigma", "random"]), st.integers(0, 1000))
def test_non_rigid_stop_respects_sigma_floor(q, d, sigma, policy, seed):
    m = Movement(policy, sigma, 1, EXACT, seed)
    lam = m.stop(0, q, d)
    d2 = EXACT.sq_dist(q, d)
    assert isinstance(lam, Fraction) and 0 < lam <= 1
    if d2 <= sigma * sigma:
        assert lam == 1  # within reach: the robot gets there
    else:
        assert lam * lam * d2 >= sigma * sigma  # never short of σ
        if policy == "sigma":  # and not more than one grid step beyond
            assert (lam - Fraction(1, 1 << 20)) ** 2 * d2 < sigma * sigma


def test_float_sigma_stops_at_exactly_sigma():
    m = Movement("sigma", 0.5, 1, FloatKernel(), 0)
    assert m.stop(0, (0.0, 0.0), (3.0, 4.0)) == pytest.approx(0.1)
    assert m.stop(0, (0.0, 0.0), (0.3, 0.4)) == 1


def test_rigid_always_reaches():
    m = Movement("rigid", None, 1, EXACT, 0)
    assert m.stop(0, (Fraction(0), Fraction(0)), (Fraction(100), Fraction(0))) == 1


def test_sigma_per_robot():
    assert expand_sigma("0.1,0.2,1/3", 3) == [Fraction(1, 10), Fraction(1, 5), Fraction(1, 3)]
    assert expand_sigma(0.25, 2) == [Fraction(1, 4)] * 2
    m = Movement("sigma", [1, 2], 2, EXACT, 0)
    q, d = (Fraction(0), Fraction(0)), (Fraction(10), Fraction(0))
    assert m.stop(0, q, d) == Fraction(1, 10) and m.stop(1, q, d) == Fraction(1, 5)


@pytest.mark.parametrize("bad, msg", [("0", "must be > 0"), ("-1", "must be > 0"), ("abc", "number"),
                                      ("0.1,0.2", "lists 2 values but there are 3"), ("0.1,0,0.1", "robot 1")])
def test_bad_sigma(bad, msg):
    with pytest.raises(GatherlabError, match=msg):
        expand_sigma(bad, 3)


def test_random_scheduler_never_empty_and_fair():
    rng = np.random.default_rng(0)
    s = make_scheduler("random", 7, rng, p=0.05, fairness_bound=4)
    idle = [0] * 7
    for t in range(2000):
        a = s.activate(t)
        assert a and a <= set(range(7))
        for i in range(7):
            idle[i] = 0 if i in a else idle[i] + 1
        assert max(idle) < 4


def test_random_scheduler_default_bound_and_p_errors():
    s = make_scheduler("random", 3, np.random.default_rng(0), p=0.5)
    assert (0.5 ** (s.bound - 1)) <= 1e-6 < 0.5 ** (s.bound - 2)
    assert make_scheduler("random", 3, np.random.default_rng(0), p=1.0).bound == 1
    for p in (0, -0.1, 1.5, float("nan")):
        with pytest.raises(GatherlabError, match="--p must be in"):
            make_scheduler("random", 3, np.random.default_rng(0), p=p)


def test_fsync_round_robin():
    assert make_scheduler("fsync", 3, None).activate(5) == {0, 1, 2}
    rr = make_scheduler("round-robin", 3, None)
    assert [set(rr.activate(t)) for t in range(4)] == [{0}, {1}, {2}, {0}] and rr.bound == 3


def test_replay_parsing_and_bound(tmp_path):
    f = tmp_path / "a.txt"
    f.write_text("0 1\n# comment\n2\n\n1,2\n")
    s = make_scheduler("replay", 3, None, replay=f)
    assert [set(s.activate(t)) for t in range(4)] == [{0, 1}, {2}, {1, 2}, {0, 1}]
    assert s.bound == 3  # robot 0: active at 0, then again at 3
    j = tmp_path / "a.json"
    j.write_text(json.dumps({"activations": [[0], [1, 2]]}))
    assert make_scheduler("replay", 3, None, replay=j).bound == 2


@pytest.mark.parametrize("text, msg", [
    ("0\n1\n", "robot 2 is never activated"), ("0 1 2\n\n0 7\n", "names robot 7"),
    ("[[0,1,2], []]", "activation set 1 is empty"), ("0 x\n", "line 1"), ("[[0, 1", "invalid JSON"),
    ('{"activations": 3}', "expected a list")])
def test_replay_errors(tmp_path, text, msg):
    f = tmp_path / "r.txt"
    f.write_text(text)
    with pytest.raises(GatherlabError, match=msg):
        make_scheduler("replay", 3, None, replay=f)


def test_unknown_scheduler_suggests():
    with pytest.raises(GatherlabError, match="did you mean 'round-robin'"):
        make_scheduler("round_robin", 3, None)
