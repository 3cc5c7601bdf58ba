"""An algorithm's own invariants: declared once (``invariants = {name: function}``),
watched by ``run --check-claims`` on both loops, found by the SSYNC and the ASYNC
hunts, and re-checked by both certifiers with the algorithm's own function."""
import json
import textwrap

import pytest

import gatherlab
from gatherlab import GatherlabError
from gatherlab.algorithms.base import Invariant, capabilities, get_algorithm
from gatherlab.cli import main

PLUGIN = textwrap.dedent('''
    from gatherlab.algorithms import Decision


    def spread2(c):
        """the squared diameter of a configuration"""
        return max((p[0] - q[0]) ** 2 + (p[1] - q[1]) ** 2 for p in c.points for q in c.points)


    def no_spread(before, after):
        """the diameter never grows"""
        return spread2(after) <= spread2(before)


    def occupied(c):
        return len(c.points) >= 1


    class Inward:
        """Every robot moves to the centre of gravity of the occupied points: inside the hull."""
        requires = "none"
        frame_invariant = True
        claims = ("closure",)
        invariants = {"no-spread": no_spread, "occupied": occupied}

        def compute(self, view, kernel):
            k = len(view.points)
            x = sum(p[0] for p in view.points) / k
            y = sum(p[1] for p in view.points) / k
            return Decision((x, y), "inward", "go")


    class Outward(Inward):
        """Every robot steps away from the centre of gravity: the diameter grows."""

        def compute(self, view, kernel):
            k = len(view.points)
            x = sum(p[0] for p in view.points) / k
            y = sum(p[1] for p in view.points) / k
            me = view.points[view.me]
            return Decision((2 * me[0] - x, 2 * me[1] - y), "outward", "go")


    class Raises(Inward):
        invariants = {"boom": lambda c: 1 / 0}


    class NotABool(Inward):
        invariants = {"maybe": lambda c: "yes"}


    class BadName(Inward):
        invariants = {"No Spaces": occupied}


    class BadArity(Inward):
        invariants = {"three": lambda a, b, c: True}


    class NotCallable(Inward):
        invariants = {"x": 3}


    class NotADict(Inward):
        invariants = [occupied]
''')


@pytest.fixture
def plugdir(tmp_path, monkeypatch):
    (tmp_path / "inv.py").write_text(PLUGIN)
    monkeypatch.chdir(tmp_path)
    return tmp_path


def cli(args) -> int:
    with pytest.raises(SystemExit) as e:
        main(args)
    return e.value.code


def test_invariants_are_declared_once_with_their_statements(plugdir):
    caps = capabilities(get_algorithm("inv.py:Inward"))
    assert [(i.name, i.claim, i.label, i.arity) for i in caps.invariants] == [
        ("no-spread", "invariant-no-spread", "the diameter never grows", 2),
        ("occupied", "invariant-occupied", "occupied", 1)]
    assert all(isinstance(i, Invariant) for i in caps.invariants)
    assert capabilities(get_algorithm("dieudonne-petit")).invariants == ()


@pytest.mark.parametrize("name, message", [
    ("BadName", "invariant 'No Spaces': a name of lower-case letters"),
    ("BadArity", "invariant three takes 3 argument"),
    ("NotCallable", "invariant x is 3, not a function"),
    ("NotADict", "invariants=.*a dict of name -> function"),
])
def test_a_malformed_declaration_is_one_line(plugdir, capsys, name, message):
    with pytest.raises(GatherlabError, match=message):
        get_algorithm(f"inv.py:{name}")
    assert cli(["run", "--algorithm", f"inv.py:{name}", "--n", "3", "--check-claims"]) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1


@pytest.mark.parametrize("name, message", [("Raises", "invariant boom raised ZeroDivisionError"),
                                           ("NotABool", "invariant maybe returned 'yes': it must return True or")])
