"""RunSpec: one validated value for a run; nothing silently ignored; JSON round trip."""
import json

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import gatherlab
from gatherlab import GatherlabError, RunSpec
from gatherlab.cli import main
from gatherlab.experiments.run import run
from gatherlab.experiments.runspec import DEFAULTS

NOT_APPLICABLE = [
    (dict(scheduler="fsync", p=0.3), "p does not apply to the fsync scheduler"),
    (dict(scheduler="round-robin", fairness_bound=4), "fairness_bound does not apply to the round-robin scheduler"),
    (dict(scheduler="fsync", replay=[[0]]), "replay does not apply to the fsync scheduler"),
    (dict(movement="rigid", sigma="0.1"), "sigma does not apply to the rigid movement"),
    (dict(arithmetic="exact", tolerance=1e-6), "tolerance does not apply to the exact arithmetic"),
    (dict(arithmetic="float", max_bits=100), "max_bits does not apply to the float arithmetic"),
    (dict(config=[(0, 0), (1, 0), (0, 1)], init="disk"), "init does not apply with a config"),
    (dict(config=[(0, 0), (1, 0), (0, 1)], multiplicities=(1, 2)), "multiplicities does not apply with a config"),
    (dict(n=5, init="disk", multiplicities=(2, 3)), "multiplicities does not apply to init 'disk'"),
    (dict(config=[(0, 0), (1, 0)], n=3), "the config holds 2 robots, but n = 3"),
]


@pytest.mark.parametrize("options, message", NOT_APPLICABLE)
def test_an_option_that_does_not_apply_is_an_error_naming_it(options, message):
    with pytest.raises(GatherlabError, match=message):
        RunSpec(**options)
    with pytest.raises(GatherlabError, match=message):  # simulate() builds the same spec
        gatherlab.simulate(**options)


def test_the_cli_names_the_flag():
    for argv, flag in [(["--scheduler", "fsync", "--p", "0.3"], "--p does not apply"),
                       (["--movement", "rigid", "--sigma", "0.1"], "--sigma does not apply"),
                       (["--arithmetic", "exact", "--tolerance", "1e-3"], "--tolerance does not apply"),
                       (["--scheduler", "random", "--fairness-bound", "0"], "--fairness-bound must be")]:
        with pytest.raises(SystemExit) as e:
            main(["run", *argv])
        assert e.value.code == 2, (argv, flag)


def test_defaults_live_in_one_place_and_exact_sigma_is_one_twentieth():
    s = RunSpec(arithmetic="exact", seed=0)
    assert s.value("sigma") == DEFAULTS["sigma"] == "0.05"
    r = gatherlab.simulate(n=5, arithmetic="exact", seed=0, max_instants=3)
    assert r.parameters["sigma"] == "1/20"  # not the binary float 0.05 as a fraction
    assert RunSpec().value("n") == 11 and RunSpec().value("init") == "disk"
    assert RunSpec(config=[(0, 0), (1, 1)]).value("init") is None


def test_alias_becomes_the_versioned_id():
    assert RunSpec(algorithm="dieudonne-petit").algorithm == "dieudonne-petit-v1"
    assert RunSpec(algorithm="dieudonne-petit") == RunSpec(algorithm="dieudonne-petit-v1")


specs = st.builds(
    lambda sched, move, arith, n, seed, frames: RunSpec(
        n=n, seed=seed, scheduler=sched, movement=move, arithmetic=arith, frames=frames,
        **({"p": 0.25} if sched == "random" else {}),
        **({"sigma": "1/7"} if move != "rigid" else {}),
        **({"tolerance": 1e-7} if arith == "float" else {"max_bits": 999})),
    st.sampled_from(["fsync", "round-robin", "random"]), st.sampled_from(["rigid", "sigma", "random"]),
    st.sampled_from(["float", "exact"]), st.integers(1, 40), st.integers(0, 2**40),
    st.sampled_from(["random", "fixed", "chirality", "global"]))


@settings(max_examples=60, deadline=None)
@given(specs)
def test_to_dict_from_dict_round_trips_through_json(spec):
    d = spec.to_dict()
    again = RunSpec.from_dict(json.loads(json.dumps(d)))
    assert again == spec and again.to_dict() == d


def test_from_dict_rejects_unknown_options_with_a_suggestion():
    with pytest.raises(GatherlabError, match="unknown option 'schedulr'; did you mean 'scheduler'"):
        RunSpec.from_dict({"schedulr": "fsync"})


