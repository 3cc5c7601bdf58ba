"""Regression tests for what a hostile-user sweep found after the first round of
fixes: each case a correct answer or a one-line refusal (exit 2)."""
import json
import subprocess
import sys
from fractions import Fraction
from pathlib import Path

import pytest

import gatherlab
from gatherlab.errors import GatherlabError

BIN = Path(sys.executable).parent / "gatherlab"
DOCS = Path(__file__).resolve().parents[2] / "docs" / "certificates"
HUGE = '{"robots": [[1.7e308, 0], [-1.7e308, 0], [0, 1.7e308]]}'
TINY = '{"robots": [[0, 0], [1e-200, 0], [0, 1e-200]]}'


def cli(*argv, cwd, files=None):
    for name, text in (files or {}).items():
        (cwd / name).write_text(text)
    return subprocess.run([str(BIN), *argv], cwd=cwd, capture_output=True, text=True, timeout=600)


def refused(p, message):
    lines = p.stderr.strip().splitlines()
    assert p.returncode == 2 and len(lines) == 1 and lines[0].startswith("gatherlab: error: "), p.stderr
    assert message in lines[0], lines[0]


ART = (DOCS / "dp-halfway--artefact-0.json").read_text()

REFUSED = [
    (["replay", "t.jsonl", "--max-file-size", "1k"], {"t.jsonl": '{"format": "gatherlab-trace-1", "x": "' + "a" * 3000
                                                      + '"}\n'}, "line 1: a line longer than the limit of 1024 bytes"),
    (["animate", "t.jsonl", "--out", "a.html", "--max-file-size", "1k"],
     {"t.jsonl": '{"format": "gatherlab-trace-1", "x": "' + "a" * 3000 + '"}\n'}, "a line longer than the limit"),
    (["run", "--n", "3", "--movement", "sigma", "--sigma", "1e400"], None,
     "--sigma about 1e400 is outside the range of float arithmetic"),
    (["run", "--n", "3", "--movement", "sigma", "--sigma", "1e-400"], None, "--sigma about 1e-400 is outside"),
    (["run", "--n", "3", "--movement", "sigma", "--sigma=-1e400"], None, "--sigma must be > 0, got about -1e400"),
    (["run", "--n", "2", "--movement", "sigma", "--sigma", "1,-1e400"], None,
     "--sigma must be > 0 (robot 1), got about -1e400"),
    (["hunt", "--n", "3", "--budget", "inf"], None, "--budget must be a finite number of seconds > 0"),
    (["run", "--n", "３"], None, "'３' is not a whole number (digits 0-9)"),
    (["run", "--n", "3", "--seed", "１"], None, "is not a whole number"),
    (["run", "--n", "3", "--p", "０.５"], None, "is not a number (digits 0-9"),
    (["run", "--init", "clusters", "--n", "3", "--multiplicities", "２,１"], None, "--multiplicities must be whole"),
    (["hunt", "--n", "３", "--episodes", "1"], None, "--n must be a number, a range"),
    (["check-algorithm", "centroid", "--seed", "１"], None, "is not a whole number"),
    (["run", "--n", "1_1"], None, "'1_1' is not a whole number"),
    (["run", "--n", "3", "--tolerance", "1_0e-10"], None, "is not a number"),
    (["run", "--n", "3", "--p", "0." + "1" * 5000], None, "has more than 4300 digits"),
    (["run", "--config", "c.json"], {"c.json": '{"robots": [["1_000", 0], [1, 0]]}'}, "is not a number or fraction"),
    (["run", "--config", "c.csv"], {"c.csv": "x,y\n1_0,0\n1,1\n"}, "is not a number or fraction: '1_0'"),
    (["run", "--config", "c.json"], {"c.json": '{"robots": [[0, 0], [1, 0]], "junk": 1}'},
     'only "robots" is read; the key \'junk\' is unknown'),
    (["run", "--n", "2", "--scheduler", "replay", "--replay", "r.json"],
     {"r.json": '{"activations": [[0], [1]], "x": 1}'}, "the key 'x' is unknown"),
    (["artefact", "a.json"], {"a.json": ART.replace('"kind": "artefact"', '"kind": "non-gathering"', 1)},
     'kind must be "artefact"'),
    (["artefact", "a.json"], {"a.json": json.dumps({**json.loads(ART), "float_trace": "x"})},
     "float_trace must be a list"),
    (["artefact", "a.json"], {"a.json": json.dumps({**json.loads(ART), "zzz": 1})}, "unknown key 'zzz'"),
    (["run", "--spec", "s.json"], {"s.json": json.dumps({"n": 3, "scheduler": "replay", "replay": "0 1\n2"})},
     "replay must be a file name or a list of activation sets, got a text of 2 lines"),
]


