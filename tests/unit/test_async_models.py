"""The ASYNC timing models of the literature (spin-light's names): LC-atomic,
LC-strict, full ASYNC with a Compute that ends after its Look, CM-atomic and
Move-atomic, and the atomic, regular and safe reads of a light being changed."""
import copy
import json
from fractions import Fraction as F

import pytest

import gatherlab
from gatherlab import GatherlabError
from gatherlab.algorithms import get_algorithm
from gatherlab.claims.certify import Invalid
from gatherlab.claims.certify_async import check_async
from gatherlab.engine.asynchrony import (ASYNC_MODELS, AsyncState, Timing, compute, look, move,
                                         read_options)
from gatherlab.geometry.frames import identity_frame
from gatherlab.geometry.kernel import ExactKernel
from gatherlab.model.configuration import Configuration
from gatherlab.search.async_hunt import AsyncHunt

K = ExactKernel()
V2 = get_algorithm("viglietta-2")


def frame(p):
    return identity_frame(p, K)


def start(colours=("white", "white")):
    return AsyncState.start(Configuration(((F(0), F(0)), (F(1), F(0)))), colours)


def test_a_split_look_leaves_the_light_until_the_compute_ends():
    st = look(start(), 0, frame((F(0), F(0))), V2, K, "none", split=True)
    assert st.robots[0].computing and st.colours == ("white", "white")  # white-white: to the midpoint, black
    # robot 1 looks while robot 0 computes: it reads the old light, white, and also heads to the midpoint
    st = look(st, 1, frame((F(1), F(0))), V2, K, "none", split=True)
    assert st.robots[1].decision.action == "to-midpoint"
    with pytest.raises(GatherlabError, match="its Compute has not ended"):
        move(st, 0, F(1), True, F(1), K)
    st = compute(st, 0)
    assert st.colours == ("black", "white") and st.robots[0].moving and not st.robots[0].computing
    with pytest.raises(GatherlabError, match="its Compute has ended"):
        compute(st, 0)
    with pytest.raises(GatherlabError, match="it has not looked"):
        compute(start(), 1)
    # LC-atomic: the light is shown at the Look, so the second robot reads black and goes to the other
    st = look(start(), 0, frame((F(0), F(0))), V2, K, "none")
    assert st.colours == ("black", "white")
    assert look(st, 1, frame((F(1), F(0))), V2, K, "none").robots[1].decision.action == "to-other"


def test_what_a_look_may_read_of_a_light_being_changed():
    st = look(start(), 0, frame((F(0), F(0))), V2, K, "none", split=True)  # 0 computes, to show black
    assert read_options(st, 0, V2.colours, "atomic") == ("white",)
    assert read_options(st, 0, V2.colours, "regular") == ("white", "black")
    assert set(read_options(st, 0, V2.colours, "safe")) == {"white", "black"}
    assert read_options(st, 1, V2.colours, "safe") == ("white",)  # robot 1 is idle: its light as shown
    st = look(st, 1, frame((F(1), F(0))), V2, K, "none", split=True, reads={0: "black"})
    assert st.robots[1].decision.action == "to-other"  # it read the new light


def test_the_models_are_named_and_checked():
    assert set(ASYNC_MODELS) == {"lc-atomic", "lc-strict", "full", "cm-atomic", "move-atomic"}
    with pytest.raises(GatherlabError, match="did you mean 'cm-atomic'"):
        Timing("cm-atomc")
    with pytest.raises(GatherlabError, match="in lc-atomic a light changes at the Look"):
        Timing("lc-atomic", "regular")
    with pytest.raises(GatherlabError, match="reads regular are of lights"):
        gatherlab.simulate(n=3, timing="async", async_model="full", reads="regular", seed=1)
    with pytest.raises(GatherlabError, match="async_model does not apply to timing ssync"):
        gatherlab.simulate(n=3, async_model="full", seed=1)


def hunt(alg, model, episodes, movement="rigid", reads="atomic", seed=1):
    return AsyncHunt(alg, [2], episodes=episodes, seed=seed, movement=movement, async_model=model,
                     reads=reads).run()


