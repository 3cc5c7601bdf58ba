"""The systematic search's parts: the start classes, the adversary's choices, the
labelled canonical form, the volume it states, and the certifier's scheduler
checks its certificates rely on."""
import copy
import re
from fractions import Fraction as F
from itertools import combinations_with_replacement

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gatherlab.claims.certify import Invalid, check
from gatherlab.errors import GatherlabError
from gatherlab.search import Hunt
from gatherlab.geometry.canonical import labelled_similarity, state_key
from gatherlab.geometry.similarity import apply, find_similarity
from gatherlab.search.systematic import (CIRCLE, Adversary, Systematic, activations, circle_points, grid_starts,
                                         initial_labels)
from tests.strategies import configurations, rational_frames


def _classes_by_brute_force(n, box):
    """Every multiset of the box (no translation normalisation), grouped by an
    exact similarity search: an independent count of the classes."""
    pts = [(F(x), F(y)) for x in range(-box, box + 1) for y in range(-box, box + 1)]
    reps: list = []
    for combo in combinations_with_replacement(pts, n):
        if len(set(combo)) == 1:
            continue
        if not any(find_similarity(list(r), list(combo)) for r in reps):
            reps.append(combo)
    return len(reps)


@pytest.mark.parametrize("n, box", [(2, 1), (3, 1), (4, 1), (2, 2)])
def test_the_start_classes_are_the_similarity_classes(n, box):
    starts, looked, complete = grid_starts(n, box)
    assert complete
    assert len(starts) == _classes_by_brute_force(n, box)
    assert looked >= len(starts)
    # no two starts similar, none gathered
    assert all(len(set(s)) > 1 for s in starts)
    for i, a in enumerate(starts):
        for b in starts[i + 1:]:
            assert find_similarity(list(a), list(b)) is None


@given(st.integers(1, 2000))
@settings(max_examples=60, deadline=None)
def test_circle_points_are_every_integer_point_of_the_circle(r2):
    pts = circle_points(r2)
    assert pts[-1] == (0, 0)
    brute = {(x, y) for x in range(-45, 46) for y in range(-45, 46) if x * x + y * y == r2}
    assert set(pts[:-1]) == brute and len(pts) == len(brute) + 1


def test_a_circle_class_holds_the_multisets_of_its_points():
    assert circle_points(25) == CIRCLE  # "circle" is "circle:25"
    starts, looked, complete = grid_starts(3, 1, "circle:5")
    pts = set(circle_points(5))
    assert complete and all(set(s) <= pts for s in starts)
    # every multiset looked at (9 points, 3 robots, none gathered), one per similarity class
    assert looked == len(list(combinations_with_replacement(range(9), 3))) - 9
    for i, a in enumerate(starts):
        assert all(find_similarity(list(a), list(b)) is None for b in starts[i + 1:])


def test_ssync_activation_sets_honour_the_fairness_bound():
    pos = ((F(0), F(0)), (F(1), F(0)), (F(0), F(1)))
    adv = Adversary(fairness_bound=3)
    assert len(activations(adv, pos, (0, 0, 0))) == 7  # every non-empty subset
    forced = activations(adv, pos, (2, 0, 0))  # robot 0 idled bound - 1 instants
    assert len(forced) == 4 and all(0 in a for a in forced)
    # two robots on one point with one label are interchangeable: 0, 1 or 2 of them
    pos2 = ((F(0), F(0)), (F(0), F(0)), (F(0), F(1)))
    assert sorted(map(tuple, activations(adv, pos2, (0, 0, 0)))) == [(0,), (0, 1), (0, 1, 2), (0, 2), (2,)]


def test_round_robin_takes_every_order_up_to_symmetry():
    scalene = ((F(0), F(0)), (F(3), F(0)), (F(0), F(1)))
    iso = ((F(0), F(0)), (F(1), F(0)), (F(0), F(1)))  # the reflection swaps the two legs
    rr = Adversary(scheduler="round-robin")
    assert len(initial_labels(rr, scalene)) == 6
    assert len(initial_labels(rr, iso)) == 3
    labels = initial_labels(rr, scalene)[0]
    assert activations(rr, scalene, labels) == [[labels.index(2)]]


def _image(sim, p):
    return apply(sim, p)