@pytest.mark.parametrize("argv, files, message", REFUSED, ids=[" ".join(c[0])[:40] for c in REFUSED])
def test_refused_in_one_line(tmp_path, argv, files, message):
    refused(cli(*argv, cwd=tmp_path, files=files), message)


def test_exact_sigma_beyond_the_float_range_runs():
    r = gatherlab.simulate(n=3, movement="sigma", sigma="1e400", arithmetic="exact", seed=1, max_instants=50)
    assert r.outcome == "gathered"


@pytest.mark.parametrize("engine", ["fast", "faithful"])
def test_coordinates_near_the_float_maximum(tmp_path, engine):
    """Once an OverflowError; the distance travelled (3.4e308 and more) is beyond
    the float range: null in the JSON, which reproduces itself."""
    p = cli("run", "--config", "h.json", "--scheduler", "fsync", "--movement", "rigid", "--seed", "1",
            "--engine", engine, "--json", cwd=tmp_path, files={"h.json": HUGE})
    assert p.returncode == 0, p.stderr
    d = json.loads(p.stdout)
    assert d["outcome"] == "gathered" and d["distance"] is None and d["rescaled"][0]["exponent"] == -1024
    assert all(abs(c) <= 1e-15 * 1.7e308 for c in d["point"])
    (tmp_path / "out.json").write_text(p.stdout)
    again = cli("run", "--spec", "out.json", cwd=tmp_path)
    assert again.returncode == 0 and "outcome: gathered at instant 1" in again.stdout and not again.stderr
    exact = cli("run", "--config", "h.json", "--scheduler", "fsync", "--movement", "rigid", "--seed", "1",
                "--arithmetic", "exact", "--json", cwd=tmp_path)
    assert json.loads(exact.stdout)["distance"] is None and json.loads(exact.stdout)["point"] == ["0", "0"]


def test_decide_in_float_arithmetic_rescales_as_a_run_does(tmp_path):
    out = gatherlab.decide_all(json.loads(TINY)["robots"], seed=1)
    exact = gatherlab.decide_all(json.loads(TINY)["robots"], seed=1, arithmetic="exact")
    assert {tuple(float(Fraction(c)) for c in r["destination"]) for r in exact["robots"]} == {(5e-201, 5e-201)}
    # each robot computes through its own rotated frame: the same point up to rounding
    assert all(abs(c - 5e-201) <= 1e-15 * 5e-201 for r in out["robots"] for c in r["destination"])
    p = cli("decide", "h.json", "--seed", "1", cwd=tmp_path, files={"h.json": HUGE})
    assert p.returncode == 0 and "move-to-centre" in p.stdout and not p.stderr


def test_decide_refuses_what_it_cannot_rescale():
    def centre(view, kernel):  # not declared frame-invariant
        return view.points[0]

    with pytest.raises(GatherlabError, match="float range exceeded"):
        gatherlab.decide_all(json.loads(TINY)["robots"], algorithm=centre, seed=1)


def test_plots_of_exact_numbers_beyond_the_float_range(tmp_path):
    big = '{"robots": [["' + "1" * 4000 + '", 0], [1, 0], [2, 2]]}'
    p = cli("run", "--config", "d.json", "--arithmetic", "exact", "--seed", "1", "--plot", "d.png", cwd=tmp_path,
            files={"d.json": big})
    assert p.returncode == 0, p.stderr
    assert (tmp_path / "d.png").read_bytes()[:4] == b"\x89PNG"