def test_viglietta_2_has_a_fair_rigid_loop_once_compute_is_split():
    """Viglietta (ALGOSENSORS 2013): two colours do not gather two robots in rigid
    ASYNC from an arbitrary start. The lc-atomic model cannot express his
    adversary; with the Compute's end split from the Look the hunt finds a loop."""
    for model, episodes in (("cm-atomic", 500), ("full", 3000)):
        rep = hunt("viglietta-2", model, episodes)
        cert = rep["found"]["non-gathering-n2"]
        assert cert["model"]["async_model"] == model
        assert any("compute" in ev for ev in cert["events"])
        assert check_async(cert).startswith(f"valid: a fair ASYNC loop ({model})")
        # the loop is not an execution of the lc-atomic model: its compute events are refused there
        lc = copy.deepcopy(cert)
        del lc["model"]["async_model"]
        with pytest.raises(Invalid, match="a Compute ends at its Look in lc-atomic"):
            check_async(lc)


def test_viglietta_3_survives_the_same_searches():
    """Three colours gather two robots in non-rigid ASYNC (Viglietta 2013), with
    atomic reads: spin-light's model checking finds no counterexample in these
    models (docs/spinlight.md; with regular or safe reads it does)."""
    for model, reads, episodes in (("cm-atomic", "atomic", 500), ("full", "atomic", 1500),
                                   ("move-atomic", "atomic", 500)):
        rep = hunt("viglietta-3", model, episodes, movement="non-rigid", reads=reads)
        assert rep["found"] == {}, (model, reads)
        assert f"({model}" in rep["words"][0]


@pytest.fixture(scope="module")
def loop():
    return hunt("viglietta-2", "cm-atomic", 500)["found"]["non-gathering-n2"]


def tampered(cert, change):
    c = copy.deepcopy(cert)
    change(c)
    return c


def first(cert, key):
    return next(i for i, ev in enumerate(cert["events"]) if key in ev)


@pytest.mark.parametrize("change, message", [
    (lambda c: c["model"].update(reads="regular", async_model="lc-atomic"), "a light changes at the Look"),
    (lambda c: c["model"].update(async_model="lc-strict"), "a Compute ends at its Look in lc-strict"),
    (lambda c: c["events"].insert(first(c, "compute") + 1, {"look": 1 - c["events"][first(c, "compute")]["compute"],
                                                             "frame": {"cos": "1", "sin": "0"}}),
     "in cm-atomic the end of robot .* Compute and its whole Move are one step"),
    (lambda c: c["events"].pop(first(c, "compute")), "moves before its Compute ended|in cm-atomic"),
    (lambda c: c["events"][first(c, "look")].update(reads={"1": "black"}), "with atomic reads"),
    (lambda c: c.update(loop_start=first(c, "compute") + 1), "inside cm-atomic's one step"),
])
def test_the_certifier_refuses_what_the_model_does_not_allow(loop, change, message):
    with pytest.raises(Invalid, match=message):
        check_async(tampered(loop, change))


def test_a_cm_atomic_execution_is_one_of_the_weaker_models(loop):
    """cm-atomic's executions are move-atomic's and full ASYNC's too (each joins
    steps the others keep apart), and the same loop certifies there."""
    for model in ("move-atomic", "full"):
        assert check_async(tampered(loop, lambda c: c["model"].update(async_model=model))).startswith(
            f"valid: a fair ASYNC loop ({model})")


def test_a_rigid_loop_is_a_non_rigid_one(loop):
    """Every move of a rigid loop reaches its destination, which a non-rigid move
    may do too: the loop certifies with non-rigid movement (docs/spinlight.md)."""
    assert loop["model"]["movement"] == "rigid"
    assert check_async(tampered(loop, lambda c: c["model"].update(movement="non-rigid"))).startswith("valid")