@settings(max_examples=150, deadline=None)
@given(configurations(min_size=2, max_size=7), rational_frames(), st.randoms(use_true_random=False),
       st.lists(st.integers(0, 3), min_size=7, max_size=7))
def test_the_labelled_form_is_invariant_and_the_similarity_respects_labels(config, frame, rnd, labs):
    labels = labs[:len(config)]
    moved = [frame.to_local(p) for p in config]  # a similarity of the plane
    order = list(range(len(config)))
    rnd.shuffle(order)
    b = [moved[i] for i in order]
    b_labels = [labels[i] for i in order]
    assert state_key(config, labels) == state_key(b, b_labels)
    if len(set(config)) > 1:
        sim, perm = labelled_similarity(config, labels, b, b_labels)
        for i, p in enumerate(config):
            assert _image(sim, p) == b[perm[i]] and b_labels[perm[i]] == labels[i]
        # up to isometry the scale counts
        if frame.scale != 1:
            assert state_key(config, labels, isometry=True) != state_key(b, b_labels, isometry=True)


def test_labels_tell_states_apart():
    a = [(F(0), F(0)), (F(4), F(0)), (F(0), F(1))]
    assert state_key(a, [0, 1, 2]) != state_key(a, [1, 0, 2])
    assert labelled_similarity(a, [0, 1, 2], a, [1, 0, 2]) is None


def test_the_volume_is_stated_and_a_cut_search_says_so():
    full = Systematic("dieudonne-petit", 3, box=1, depth=3).run()
    v = full["volume"]
    assert v["complete_depth"] == 3 and v["start_classes"] == 8 and v["states"] > 8 and v["stopped"] is None
    assert "every start with integer coordinates in [-1, 1]^2 up to similarity (8 classes)" in full["words"]
    assert "fairness bound 6" in full["words"] and "to depth 3:" in full["words"]
    cut = Systematic("dieudonne-petit", 3, box=1, depth=6, max_states=20).run()
    assert cut["volume"]["complete_depth"] < 6
    assert "only (asked 6: the state budget (20) was spent)" in cut["words"]


def _rr_cert():
    rep = Systematic("dieudonne-petit", 3, Adversary(scheduler="round-robin", movement="rigid"), box=1,
                     depth=6).run()
    return rep["found"]["non-gathering"]


def test_scheduler_kinds_are_checked_by_the_certifier():
    cert = _rr_cert()
    assert cert["model"]["scheduler"] == "round-robin" and check(cert).startswith("valid")
    bad = copy.deepcopy(cert)
    bad["steps"][0]["active"] = [0, 1]
    bad["steps"][0]["stops"]["1"] = "1"
    with pytest.raises(Invalid, match="round-robin"):
        check(bad)
    fs = copy.deepcopy(cert)
    fs["model"]["scheduler"] = "fsync"
    with pytest.raises(Invalid, match="FSYNC"):
        check(fs)


@pytest.mark.parametrize("kwargs, message", [
    ({"movement": "rigid", "stops": "all"}, "--stops all needs non-rigid moves"),
    ({"executor": "dask"}, "--executor dask needs --address"),
    ({"address": "tcp://127.0.0.1:1"}, "use it with --executor dask"),
    ({"box": 7}, "--box is at most 6"),
    ({"box": 0}, "--box must be an integer >= 1"),
    ({"jobs": 0}, "--jobs must be an integer >= 1"),
    ({"search": "deep"}, "--search is one of"),
    ({"stops": "some"}, "--stops is full or all"),
    ({"starts": "disc"}, "--starts is box, line, circle or circle:K"),
    ({"starts": "circle:"}, "--starts is box, line, circle or circle:K"),
    ({"starts": "circle:0"}, "--starts is box, line, circle or circle:K"),
    ({"starts": "circle:3"}, "x² + y² = 3 has no integer points"),
])
def test_hunt_options_are_checked(kwargs, message):
    with pytest.raises(GatherlabError, match=re.escape(message)):
        Hunt("dieudonne-petit", "3", episodes=1, **kwargs)


def test_a_lattice_needs_an_odd_n():
    with pytest.raises(GatherlabError, match="--lattice searches odd n"):
        Hunt("dieudonne-petit", "4", episodes=1, lattice=True, frames="global").run()