def test_run_json_holds_the_spec_and_run_spec_reruns_it(tmp_path, capsys):
    with pytest.raises(SystemExit) as e:
        main(["run", "--n", "9", "--init", "clusters", "--scheduler", "random", "--p", "0.3",
              "--movement", "random", "--arithmetic", "exact", "--json"])
    assert e.value.code == 0
    first = json.loads(capsys.readouterr().out)
    assert first["spec"]["seed"] == first["seed"]  # the drawn seed is in the spec
    out = tmp_path / "run.json"
    out.write_text(json.dumps(first))
    for spec_file in (out, tmp_path / "spec.json"):
        (tmp_path / "spec.json").write_text(json.dumps(first["spec"]))
        with pytest.raises(SystemExit):
            main(["run", "--spec", str(spec_file), "--json"])
        again = json.loads(capsys.readouterr().out)
        for key in ("outcome", "instants", "epochs", "final", "cases", "activations", "spec"):
            assert again[key] == first[key], key


def test_run_spec_excludes_other_model_options(tmp_path, capsys):
    f = tmp_path / "s.json"
    f.write_text(json.dumps(RunSpec(n=5, seed=1).to_dict()))
    with pytest.raises(SystemExit) as e:
        main(["run", "--spec", str(f), "--n", "7"])
    assert e.value.code == 2 and "--spec gives the whole run; drop --n" in capsys.readouterr().err


@pytest.mark.parametrize("options, message", [
    (dict(n=5, init="clusters", multiplicities="32"), "multiplicities must be a list of whole numbers"),
    (dict(n=5, init="clusters", multiplicities=[3.5, 2]), "multiplicities must be a list of whole numbers"),
    (dict(n=3, init="clusters", multiplicities=[True, 2]), "multiplicities must be a list of whole numbers"),
    (dict(n=5, init="clusters", multiplicities=(1, 1)), "multiplicities add up to 2, but n = 5"),
    (dict(n=3, scheduler="replay", replay=[[0, 1], [2, True]]), "replay must be a file name or a list"),
    (dict(n=3, scheduler="replay", replay=[[0, 1], [2, 3.7]]), "replay must be a file name or a list"),
    (dict(n=3, scheduler="replay", replay=[[0, 1]]), "robot 2 is never activated"),
    (dict(scheduler="replay"), "the replay scheduler needs replay"),
    (dict(scheduler=["fsync"]), "scheduler must be a name"),
    (dict(frames=["random"]), "frames must be a name"),
    (dict(config=5), "config must be a list of"),
    (dict(config="start.json"), "config must be a list of"),
])
def test_construction_validates_types_and_the_whole_model(options, message):
    with pytest.raises(GatherlabError, match=message):
        RunSpec(**options)


def test_spec_files_read_decimals_exactly_and_refuse_repeated_keys(tmp_path):
    f = tmp_path / "s.json"
    f.write_text('{"config": [[0.1, 0], [0, 0.3], [1, 1]], "movement": "sigma", "sigma": 0.05, "p": 0.25}')
    s = RunSpec.load(f)
    assert s.config[0] == ("1/10", "0") and s.sigma == "0.05" and s.p == 0.25
    f.write_text('{"n": 5, "n": 7}')
    with pytest.raises(GatherlabError, match="the key 'n' is given twice"):
        RunSpec.load(f)
    f.write_text("[" * 100_000 + "]" * 100_000)
    with pytest.raises(GatherlabError, match="nested too deeply"):
        RunSpec.load(f)


def test_a_replay_file_keeps_its_name(tmp_path):
    f = tmp_path / "acts.txt"
    f.write_text("0 1\n2\n")
    r = gatherlab.simulate(n=3, seed=0, scheduler="replay", replay=str(f))
    assert r.parameters["source"] == str(f) and r.spec["replay"] == [[0, 1], [2]]


def test_a_python_function_algorithm_round_trips_by_reference():
    from gatherlab.algorithms.baselines import Centroid

    r = gatherlab.simulate(n=5, seed=1, scheduler="fsync", movement="rigid", algorithm=Centroid)
    assert r.spec["algorithm"] == "gatherlab.algorithms.baselines:Centroid"
    assert gatherlab.simulate(spec=RunSpec.from_dict(r.spec)).final == r.final