def test_certify_plots_a_trace(tmp_path):
    d = json.loads((DOCS / "dp-halfway--non-gathering-n3.json").read_text())
    for k in ("loop_start", "permutation", "similarity", "scale_squared", "claims"):
        d.pop(k, None)
    d["kind"] = "trace"
    p = cli("certify", "t.json", "--plot", "t.png", cwd=tmp_path, files={"t.json": json.dumps(d)})
    assert p.returncode == 0 and p.stdout.startswith("valid: a trace of 1 instants"), p.stderr
    assert (tmp_path / "t.png").read_bytes()[:4] == b"\x89PNG"


@pytest.mark.parametrize("call, message", [
    (lambda: gatherlab.simulate(n=3, bogus=1), "simulate() has no option 'bogus'"),
    (lambda: gatherlab.simulate(n=3, _alg=1), "simulate() has no option '_alg'"),
    (lambda: gatherlab.decide_all(None), "config must be a list of (x, y) points, got None"),
    (lambda: gatherlab.check_algorithm("centroid", seed="x"), "seed must be a whole number >= 0"),
    (lambda: gatherlab.Configuration(5), "Configuration takes a tuple of (x, y) points, got int"),
])
def test_the_api_raises_gatherlab_error(call, message):
    with pytest.raises(GatherlabError) as e:
        call()
    assert message in str(e.value)


@pytest.mark.parametrize("engine", ["fast", "faithful"])
def test_exact_runs_of_numbers_beyond_the_float_range(tmp_path, engine):
    """1e308 and 4,000-digit coordinates once raised OverflowError in exact runs
    (the bookkeeping converted to float) and in decide (fsum)."""
    for text in ('{"robots": [["1e308", 0], [1, 0], [2, 2]]}', '{"robots": [["' + "7" * 4000 + '", 0], [1, 0], [2, 2]]}'):
        p = cli("run", "--config", "c.json", "--arithmetic", "exact", "--engine", engine, "--seed", "1",
                "--scheduler", "fsync", "--movement", "rigid", "--max-bits", "100000", cwd=tmp_path,
                files={"c.json": text})
        assert p.returncode == 0 and "outcome: gathered" in p.stdout, p.stderr
        p = cli("decide", "c.json", "--arithmetic", "exact", "--seed", "1", cwd=tmp_path)
        assert p.returncode == 0 and "sec-inside-off-centre" in p.stdout, p.stderr


# -- found by the review of the change -------------------------------------------------
RIGID = json.loads((DOCS / "dieudonne-petit-rigid--non-gathering-n3.json").read_text())


def _unfair(**change):
    d = json.loads(json.dumps(RIGID))
    d["steps"] = d["steps"][:1] if len({r for s in d["steps"][:1] for r in s["active"]}) < d["n"] else d["steps"]
    d["loop_start"] = 0
    d.update(change)
    return d


@pytest.mark.parametrize("change", [
    {"algorithm": None}, {"format": "nonsense-9"}, {"n": 99}, {"extra": 1}, {"loop_start": "0"},
    {"loop_start": 7}, {"permutation": [0, 1]}, {"initial": [None, {"x": 1}, "garbage"]}])
def test_a_malformed_certificate_is_bad_input_even_when_its_schedule_is_unfair(tmp_path, change):
    d = _unfair(**change)
    if d.get("algorithm") is None:
        del d["algorithm"]
    p = cli("certify", "c.json", cwd=tmp_path, files={"c.json": json.dumps(d)})
    assert p.returncode == 2 and len(p.stderr.strip().splitlines()) == 1, (p.stdout, p.stderr)


def test_the_unrolled_fairness_check_is_bounded(tmp_path):
    """A 60 KB certificate whose relabelling has order 648,000 at n = 3000 once
    ran out of memory before the schema was read."""
    n = 3000
    cycles = [64, 81, 125]
    perm, start = list(range(n)), 0
    for c in cycles:
        for i in range(c):
            perm[start + i] = start + (i + 1) % c
        start += c
    d = json.loads(json.dumps(RIGID))
    d.update(n=n, initial=[[str(i), "0"] for i in range(n)], loop_start=0, permutation=perm,
             steps=[{"active": list(range(n)), "stops": {}, "frames": {}}])
    d["model"].update(sigma=["1"] * n, fairness_bound=5)
    p = cli("certify", "c.json", cwd=tmp_path, files={"c.json": json.dumps(d)})
    refused(p, "robot-instants, more than the 50,000,000 certify checks")


