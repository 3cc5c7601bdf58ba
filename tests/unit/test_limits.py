"""Input limits: checked before any work, with the limit in the message and an
option to raise it; only regular files are read; one strict reader for every file."""
import json
import os
import subprocess
import sys
from decimal import Decimal
from fractions import Fraction
from pathlib import Path

import pytest

from gatherlab.engine import loop
from gatherlab.errors import GatherlabError
from gatherlab.inputs import Limits, limits, load_json, parse_number, parse_size, raised_limits, read_text

BIN = Path(sys.executable).parent / "gatherlab"
DOCS = Path(__file__).resolve().parents[2] / "docs" / "certificates"


def cli(*argv, cwd=None, timeout=600):
    """The command's result; the timeout is a hang guard (a read that never ends), not a speed test."""
    return subprocess.run([str(BIN), *argv], cwd=cwd, capture_output=True, text=True, timeout=timeout)


def refused(p, message):
    lines = p.stderr.strip().splitlines()
    assert p.returncode == 2 and len(lines) == 1 and lines[0].startswith("gatherlab: error: "), p.stderr
    assert message in lines[0], lines[0]


@pytest.mark.parametrize("argv, message", [
    (["run", "--n", str(10 ** 12)], "--n = 1000000000000 robots is above the limit of 10000000 (raise it with --max-robots)"),
    (["run", "--n", "100000001"], "above the limit of 10000000"),
    (["run", "--n", "11", "--max-robots", "10"], "--n = 11 robots is above the limit of 10"),
    (["run", "--n", "3", "--max-robots", "0"], "--max-robots must be a whole number >= 1"),
    (["run", "--n", "3", "--max-file-size", "12Q"], "--max-file-size must be a size such as 64M"),
    (["run", "--n", "20001", "--plot", "p.png"], "at most 10000 robots, but n = 20001"),
    (["run", "--n", "3", "--plot", "/proc/x.png"], "--plot: cannot write /proc/x.png"),
])
def test_limits_refused_at_once(tmp_path, argv, message):
    p = cli(*argv, cwd=tmp_path)
    refused(p, message)
    assert not (tmp_path / "p.png").exists()


def test_max_robots_raises_the_limit(tmp_path):
    p = cli("run", "--n", "12", "--max-robots", "12", "--max-instants", "1", "--seed", "1", cwd=tmp_path)
    assert p.returncode == 0 and "n = 12" in p.stdout


@pytest.mark.parametrize("command", [["run", "--config"], ["decide"], ["certify"], ["artefact"],
                                     ["run", "--n", "3", "--scheduler", "replay", "--replay"],
                                     ["run", "--spec"]])
@pytest.mark.parametrize("special", ["/dev/zero", "fifo"])
def test_only_regular_files_are_read(tmp_path, command, special):
    if special == "fifo":
        os.mkfifo(tmp_path / "fifo")
    p = cli(*command, special, cwd=tmp_path, timeout=300)
    refused(p, f"{special}: not a regular file (a FIFO, device or socket)")


def test_file_size_limit_and_its_option(tmp_path):
    f = tmp_path / "c.json"
    f.write_text(json.dumps({"robots": [[0, 0], [1, 0], [2, 2]]}) + " " * 2000)
    p = cli("run", "--config", "c.json", "--max-file-size", "1k", cwd=tmp_path)
    refused(p, "c.json: a configuration file larger than the limit of 1024 bytes (raise it with --max-file-size)")
    p = cli("run", "--config", "c.json", "--max-file-size", "4k", "--max-instants", "1", cwd=tmp_path)
    assert p.returncode == 0, p.stderr


def test_robot_count_of_a_file(tmp_path):
    (tmp_path / "c.csv").write_text("x,y\n" + "".join(f"{i},0\n" for i in range(5)))
    p = cli("run", "--config", "c.csv", "--max-robots", "4", cwd=tmp_path)
    refused(p, "c.csv: the configuration has n = 5 robots is above the limit of 4")


def test_limits_in_python_are_scoped():
    from gatherlab import simulate

    default = limits()
    with raised_limits(max_robots=2):
        assert limits().max_robots == 2
        with pytest.raises(GatherlabError, match="n = 3 robots is above the limit of 2"):
            simulate(n=3, max_instants=1)
    assert limits() == default == Limits()
    with pytest.raises(GatherlabError, match="max_robots must be a whole number"):
        with raised_limits(max_robots=True):
            pass
    with pytest.raises(GatherlabError, match="unknown limit 'robots'"):
        with raised_limits(robots=3):
            pass


@pytest.mark.parametrize("text, size", [("1", 1), ("64M", 64 * 2 ** 20), ("2G", 2 ** 31), ("3 kB", 3072), ("5MiB", 5 << 20)])
def test_parse_size(text, size):
    assert parse_size(text) == size


@pytest.mark.parametrize("text", ["", "0", "-1", "1.5G", "G", "12Q", "1e9", "１M"])
def test_parse_size_refuses(text):
    with pytest.raises(GatherlabError, match="--max-file-size must be a size"):
        parse_size(text)


def test_read_text_messages(tmp_path):
    with pytest.raises(GatherlabError, match="not found"):
        read_text(tmp_path / "none", "spec file")
    with pytest.raises(GatherlabError, match="a folder, not an artefact"):
        read_text(tmp_path, "artefact")
    (tmp_path / "b").write_bytes(b"\xff")
    with pytest.raises(GatherlabError, match="not UTF-8"):
        read_text(tmp_path / "b", "certificate")