def test_an_invariant_that_raises_or_answers_nonsense_is_one_line(plugdir, capsys, name, message):
    assert cli(["run", "--algorithm", f"inv.py:{name}", "--n", "3", "--check-claims", "--seed", "1"]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err


@pytest.mark.parametrize("timing", ["ssync", "async"])
def test_run_check_claims_watches_the_invariants_on_both_loops(plugdir, timing):
    bad = gatherlab.simulate(n=4, seed=1, algorithm="inv.py:Outward", arithmetic="exact", check_claims=True,
                             timing=timing, max_instants=50)
    assert {v["claim"] for v in bad.violations} == {"invariant-no-spread"}
    first = bad.violations[0]
    assert first["label"] == "the diameter never grows" and "does not hold" in first["detail"]
    good = gatherlab.simulate(n=4, seed=1, algorithm="inv.py:Inward", arithmetic="exact", check_claims=True,
                              timing=timing, max_instants=2000)
    if timing == "ssync":  # every robot moves into the hull of the configuration: the diameter never grows
        assert good.violations == []
    else:  # a robot moving on an old snapshot may leave the hull of where the others are now
        assert good.parameters["claims_watched"] == ["closure", "invariant-no-spread", "invariant-occupied"]
        assert {v["claim"] for v in good.violations} == {"invariant-no-spread"}


def test_the_async_hunt_certifies_that_the_diameter_of_the_centre_of_gravity_may_grow(plugdir, capsys):
    assert cli(["hunt", "--algorithm", "inv.py:Inward", "--n", "3", "--timing", "async", "--episodes", "200",
                "--seed", "1", "--out", "found"]) == 0  # the plugin claims no gathering, so no loop is a failure
    out = capsys.readouterr().out
    assert "invariant no-spread broken (certificate)" in out
    assert cli(["certify", "--trust", "found/async-invariant-no-spread-n3.json"]) == 0
    assert "breaks the invariant no-spread (the diameter never grows)" in capsys.readouterr().out


def test_without_check_claims_nothing_is_watched(plugdir):
    r = gatherlab.simulate(n=4, seed=1, algorithm="inv.py:Outward", arithmetic="exact", max_instants=20)
    assert r.violations == []


@pytest.mark.parametrize("timing, kind", [("ssync", "safety"), ("async", "safety")])
def test_the_hunts_find_a_broken_invariant_and_certify_checks_it(plugdir, capsys, timing, kind):
    args = ["hunt", "--algorithm", "inv.py:Outward", "--n", "3", "--seed", "1", "--out", "found", "--json"]
    args += ["--timing", "async", "--episodes", "5"] if timing == "async" else ["--episodes", "5"]
    code = cli(args)
    rep = json.loads(capsys.readouterr().out)
    assert code == 0, rep  # a hunt reports what it found; its exit status is 0
    files = sorted((plugdir / "found").glob("*invariant-no-spread-n3.json"))
    assert files, rep
    cert = json.loads(files[0].read_text())
    assert cert["kind"] == kind and cert["claim"] == "invariant-no-spread"
    assert cli(["certify", "--trust", str(files[0])]) == 0
    out = capsys.readouterr().out
    assert out.startswith("valid:") and "no-spread" in out
    # the same trace, held to an invariant that it keeps: the certifier refuses it
    cert["algorithm"] = "inv.py:Inward"
    cert.pop("verdict", None)
    (plugdir / "other.json").write_text(json.dumps(cert))
    assert cli(["certify", "--trust", "other.json"]) == 1
    assert "invalid" in capsys.readouterr().out


REVIEW = textwrap.dedent('''
    from gatherlab.algorithms import Decision


    def not_two(c):
        """never exactly two occupied points"""
        return len(set(c.positions)) != 2


    def frozen(before, after):
        """nothing ever moves"""
        return sorted(before.positions) == sorted(after.positions)


    class Inward:
        requires = "none"
        frame_invariant = True
        claims = ("closure",)
        invariants = {"not-two": not_two, "frozen": frozen, "any": lambda *configs: True}

        def compute(self, view, kernel):
            k = len(view.points)
            return Decision((sum(p[0] for p in view.points) / k, sum(p[1] for p in view.points) / k), "in", "go")
''')


def test_an_asynchronous_certificate_of_an_invariant_ends_between_instants(plugdir, capsys):
    # a certificate cut inside an SSYNC instant is checked on no configuration of the execution: refused
    (plugdir / "two.py").write_text(REVIEW)
    frame = {"cos": "1", "sin": "0", "scale": "1", "mirror": False}
    forged = {"format": "gatherlab-async-certificate-1", "kind": "safety", "claim": "invariant-not-two",
              "algorithm": "two.py:Inward", "n": 3,
              "model": {"timing": "async", "k": None, "movement": "non-rigid", "sigma": ["1/64"] * 3,
                        "multiplicity": "strong", "frames": "random", "instants": True},
              "start_shape": "grid", "initial": [["0", "0"], ["2", "0"], ["4", "0"]],
              "events": [{"looks": [0, 1, 2], "frames": {str(r): frame for r in range(3)}},
                         {"move": 0, "to": "1", "end": True}], "instant": 1}
    (plugdir / "forged.json").write_text(json.dumps(forged))
    assert cli(["certify", "--trust", "forged.json"]) == 1
    assert "instant" in capsys.readouterr().out


def test_the_event_core_checks_every_instant_even_when_its_last_robot_stays(plugdir, capsys):
    (plugdir / "two.py").write_text(REVIEW)
    (plugdir / "c4.json").write_text('{"robots": [[0, 0], [2, 0], [1, 3], [1, 1]]}')  # robot 3 at the centroid
    base = ["run", "--algorithm", "two.py:Inward", "--config", "c4.json", "--scheduler", "fsync", "--movement",
            "rigid", "--arithmetic", "exact", "--check-claims"]
    for engine in ("faithful", "events"):
        assert cli(base + ["--engine", engine]) == 1, engine
        assert "claim failed: invariant-frozen at " in capsys.readouterr().out
    caps = capabilities(get_algorithm("two.py:Inward"))
    assert {i.name: i.arity for i in caps.invariants}["any"] == 2  # f(*args) is handed (before, after)