def test_reads_are_checked_against_the_model(loop):
    """A regular read is the old or the new colour of a robot that is computing."""
    c = tampered(loop, lambda c: c["model"].update(async_model="full", reads="regular"))
    c["kind"], c["claim"] = "safety", "closure"
    for key in ("loop_start", "permutation", "similarity", "scale_squared"):
        c.pop(key)
    c["events"] = [{"look": 0, "frame": {"cos": "1", "sin": "0"}},
                   {"look": 1, "frame": {"cos": "1", "sin": "0"}, "reads": {"0": "red"}}]
    c["instant"] = 1
    with pytest.raises(Invalid, match="reads as one of black, white, not 'red'"):
        check_async(c)
    c["events"][1]["reads"] = {"0": "black"}
    c["events"].insert(1, {"compute": 0})
    c["instant"] = 2
    with pytest.raises(Invalid, match="robot 0 is not computing"):
        check_async(c)


def test_run_replays_a_certificate_in_its_model(tmp_path, loop):
    path = tmp_path / "loop.json"
    path.write_text(json.dumps(loop))
    config = [tuple(p) for p in loop["initial"]]
    common = dict(config=config, algorithm="viglietta-2", timing="async", scheduler="replay", events=str(path),
                  movement="rigid", arithmetic="exact")
    with pytest.raises(GatherlabError, match="give --async-model cm-atomic"):
        gatherlab.simulate(**common)
    r = gatherlab.simulate(**common, async_model="cm-atomic")
    assert r.outcome == "not gathered within budget" and r.instants == len(loop["events"])
    assert r.spec["async_model"] == "cm-atomic"
    # the run reproduces itself from its spec
    again = gatherlab.simulate(spec=gatherlab.RunSpec.from_dict(r.spec))
    assert again.final == r.final and again.colours == r.colours


@pytest.mark.parametrize("model", ["lc-strict", "full", "cm-atomic", "move-atomic"])
def test_random_runs_in_every_model_keep_its_rules(model):
    """Random ASYNC runs of each model: the events played are those the model
    allows (the replay checks each), and Viglietta's three colours gather."""
    for seed in range(5):
        r = gatherlab.simulate(n=2, algorithm="viglietta-3", timing="async", async_model=model, seed=seed,
                               arithmetic="exact", colours="random")
        assert r.outcome == "gathered", (model, seed, r.outcome)


def test_without_lights_a_split_compute_changes_no_outcome():
    """For robots without lights the end of Compute shows nothing: a run's events
    with a compute after each Look give the same execution in the full model."""
    r = gatherlab.simulate(n=5, algorithm="dieudonne-petit", timing="async", arithmetic="exact", seed=4,
                           init="grid")
    from gatherlab.experiments.run import build
    sim = build(gatherlab.RunSpec.from_dict(r.spec))
    sim.run()
    events = []
    for ev in sim.played:
        events.append(list(ev))
        if ev[0] == "look":
            events.append(["compute", ev[1]])
    base = dict(config=[tuple(p) for p in r.parameters["initial"]], algorithm="dieudonne-petit", timing="async",
                scheduler="replay", arithmetic="exact", seed=4)
    lc = gatherlab.simulate(**base, events=[list(ev) for ev in sim.played])
    full = gatherlab.simulate(**base, events=events, async_model="full")
    assert (full.outcome, full.final, full.point) == (lc.outcome, lc.final, lc.point) == (r.outcome, r.final, r.point)


def test_split_model_certificates_unroll_into_traces(loop):
    """A certificate's loop, with its compute events and reads, unrolls into a
    trace (animate, the player): pass after pass, each the image of the last."""
    from gatherlab.viz.trace import async_certificate_trace
    safe = hunt("viglietta-3", "full", 300, reads="safe")["found"]["non-gathering-n2"]
    assert any("reads" in ev for ev in safe["events"])
    for cert in (loop, safe):
        lines = async_certificate_trace(cert, passes=2)
        body = len(cert["events"]) - cert["loop_start"]
        assert len(lines) == len(cert["events"]) + 2 * body + 1
        assert {"compute"} <= {line["event"] for line in lines[:-1]}


