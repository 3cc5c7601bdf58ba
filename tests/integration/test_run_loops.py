"""`gatherlab run` recognises loops up to similarity under a deterministic schedule
and movement: in exact arithmetic a certified loop ends the run (its certificate
written by --certificate, accepted by certify); in float arithmetic a suspected one
is reported with how to check it; nothing is recognised where the schedule or the
frames decide (a random scheduler, drawn frames with a non-invariant algorithm)."""
import json
import subprocess
import sys
from fractions import Fraction

import pytest

import gatherlab
from gatherlab.claims.certify import certify_file, replay
from gatherlab.geometry.similarity import apply

TRIANGLE = [["1", "1"], ["0", "1"], ["0", "2"]]  # the paper's counterexample (docs/findings.md)


def cli(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "gatherlab", *args], capture_output=True, text=True, cwd=cwd)


def test_the_right_isosceles_round_robin_run_ends_in_a_certified_loop(tmp_path):
    start = tmp_path / "tri.json"
    start.write_text(json.dumps({"robots": TRIANGLE}))
    cert = tmp_path / "loop.json"
    p = cli("run", "--config", str(start), "--scheduler", "round-robin", "--movement", "rigid", "--arithmetic",
            "exact", "--certificate", str(cert))
    assert p.returncode == 0, p.stderr
    assert "outcome: cycle up to similarity from instant 1 (length 3, scale² 1/8)" in p.stdout
    assert "converges to a point it never reaches" in p.stdout
    ok, words = certify_file(str(cert))
    assert ok and words.startswith("valid: a fair loop of 3 instants from instant 1"), words
    c = json.loads(cert.read_text())
    assert c["model"]["scheduler"] == "round-robin" and c["model"]["movement"] == "rigid"
    assert cli("certify", str(cert)).returncode == 0


def test_the_loop_is_the_runs_own(tmp_path):
    """The certificate's loop maps the configuration of its start onto that of its
    end, as the run computed them (the recogniser adds nothing of its own)."""
    r = gatherlab.simulate(config=TRIANGLE, scheduler="round-robin", movement="rigid", arithmetic="exact")
    assert r.outcome == "cycle detected" and r.cycle["kind"] == "similarity"
    c = r.cycle["certificate"]
    z, w = c["similarity"]["z"], c["similarity"]["w"]
    sim = ((Fraction(z[0]), Fraction(z[1])), c["similarity"]["reflect"], (Fraction(w[0]), Fraction(w[1])))
    final = [(Fraction(x), Fraction(y)) for x, y in r.final]
    start = r.cycle["start"]
    # replaying the certificate's steps from its initial reaches the run's final configuration
    configs, _, _, _ = replay(c)
    assert [tuple(p) for p in configs[-1]] == final
    assert sorted(apply(sim, p) for p in configs[start]) == sorted(final)


def test_float_runs_say_where_a_loop_is_suspected(tmp_path):
    r = gatherlab.simulate(config=TRIANGLE, scheduler="round-robin", movement="rigid", max_instants=3000)
    assert r.outcome != "cycle detected" and r.suspected is not None
    assert r.suspected["length"] == 3 and abs(r.suspected["scale2"] - 0.125) < 1e-9
    start = tmp_path / "tri.json"
    start.write_text(json.dumps({"robots": TRIANGLE}))
    p = cli("run", "--config", str(start), "--scheduler", "round-robin", "--movement", "rigid")
    assert "loop suspected: the shape at instant 3 is that of instant 0" in p.stdout
    assert "--arithmetic exact" in p.stdout


@pytest.mark.parametrize("options", [dict(scheduler="random"), dict(scheduler="round-robin", movement="random"),
                                     dict(scheduler="round-robin", algorithm="standup", multiplicity="none",
                                          frames="random")])
def test_nothing_is_recognised_where_chance_decides(options):
    """A random scheduler, random stops, or drawn frames for an algorithm that is
    not frame-invariant: the run goes on as before (no recogniser)."""
    kw = {**dict(config=TRIANGLE, movement="rigid", arithmetic="exact", seed=1, max_instants=200), **options}
    r = gatherlab.simulate(**kw)
    assert (r.cycle or {}).get("kind") != "similarity" and r.suspected is None


def test_a_run_that_gathers_is_unchanged():
    r = gatherlab.simulate(config=[["0", "0"], ["1", "0"], ["0", "1"]], scheduler="round-robin", movement="rigid",
                           arithmetic="exact")
    assert r.outcome == "gathered" and r.cycle is None


def test_certificate_option_checks_its_file_first(tmp_path):
    start = tmp_path / "tri.json"
    start.write_text(json.dumps({"robots": TRIANGLE}))
    for bad, message in [(str(tmp_path / "x.txt"), "--certificate writes .json"),
                         (str(tmp_path / "nope" / "x.json"), "--certificate: cannot write to folder")]:
        p = cli("run", "--config", str(start), "--arithmetic", "exact", "--certificate", bad)
        assert p.returncode == 2 and message in p.stderr and p.stderr.count("\n") == 1, p.stderr
    p = cli("run", "--config", str(start), "--scheduler", "random", "--movement", "rigid", "--arithmetic", "exact",
            "--seed", "1", "--certificate", str(tmp_path / "none.json"))
    assert p.returncode == 0 and "certificate: none written" in p.stdout and not (tmp_path / "none.json").exists()



def test_a_replayed_schedule_is_not_watched(tmp_path):
    """A replay file's sets are not a function of the instant the certifier checks: such a run is run to its
    end (here it gathers at instant 7, after a stretch similar to a loop), never called a loop."""
    sets = tmp_path / "sets.txt"
    sets.write_text("0\n1\n2\n0\n1\n2\n0 1 2\n")
    r = gatherlab.simulate(config=TRIANGLE, scheduler="replay", replay=str(sets), movement="rigid",
                           arithmetic="exact", seed=0)
    assert r.outcome == "gathered" and r.instants == 7 and r.parameters["loops"] is None
    start = tmp_path / "tri.json"
    start.write_text(json.dumps({"robots": TRIANGLE}))
    p = cli("run", "--config", str(start), "--scheduler", "replay", "--replay", str(sets), "--movement", "rigid",
            "--arithmetic", "exact", "--certificate", str(tmp_path / "c.json"))
    assert "outcome: gathered at instant 7" in p.stdout and "this run was not watched for loops" in p.stdout
    assert not (tmp_path / "c.json").exists()