def test_integral_json_numbers_in_a_certificate_are_integers(tmp_path):
    text = (DOCS / "dieudonne-petit-rigid--non-gathering-n3.json").read_text().replace('"seed": 2027', '"seed": 2027.0')
    assert '"seed": 2027.0' in text
    p = cli("certify", "c.json", cwd=tmp_path, files={"c.json": text})
    assert p.returncode == 0 and p.stdout.startswith("valid"), p.stderr


def test_plot_of_a_rescaled_run(tmp_path):
    p = cli("run", "--config", "far.json", "--scheduler", "fsync", "--movement", "rigid", "--seed", "1", "--plot",
            "f.png", cwd=tmp_path, files={"far.json": '{"robots": [[1e200, 0], [1, 0], [2, 2]]}'})
    assert p.returncode == 0 and (tmp_path / "f.png").read_bytes()[:4] == b"\x89PNG", p.stderr


def test_a_simulation_runs_the_same_twice_after_a_rescale():
    from gatherlab.experiments.run import build
    from gatherlab.experiments.runspec import RunSpec

    spec = RunSpec(config=((1e200, 0), (-1e200, 0), (0, 1e200), (5e199, 3e199), (1e199, -2e199)), movement="sigma",
                   sigma="1e199", scheduler="round-robin", seed=1, engine="faithful")
    sim = build(spec)
    first, second = sim.run(), sim.run()
    assert first.rescaled and (first.outcome, first.instants, first.final) == (second.outcome, second.instants,
                                                                            second.final)


def halfway(view, kernel):
    total = sum(view.counts)
    return (sum(k * p[0] for p, k in zip(view.points, view.counts)) / total / 2,
            sum(k * p[1] for p, k in zip(view.points, view.counts)) / total / 2)


halfway.frame_invariant = True


def test_sigma_beyond_every_distance_is_capped_on_repeated_rescales():
    """σ times 2^501 twice overflowed (and stopped the run); beyond 2^600 it is
    larger than any distance of a run in range, so it is kept there."""
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        r = gatherlab.simulate([(1, 0), (-1, 0), (0, 1), (0, -1)], algorithm=halfway, movement="sigma", sigma="1",
                               frames="global", scheduler="fsync", seed=1, max_instants=2100)
    assert r.outcome == "not gathered within budget" and len(r.rescaled) == 4


@pytest.mark.parametrize("argv, files, message", [
    (["run", "--n", "3", "--max-file-size", "9000000T"], None, "--max-file-size is at most 1T"),
    (["run", "--config", "c.json", "--arithmetic", "exact"], {"c.json": '{"robots": [["9e4300", 0], [1, 0]]}'},
     "has more than 4300 digits written out"),
    (["decide", "c.json"], {"c.json": '{"robots": [[1e4300, 0], [1, 0]]}'}, "has more than 4300 digits"),
])
def test_more_refusals(tmp_path, argv, files, message):
    refused(cli(*argv, cwd=tmp_path, files=files), message)


def test_a_fifo_as_the_hunt_index(tmp_path):
    import os

    (tmp_path / "h").mkdir()
    os.mkfifo(tmp_path / "h" / "index.json")
    p = cli("hunt", "--n", "3", "--episodes", "1", "--out", "h", cwd=tmp_path)
    refused(p, "is not a hunt index")


def test_the_fast_engine_with_an_angle_group_across_pi():
    """free_toward sized its table after merging the group that straddles ±π: IndexError."""
    start = [(1, 0), (1e-200, 0), (2e-200, 2e-200), (0.5, 0.3), (0.1, -0.2)]
    r = gatherlab.simulate(start, scheduler="round-robin", movement="rigid", seed=1, engine="fast")
    # two robots 1e-200 apart, well within eps of each other, each on the other's way to the maximal point:
    # the per-robot rules block both for ever (the careful move's on_segment includes its ends), a repeat
    assert r.outcome == "cycle detected"
    rules = gatherlab.decide_all(r.final, frames="global")["robots"]
    assert {x["action"] for x in rules} == {"at-pmax", "blocked"}