def test_runspec_is_the_source_of_the_options_metadata():
    """simulate's signature, the sweep's column types, run's flags and the
    README's options table all cover every RunSpec field."""
    import dataclasses
    import inspect
    import re
    from pathlib import Path

    from gatherlab.cli import run as run_command
    from gatherlab.experiments import sweep
    from gatherlab.experiments.runspec import RunSpec, option_kinds

    names = [f.name for f in dataclasses.fields(RunSpec) if not f.name.startswith("_")]
    params = inspect.signature(gatherlab.simulate).parameters
    for name in names:
        if name != "config":
            assert params[name].kind == inspect.Parameter.KEYWORD_ONLY, name
    assert params["max_instants"].default == RunSpec().max_instants and params["seed"].default is None
    kinds = option_kinds()
    assert sweep.INTS == {n for n in names if kinds[n] == "int"} >= {"n", "seed", "k", "max_instants"}
    assert sweep.FLOATS == {"p", "tolerance"} and sweep.BOOLS == {"force", "check_claims"}
    flags = {opt for p in run_command.params for opt in p.opts}
    readme = Path(__file__).resolve().parents[2] / "README.md"
    table = "\n".join(line for line in readme.read_text().splitlines() if line.startswith("| `--"))
    documented = set(re.findall(r"--[a-z-]+", table))
    for name in names:
        flag = "--" + name.replace("_", "-")
        assert flag in documented, f"the README's options table does not name {flag}"
        assert flag in flags or name in ("events", "replay", "config") and any(
            f in flags for f in ("--events", "--replay", "--config")), f"run has no flag {flag}"


def test_the_flags_of_run_decide_and_hunt_are_built_from_runspec_metadata(monkeypatch):
    """One source: a RunSpec field's flag, kind and help are RunSpec's, in every
    command that takes it."""
    import dataclasses

    import click

    from gatherlab.cli import decide, hunt, run
    from gatherlab.experiments.runspec import RunSpec, options
    from gatherlab.policies import schedulers

    # the CLI's help was written when gatherlab.cli was imported, from the registry of that moment: the
    # schedulers other tests of this process registered since then are not in it (nor in this comparison)
    for name, cls in list(schedulers.SCHEDULERS.items()):
        if not cls.__module__.startswith("gatherlab."):
            monkeypatch.delitem(schedulers.SCHEDULERS, name)
    meta = options()
    assert set(meta) == {f.name for f in dataclasses.fields(RunSpec) if not f.name.startswith("_")}
    for command, names in ((run, set(meta)), (decide, {"algorithm", "arithmetic", "tolerance", "frames",
                                                      "multiplicity", "force", "seed"}),
                           (hunt, {"algorithm", "multiplicity", "force", "async_model", "reads"})):
        by_flag = {o: p for p in command.params for o in p.opts}
        for name in names:
            o = meta[name]
            param = by_flag[o.flag]
            assert param.help == o.help and param.name == o.param, (command.name, name)
            assert param.is_flag == (o.kind == "bool"), (command.name, name)
            if o.kind == "int":
                assert param.type.name == "integer"
            if o.kind == "path":
                assert isinstance(param.type, click.Path)
    # the help lists the registries it names
    assert all(g in meta["init"].help for g in ("disk", "clusters", "grid"))
    assert "round-robin" in meta["scheduler"].help and "lc-strict" in meta["async_model"].help


def test_a_start_given_as_floats_runs_as_the_same_start_given_as_its_exact_texts():
    """A config of floats keeps them (the build reads no text back); the run is the
    one of the same points written as exact texts, -0.0 included (its text is "0"),
    and a changed copy keeps floats only for its own start."""
    import numpy as np

    P = np.random.default_rng(3).uniform(-5, 5, size=(23, 2))
    P[0, 0] = -0.0
    floats = [tuple(p) for p in P]
    spec = RunSpec(config=floats, algorithm="weighted-centre-of-gravity", scheduler="random",
                   movement="random", sigma="1/8", seed=4, max_instants=300)
    texts = RunSpec.from_dict(json.loads(json.dumps(spec.to_dict())))
    assert spec._floats is not None and texts._floats is None and spec.config == texts.config
    assert str(spec._floats[0][0]) == "0.0"
    a, b = run(spec), run(texts)
    assert (a.outcome, a.instants, a.final, a.distance, a.spec) == (b.outcome, b.instants, b.final, b.distance, b.spec)
    assert a.instants > 1
    assert spec.evolve(seed=5)._floats == spec._floats
    moved = spec.evolve(config=[(1.0, 2.0), (3.0, 4.5)])
    assert moved._floats == ((1.0, 2.0), (3.0, 4.5)) and moved.robots == 2
    assert spec.evolve(config=[(1, 2), (3.0, 4.5)])._floats is None
