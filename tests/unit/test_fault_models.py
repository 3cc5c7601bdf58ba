"""A fault model is one module: registered from this file, it runs in run (the
event loop), the ASYNC hunt and the certifier, which hold every crash to it."""
import copy
import json

import pytest

import gatherlab
from gatherlab import GatherlabError
from gatherlab.claims.certify import certify_file
from gatherlab.cli import main
from gatherlab.experiments.run import build
from gatherlab.experiments.runspec import RunSpec
from gatherlab.policies.faults import FAULT_MODELS, Crash, Crashes, fault_model, get_fault_model

NAME = "test-one-point"


@pytest.fixture(scope="module")
def one_point():
    """Stand-Up's fault model, written here: the crashed robots are all at one
    point (a robot may crash only where the first crashed robot stands)."""
    if NAME not in FAULT_MODELS:
        @fault_model(NAME)
        class OnePoint(Crash):
            summary = "the crashed robots all at one point (a test fault model)"

            def allows(self, robot, positions, crashed):
                if crashed and positions[robot] != positions[min(crashed)]:
                    return f"the crashed robots are at {positions[min(crashed)]}"
                return None
    yield NAME
    FAULT_MODELS.pop(NAME, None)  # (the flags' help lists the models registered when the CLI was built)


def test_a_planned_crash_waits_until_the_fault_model_allows_it(one_point):
    # robots 0 and 1 share a point, robot 2 does not: 0 and 1 crash at once, 2's crash waits
    config = [("0", "0"), ("0", "0"), ("4", "0"), ("0", "3"), ("2", "5")]
    sim = build(RunSpec(config=config, timing="async", arithmetic="exact", seed=1, crash="0@0,1@0",
                        fault_model=one_point))
    sim.run()
    assert sim.crashed == {0, 1}
    sim = build(RunSpec(config=config, timing="async", arithmetic="exact", seed=1, crash="0@0,2@0",
                        fault_model=one_point, max_instants=60))
    r = sim.run()
    assert sim.crashed == {0, 2} and r.final[2] == r.final[0] == ["0", "0"]  # robot 2 crashed once it stood there
    assert r.parameters["fault_model"] == one_point and r.parameters["crash"] == [[0, 0], [2, 0]]
    # the default model lets both crash where they are
    sim = build(RunSpec(config=config, timing="async", arithmetic="exact", seed=1, crash="0@0,2@0"))
    r = sim.run()
    assert sim.crashed == {0, 2} and r.final[2] == ["4", "0"]


def test_the_plan_is_played_as_the_model_allows():
    plan = Crashes(get_fault_model("crash"), {3: [1], 0: [2]})
    assert plan.pairs() == [[2, 0], [1, 3]] and plan.pending()
    assert plan.due(0, [(0, 0)] * 3, set()) == [2] and plan.due(2, [(0, 0)] * 3, {2}) == []
    assert plan.due(5, [(0, 0)] * 3, {2}) == [1] and not plan.pending()
    with pytest.raises(GatherlabError, match="unknown fault model 'nosuch'"):
        get_fault_model("nosuch")
    with pytest.raises(GatherlabError, match="fault_model applies to crash faults"):
        RunSpec(n=5, timing="async", fault_model="crash")
    with pytest.raises(GatherlabError, match="the contract needs a summary"):
        fault_model("test-broken")(type("Broken", (), {"summary": "no methods"}))


def test_the_hunt_draws_crashes_of_the_model_and_the_certifier_holds_them_to_it(one_point, tmp_path, capsys):
    out = tmp_path / "h"
    with pytest.raises(SystemExit) as e:
        main(["hunt", "--algorithm", "gather-r2", "--n", "4", "--timing", "async", "--crash", "2", "--fault-model",
              one_point, "--episodes", "100", "--seed", "1", "--out", str(out)])
    said = capsys.readouterr().out
    assert e.value.code == 0 and f"of fault model {one_point}" in said, said
    path = out / "async-non-gathering-n4.json"
    cert = json.loads(path.read_text())
    assert cert["model"]["fault_model"] == one_point and cert["model"]["crash"] == 2
    ok, words = certify_file(path)
    assert ok, words
    # two robots at different points cannot both crash in this model; in the default model they can
    start = [tuple(p) for p in cert["initial"]]
    a, b = next((i, j) for i in range(4) for j in range(4) if i != j and start[i] != start[j])
    bad = copy.deepcopy(cert)
    bad["events"] = [{"crash": a}, {"crash": b}] + bad["events"]
    bad["loop_start"] += 2
    (tmp_path / "bad.json").write_text(json.dumps(bad))
    ok, words = certify_file(tmp_path / "bad.json")
    assert not ok and f"event 1: robot {b} may not crash here in fault model {one_point}" in words, words
    del bad["model"]["fault_model"]
    (tmp_path / "default.json").write_text(json.dumps(bad))
    ok, words = certify_file(tmp_path / "default.json")
    assert "may not crash here" not in words, words
    # a fault model without crash faults is invalid; one this gatherlab does not know is exit 2 (as a model is)
    other = copy.deepcopy(cert)
    other["model"].pop("crash")
    (tmp_path / "other.json").write_text(json.dumps(other))
    ok, words = certify_file(tmp_path / "other.json")
    assert not ok and "model.fault_model without crash faults" in words, words
    other = copy.deepcopy(cert)
    other["model"]["fault_model"] = "nosuch"
    (tmp_path / "other.json").write_text(json.dumps(other))
    with pytest.raises(GatherlabError, match="unknown fault model 'nosuch'"):
        certify_file(tmp_path / "other.json")
    # the flag without crash faults is one line
    with pytest.raises(SystemExit) as e:
        main(["hunt", "--n", "4", "--timing", "async", "--fault-model", one_point, "--out", str(tmp_path / "x")])
    err = capsys.readouterr().err
    assert e.value.code == 2 and "--fault-model applies to crash faults" in err


def test_run_shows_the_fault_model(one_point, capsys):
    with pytest.raises(SystemExit) as e:
        main(["run", "--n", "5", "--timing", "async", "--crash", "1@0", "--fault-model", one_point, "--arithmetic",
              "exact", "--seed", "1"])
    out = capsys.readouterr().out
    assert e.value.code == 0 and f"(fault model {one_point}: each when it allows it)" in out, out
    assert gatherlab.simulate(n=5, timing="async", crash="1@0", fault_model=one_point, arithmetic="exact",
                              seed=1).parameters["fault_model"] == one_point


def test_gatherlab_schedulers_lists_the_timing_and_fault_models(one_point, capsys):
    with pytest.raises(SystemExit) as e:
        main(["schedulers"])
    out = capsys.readouterr().out
    assert e.value.code == 0
    for name in ("lc-atomic", "cm-atomic", "move-atomic"):
        assert any(line.startswith(name) and "ASYNC:" in line for line in out.splitlines()), name
    assert any(line.startswith(one_point) and "faults: the crashed robots all at one point" in line
               for line in out.splitlines())
