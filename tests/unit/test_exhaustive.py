"""The exhaustive search's parts: its cuts, its strongly connected components, its
stated stops, and its refusals."""
from fractions import Fraction

import pytest

from gatherlab.errors import GatherlabError
from gatherlab.search.exhaustive import Exhaustive, parse_cuts


def test_cuts_parse_and_always_hold_whole_moves():
    assert parse_cuts("sigma,1/2", rigid=False) == ("sigma", Fraction(1, 2), "whole")
    assert parse_cuts(None, rigid=True) == (Fraction(1, 2), "whole")
    assert parse_cuts(None, rigid=False) == ("sigma", Fraction(1, 2), "whole")
    for bad, msg in [("1/0", "not whole"), ("3/2", "strictly between 0 and 1"), ("0.5", "p/q"), ("half", "not whole")]:
        with pytest.raises(GatherlabError, match=msg):
            parse_cuts(bad, rigid=False)


def test_components_are_the_cycles_of_the_graph_without_gathered_states():
    e = Exhaustive("viglietta-2", 2, movement="rigid")
    # 0 -> 1 -> 2 -> 1 (a cycle), 2 -> 3 (gathered) -> 3, 0 -> 4 -> 4 (a self-loop), 5 alone
    e.edges = [[1, 4], [2], [1, 3], [3], [4], []]
    e.gath = [False, False, False, True, False, False]
    e.depth_of = [0, 1, 2, 3, 1, 0]
    e.parent = [-1, 0, 1, 2, 0, -1]
    assert e.components() == [[1, 2], [4]]


def test_the_state_budget_is_a_stated_stop():
    rep = Exhaustive("dieudonne-petit", 3, movement="rigid", box=1, max_states=50).run()
    v = rep["volume"]
    assert v["stopped"] == "the state budget (50) was spent" and not v["closed"]
    assert f"complete to depth {v['complete_depth']} only (asked 40: the state budget (50) was spent)" in rep["words"]


def test_the_memory_bound_is_a_stated_stop():
    rep = Exhaustive("dieudonne-petit", 3, movement="rigid", box=1, max_memory=0.05).run()
    v = rep["volume"]
    assert v["stopped"] == "the memory bound (0.05 MB, counted) was reached" and v["memory_bytes"] > 0.05 * 2 ** 20


@pytest.mark.parametrize("kw, msg", [
    ({"n": 7}, "at most 6"), ({"n": 1}, "--n must be a whole number >= 2"),
    ({"movement": "jumpy"}, "non-rigid or rigid"), ({"frames": "chirality"}, "which chirality frames do not allow"),
    ({"crash": 2}, r"\[1, n - 2\]"), ({"max_states": 0}, ">= 1"), ({"depth": 0}, ">= 1"),
    ({"sigma": "abc"}, "--sigma must be a number"), ({"sigma": "0"}, "--sigma must be > 0"),
    ({"movement": "rigid", "cuts": "sigma"}, "a rigid move never ends at the σ floor"),
    ({"n": 2, "box": 2}, "two robots have one start"),
    ({"box": 9}, r"\[1, 6\]"), ({"reads": "safe", "async_model": "full"}, "of lights"), ({"max_memory": -1}, "megabytes > 0"),
])
def test_bad_options_are_refused(kw, msg):
    args = {"n": 3, **kw}
    with pytest.raises(GatherlabError, match=msg):
        Exhaustive("dieudonne-petit", args.pop("n"), **args)


def test_a_key_is_a_function_of_the_state_s_value():
    """The digest of a key is of its value: a state sent to a worker (pickled) and back
    has the same key (a pickle's back-references made equal keys hash apart)."""
    import pickle

    e = Exhaustive("viglietta-2", 2, async_model="full", movement="rigid")
    e.run()
    m = e.model
    for i in range(0, len(e.parent), 7):
        _, st, cr, kc = e.concrete(i)
        assert m.key(pickle.loads(pickle.dumps(st)), cr, kc) == m.key(st, cr, kc) == e._key_of(i)


def test_one_point_states_keep_their_lights_and_phases():
    from gatherlab.engine.asynchrony import AsyncState
    from gatherlab.model.configuration import Configuration

    e = Exhaustive("viglietta-3", 2, movement="rigid")
    here = Configuration(((Fraction(0), Fraction(0)), (Fraction(0), Fraction(0))))
    keys = {e.model.key(AsyncState.start(here, colours), frozenset())
            for colours in [("red", "red"), ("red", "white"), ("white", "white")]}
    assert len(keys) == 3


def test_a_loop_of_events_that_all_lead_to_one_state_is_certified():
    """Robots that never move: every instant leads back to the same state, by as many
    events as robots (one edge of the graph). The loop must take each robot's event
    in turn to be fair; every component is counted, fair or not."""
    rep = Exhaustive(stay, 3, instants="ssync", movement="rigid", box=1).run()
    v = rep["volume"]
    assert v["closed"] and v["components"] == v["fair_components"] == v["examined"] >= 1, rep["words"]
    assert rep["found"]["non-gathering"]["verdict"].startswith("valid"), rep["words"]


def stay(view, kernel):
    """Never moves (a plugin the certifier finds again by its module and name)."""
    return (0, 0)


stay.requires = "none"  # type: ignore[attr-defined]
stay.frame_invariant = True  # type: ignore[attr-defined]


def _replay_bounds(e, i, k=None, k_fair=None):
    """Replays state i's path through the engine's own bounds (KBound): False at
    the first Look they refuse (the robots of a joint Look one after the other, as
    the certifier counts them)."""
    from gatherlab.engine.asynchrony import KBound

    kb = KBound(e.n, k, k_fair)
    st, cr, _ = e._start(e.root[i])
    for ev in e.path(i):
        seq = st
        for r in ev.get("looks", [ev["look"]] if "look" in ev else []):
            if not kb.may_look(seq, r):
                return False
            kb.looked(seq, r)
            frame = ev["frames"][str(r)] if "looks" in ev else ev["frame"]
            seq = e._apply(seq, cr, {"look": r, "frame": frame})[0]  # r under way for the next one
        st, cr = e._apply(st, cr, ev)
    return True


@pytest.mark.parametrize("bound", [{"k": 1}, {"k": 2}, {"k_fair": 1}])
def test_k_bounded_searches_keep_the_engine_s_bounds_and_lose_only_what_they_refuse(bound):
    """Every state of a k-ASYNC (k-fair) search is reached by events the engine's
    KBound allows; the bounded search reaches no configuration the unbounded one
    does not; and the bound refuses something (a Look the unbounded search takes)."""
    free = Exhaustive("viglietta-2", 2, async_model="full", movement="rigid")
    free.run()
    e = Exhaustive("viglietta-2", 2, async_model="full", movement="rigid", **bound)
    rep = e.run()
    assert rep["volume"]["k"] == bound.get("k") and rep["volume"]["k_fair"] == bound.get("k_fair")
    assert all(_replay_bounds(e, i, **bound) for i in range(len(e.parent)))
    m, mf = e.model, free.model

    def plain(search, i):
        _, st, cr, _ = search.concrete(i)
        return mf.key(st, cr)

    assert {plain(e, i) for i in range(len(e.parent))} <= {plain(free, i) for i in range(len(free.parent))}
    refused = 0
    for i in range(len(e.parent)):
        _, st, cr, kc = e.concrete(i)
        allowed = {x[3] for x in m.successors(st, cr, kc=kc)}
        refused += len(mf.successors(st, cr)) > len(allowed)
    assert refused > 0
    cert = rep["found"].get("non-gathering")
    assert cert is not None and {key: cert["model"].get(key) for key in bound} == bound