@pytest.mark.parametrize("model, events, message", [
    ("move-atomic", [["look", 0], ["compute", 0], ["move", 0, "1/2", False]], "in move-atomic a Move is one event"),
    ("cm-atomic", [["look", 0], ["compute", 0], ["move", 0, "1/2", False]], "in cm-atomic a Move is one event"),
    ("cm-atomic", [["look", 0], ["compute", 0], ["look", 1]], "robot 1 cannot Look: in cm-atomic the end of robot "
                                                              "0's Compute and its whole Move are one step"),
    ("lc-strict", [["look", 0], ["compute", 0]], "a Compute ends at its Look in lc-strict"),
])
def test_the_replay_scheduler_plays_only_what_the_model_allows(model, events, message):
    with pytest.raises(GatherlabError, match=message):
        gatherlab.simulate(config=[("3", "0"), ("2", "0")], algorithm="viglietta-2", timing="async",
                           scheduler="replay", events=events, colours="white", movement="rigid",
                           arithmetic="exact", async_model=model)
    # move-atomic lets another robot look between the end of a Compute and the move
    r = gatherlab.simulate(config=[("3", "0"), ("2", "0")], algorithm="viglietta-2", timing="async",
                           scheduler="replay", events=[["look", 0], ["compute", 0], ["look", 1], ["move", 0, 1, True]],
                           colours="white", movement="rigid", arithmetic="exact", async_model="move-atomic")
    assert r.instants == 4


@pytest.mark.parametrize("change, message", [
    (lambda c: c["events"][first(c, "compute")].update(reads={"0": "white"}), "not a field of a compute event"),
    (lambda c: c["events"][first(c, "look")].update(junk=1), "'junk' is not a field of a look event"),
    (lambda c: c["events"][first(c, "look")].update(reads={"01": "white"}), "reads"),
    (lambda c: c.update(junk=1), "a key the ASYNC certificate format does not have"),
    (lambda c: c["model"].update(async_model=["cm-atomic"]), "model.async_model: .* is not of type 'string'"),
    (lambda c: c["model"].update(reads={"a": 1}), "model.reads must be one of"),
    (lambda c: c.update(scale_squared="1"), "scale_squared is 1, but the similarity's is 1/4"),
    (lambda c: c.update(claim="closure"), "a non-gathering certificate's claim is non-gathering"),
    (lambda c: c["similarity"].update(reflect="no"), "similarity.reflect"),
])
def test_the_schema_refuses_what_the_format_does_not_have(loop, change, message):
    with pytest.raises(Invalid, match=message):
        check_async(tampered(loop, change))


def test_a_model_this_gatherlab_does_not_know_is_refused_as_a_malformed_file_is(loop):
    """(exit 2, as the schema refused it when the models were a fixed list: models are registered now)"""
    with pytest.raises(GatherlabError, match="model.async_model must be one of lc-atomic"):
        check_async(tampered(loop, lambda c: c["model"].update(async_model="cm-atomc")))


def test_reads_need_lights():
    with pytest.raises(GatherlabError, match="--reads regular are of lights"):
        AsyncHunt("dieudonne-petit", [3], episodes=1, async_model="full", reads="regular")


@pytest.mark.filterwarnings("ignore:n = 4 is even")
def test_a_crash_due_inside_a_cm_atomic_step_comes_after_it():
    for kw in (dict(n=4, scheduler="round-robin", crash="0@5", seed=1), dict(n=3, crash="1@6", seed=3)):
        r = gatherlab.simulate(timing="async", async_model="cm-atomic", arithmetic="exact", **kw)
        assert r.outcome in ("gathered", "not gathered within budget"), (kw, r.outcome)


def test_a_replay_with_reads_round_trips():
    events = [{"look": 1}, {"look": 0, "reads": {"1": "white"}}, {"compute": 0}, {"move": 0, "to": "1", "end": True}]
    spec = gatherlab.RunSpec(config=[(0, 0), (1, 0)], algorithm="viglietta-2", colours="black", timing="async",
                             async_model="full", reads="regular", arithmetic="exact", scheduler="replay",
                             events=events)
    again = gatherlab.RunSpec.from_dict(spec.to_dict())
    assert again == spec
    r = gatherlab.simulate(spec=again)
    # robot 0 read robot 1's new light (white): black-white, it stays black; read as shown, it turns white
    assert r.instants == 4 and r.colours == ["black", "black"]
    shown = gatherlab.simulate(spec=spec.evolve(events=[events[0], {"look": 0}, *events[2:]]))
    assert shown.colours == ["white", "black"]


