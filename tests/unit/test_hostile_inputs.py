"""Hostile inputs get one line and exit 2 (or a correct answer), never a traceback,
a hang or a silent change: the cases reported against the parsers and options."""
import subprocess
import sys
import time
from pathlib import Path

import pytest

BIN = Path(sys.executable).parent / "gatherlab"

CASES = [  # (file name, content or None, argv, what the error says)
    ("e.json", '{"robots": [[1e999999999, 0], [1, 0], [2, 2]]}', ["run", "--config", "e.json"],
     "the exponent of '1e999999999' is beyond ±4300"),
    ("s.json", '{"robots": [["1e999999999", 0], [1, 0]]}', ["decide", "s.json"], "is beyond ±4300"),
    (None, None, ["run", "--sigma", "1e999999999", "--n", "3"], "--sigma: the exponent"),
    (None, None, ["run", "--sigma", "1e-5000", "--n", "3"], "--sigma: the exponent"),
    (None, None, ["run", "--sigma", "1e-320", "--n", "3"], "outside the range of float arithmetic"),
    (None, None, ["run", "--tolerance", "1e9", "--n", "3"], "--tolerance must be a number from 0 to 0.001"),
    ("d.json", '{"robots": [[0, 0], [1, 0]], "robots": [[1, 1]]}', ["run", "--config", "d.json"],
     "the key 'robots' is given twice"),
    ("r.csv", "x,y\n0,0,5\n1,1\n", ["run", "--config", "r.csv"], "3 fields, but the header has 2"),
    ("x.csv", "x,y,z\n0,0,5\n1,1,0\n", ["run", "--config", "x.csv"], "only x,y are read"),
    ("fw.csv", "x,y\n\uff10,1\n1,1\n", ["run", "--config", "fw.csv"], "has digits other than 0-9"),
    ("big.json", '{"robots": [[' + "1" * 5000 + ", 0], [0, 0]]}", ["decide", "big.json"],
     "an integer of 5000 digits"),
    (None, None, ["hunt", "--n", "3-100000000", "--episodes", "1"], "at most 1000 robot counts"),
    (None, None, ["hunt", "--n", "20000", "--episodes", "1"], "of at most 10000 robots"),
]


@pytest.mark.parametrize("name, content, argv, message", CASES, ids=[" ".join(c[2][:3]) for c in CASES])
def test_one_line_exit_2_and_quickly(tmp_path, name, content, argv, message):
    if name:
        (tmp_path / name).write_text(content, encoding="utf-8")
    t = time.monotonic()
    p = subprocess.run([str(BIN), *argv], cwd=tmp_path, capture_output=True, text=True, timeout=60)
    assert time.monotonic() - t < 30
    lines = p.stderr.strip().splitlines()
    assert p.returncode == 2 and len(lines) == 1 and lines[0].startswith("gatherlab: error: "), p.stderr
    assert message in lines[0], lines[0]


def test_an_exact_start_past_max_bits_computes_no_instant(tmp_path):
    (tmp_path / "b.json").write_text('{"robots": [["1/' + "3" * 2000 + '", 0], [0, 0], [1, 1]]}')
    t = time.monotonic()
    p = subprocess.run([str(BIN), "run", "--config", "b.json", "--arithmetic", "exact", "--max-bits", "100",
                        "--seed", "1"], cwd=tmp_path, capture_output=True, text=True, timeout=60)
    assert p.returncode == 0 and "outcome: exact numbers too large (0 instants, 0 epochs)" in p.stdout
    assert time.monotonic() - t < 10


def test_tiny_sigma_runs_exactly_in_exact_arithmetic():
    import gatherlab

    r = gatherlab.simulate(n=3, seed=1, sigma="1e-320", arithmetic="exact", max_instants=2)
    assert r.parameters["sigma"] == "1/1" + "0" * 320


@pytest.mark.parametrize("robots", [[(1e200, 0), (1, 0), (2, 2)], [(0, 0), (1e-200, 0), (0, 1e-200)]])
@pytest.mark.parametrize("engine", ["fast", "faithful"])
def test_float_runs_out_of_range_stop_instead_of_answering_wrongly(robots, engine):
    """Both once 'gathered' at a wrong point; exact arithmetic gives the answer."""
    import gatherlab

    kw = dict(scheduler="fsync", movement="rigid", seed=1)
    r = gatherlab.simulate(robots, engine=engine, **kw)
    assert r.outcome == "float range exceeded" and r.instants == 0 and not r.gathered
    e = gatherlab.simulate(robots, arithmetic="exact", **kw)
    assert e.outcome == "gathered"
    if robots[0][0] == 1e200:
        assert e.instants == 2 and float(gatherlab.geometry.parse_number(e.point[0])) > 1e199


def test_a_float_run_that_leaves_the_range_stops_there():
    """Shrinking towards the origin, a float run stops once its span is below 2^-500."""
    from gatherlab.engine.loop import FLOAT_MIN_SIZE, float_range_exceeded

    assert float_range_exceeded([(0.0, 0.0), (FLOAT_MIN_SIZE / 2, 0.0)])
    assert not float_range_exceeded([(0.0, 0.0), (FLOAT_MIN_SIZE * 2, 0.0)])
    assert not float_range_exceeded([(5.0, 5.0), (5.0, 5.0)])  # gathered: nothing to compare
    assert float_range_exceeded([(1e151, 0.0), (0.0, 0.0)])


def test_exact_runs_of_huge_numbers_keep_their_bookkeeping():
    import gatherlab

    r = gatherlab.simulate([("1e300", 0), (1, 0), (2, 2)], arithmetic="exact", scheduler="fsync",
                           movement="rigid", seed=1)
    assert r.outcome == "gathered" and r.distance > 1e299