def test_load_json_is_exact_and_strict():
    assert load_json('{"a": 0.1, "b": [1, -2]}', "s") == {"a": Decimal("0.1"), "b": [1, -2]}
    for text, message in [('{"a": 1, "a": 2}', "the key 'a' is given twice"), ("[NaN]", "NaN is not a number"),
                          ("[1e999999999]", "is beyond ±4300"), ("[" + "1" * 4301 + "]", "4301 digits"),
                          ("[" * 100000, "nested too deeply"), ("{", "invalid JSON at line 1, column 2")]:
        with pytest.raises(GatherlabError, match=message):
            load_json(text, "s")


@pytest.mark.parametrize("value, exact", [("-3/4", Fraction(-3, 4)), (Decimal("0.1"), Fraction(1, 10)),
                                          ("1e-3", Fraction(1, 1000)), (2, Fraction(2)), (0.5, Fraction(1, 2))])
def test_parse_number(value, exact):
    assert parse_number(value) == exact


@pytest.mark.parametrize("value, message", [(True, "boolean"), ("１", "digits other than 0-9"), ("nan", "not finite"),
                                            (Decimal("Infinity"), "not finite"), (float("inf"), "not finite"),
                                            ("1e5000", "beyond ±4300"), ("1/0", "not a number"), ([1], "not a number"),
                                            ("9" * 4301, "more than 4300 digits")])
def test_parse_number_refuses(value, message):
    with pytest.raises(GatherlabError, match=message):
        parse_number(value)


def test_replay_file_indices_are_ascii_digits(tmp_path):
    (tmp_path / "r.txt").write_text("0 1\n\uff12\n")
    p = cli("run", "--n", "3", "--scheduler", "replay", "--replay", "r.txt", cwd=tmp_path)
    refused(p, "r.txt, line 2: not a list of robot indices")


def test_a_certificate_number_literal_is_not_rounded(tmp_path):
    """A JSON 1e-5000 once became 0.0 and the certificate was 'valid'."""
    text = (DOCS / "dieudonne-petit--bivalent-n4.json").read_text()
    d = json.loads(text)
    first = json.dumps(d["initial"][0][0])
    (tmp_path / "c.json").write_text(text.replace(first, "1e-5000", 1))
    p = cli("certify", "c.json", cwd=tmp_path)
    refused(p, "c.json: the exponent of '1e-5000' is beyond ±4300")


def test_trajectory_in_bounded_memory(monkeypatch):
    monkeypatch.setattr(loop, "RECORD_MAX_POSITIONS", 40)
    tr = loop.Trajectory(4, "c0")
    for t in range(1, 30):
        if tr.keeps(t):
            tr.add(t, f"c{t}")
    kept = tr.finish("c29", 29)
    assert kept[0] == "c0" and kept[-1] == "c29" and len(kept) * 4 <= 40 + 4
    ts = [int(c[1:]) for c in kept[:-1]]
    assert ts == list(range(0, 30, tr.stride)) and tr.stride == 4


def test_a_recorded_run_keeps_its_start_and_end():
    from gatherlab import simulate

    r = simulate(n=5, seed=1, record=True, scheduler="fsync", movement="rigid")
    assert r.trajectory[0].n == 5 and r.trajectory[-1].is_gathered and len(r.trajectory) >= r.instants + 1


def test_found_by_the_fuzz_tests(tmp_path):
    """A tolerance of 1e-320 once overflowed the faithful engine's spatial hash; an
    artefact's tolerance was not checked; a spec's null max_instants crashed."""
    from gatherlab import simulate

    for engine in ("faithful", "fast"):
        r = simulate(n=5, seed=1, tolerance=1e-320, engine=engine, max_instants=50)
        assert r.outcome in ("gathered", "float precision exhausted", "not gathered within budget")
    d = json.loads((DOCS / "dp-halfway--artefact-0.json").read_text())
    d["tolerance"] = 0.5
    (tmp_path / "a.json").write_text(json.dumps(d))
    p = cli("artefact", "a.json", cwd=tmp_path)
    refused(p, "a.json: tolerance must be a number from 0 to 0.001, got 0.5")
    (tmp_path / "s.json").write_text(json.dumps({"n": 3, "seed": 1, "max_instants": None}))
    p = cli("run", "--spec", "s.json", cwd=tmp_path)
    assert p.returncode == 0 and "outcome: " in p.stdout


def test_the_api_names_the_argument():
    import gatherlab

    cases = [(lambda: gatherlab.simulate(5), "config must be a list of (x, y) points, got int"),
             (lambda: gatherlab.simulate("abc"), "config must be a list of (x, y) points, got str"),
             (lambda: gatherlab.simulate(n=3, record="yes"), "record must be True or False"),
             (lambda: gatherlab.simulate(n=3, observers=5), "observers must be a list of observers"),
             (lambda: gatherlab.simulate(n=3, observers=[object()]), "observers[0] has no start() method"),
             (lambda: gatherlab.simulate(spec={"n": 3}), "spec must be a RunSpec"),
             (lambda: gatherlab.decide_all([(0, 0), (1, 0)], arithmetic=1), "arithmetic must be a name"),
             (lambda: gatherlab.decide_all([(0, 0), (1, 0)], force="yes"), "force is true or false"),
             (lambda: gatherlab.decide_all(5), "config must be a list of (x, y) points"),
             (lambda: gatherlab.decide_all([(0, 0)], seed=-1), "seed must be a whole number >= 0")]
    for call, message in cases:
        with pytest.raises(GatherlabError) as e:
            call()
        assert message in str(e.value)