def test_no_look_reads_the_light_of_a_crashed_robot():
    from gatherlab.experiments.run import build
    for seed in range(8):
        sim = build(gatherlab.RunSpec(n=3, algorithm="viglietta-3", colours="random", timing="async",
                                      async_model="full", reads="safe", crash="1@2", seed=seed,
                                      arithmetic="exact", max_instants=200))
        try:
            sim.run()
        except GatherlabError:
            pass  # viglietta-3 is for two robots; what matters is what was read until then
        assert not [ev for e, ev in enumerate(sim.played) if e >= 2 and ev[0] == "look" and len(ev) > 2
                    and 1 in dict(ev[2])], seed


def test_a_timing_model_of_your_own_is_one_call_and_every_command_takes_it(tmp_path, capsys):
    """A model registered from this file (Look and Compute one event, each Move one
    event, no joint Looks): run, its replay's checks, the hunt and the certifier."""
    from gatherlab.policies import timing_model

    name = "test-lc-move-atomic"
    timing_model(name, "Look and Compute one event, each Move one event (a test model)", atomic_moves=True)
    try:
        _run_a_model_of_your_own(name, tmp_path, capsys)
    finally:
        ASYNC_MODELS.pop(name)  # (the flags' help lists the models registered when the CLI was built)
    # a combination the events cannot play is refused in one line
    for switches, message in (({"compute_moves": True}, "needs split and atomic_moves"),
                              ({"split": True, "joint_looks": True}, "joint_looks goes without split")):
        with pytest.raises(GatherlabError, match=message):
            timing_model("test-bad", "a model the events cannot play", **switches)
    assert "test-bad" not in ASYNC_MODELS


def _run_a_model_of_your_own(name, tmp_path, capsys):
    from gatherlab.cli import main
    from gatherlab.claims.certify import certify_file

    assert Timing(name).atomic_moves and not Timing(name).split and not Timing(name).joint_looks
    r = gatherlab.simulate(n=5, timing="async", async_model=name, arithmetic="exact", seed=3)
    assert r.parameters["async_model"] == name and r.outcome == "gathered"
    with pytest.raises(GatherlabError, match=f"in {name} a Move is one event"):
        gatherlab.simulate(config=[("3", "0"), ("2", "0"), ("0", "1")], timing="async", scheduler="replay",
                           events=[["look", 0], ["move", 0, "1/2", False]], arithmetic="exact", async_model=name)
    out = tmp_path / "h"
    with pytest.raises(SystemExit) as e:
        main(["hunt", "--algorithm", "dieudonne-petit", "--n", "4", "--timing", "async", "--async-model", name,
              "--scheduler", "round-robin", "--movement", "rigid", "--episodes", "20", "--seed", "1", "--out",
              str(out)])
    said = capsys.readouterr().out
    assert e.value.code == 0 and f"ASYNC episodes ({name})" in said, said
    cert = json.loads((out / "async-non-gathering-n4.json").read_text())
    assert cert["model"]["async_model"] == name
    ok, words = certify_file(out / "async-non-gathering-n4.json")
    assert ok and f"a fair ASYNC loop ({name})" in words, words
    # the certifier holds the events to the model: a move cut part-way is refused
    cut = copy.deepcopy(cert)
    del cut["model"]["scheduler"]  # (else the scheduler's own events refuse it first)
    i = next(j for j, ev in enumerate(cut["events"]) if "move" in ev)
    cut["events"][i:i + 1] = [{"move": cut["events"][i]["move"], "to": "1/2", "end": False}, cut["events"][i]]
    (tmp_path / "cut.json").write_text(json.dumps(cut))
    ok, words = certify_file(tmp_path / "cut.json")
    assert not ok and f"in {name} a Move is one event" in words, words
