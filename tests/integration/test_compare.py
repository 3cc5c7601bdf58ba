"""`gatherlab compare`: the verdict table, small enough for every CI run."""
import json
from pathlib import Path

import pytest

from gatherlab.cli import main


@pytest.fixture
def run(capsys):
    def go(*argv):
        with pytest.raises(SystemExit) as e:
            main(list(argv))
        out = capsys.readouterr()
        return e.value.code, out.out + out.err
    return go


def test_the_verdict_table(run, tmp_path):
    out = tmp_path / "v"
    code, text = run("compare", "--algorithms", "dieudonne-petit,gather-r2", "--n", "3", "--runs", "2",
                     "--schedulers", "round-robin", "--movements", "rigid", "--frames", "chirality",
                     "--multiplicities", "strong", "--out", str(out))
    assert code == 0, text
    rep = json.loads((out / "verdicts.json").read_text())
    cells = {r["algorithm"]: r for r in rep["rows"]}
    # the paper's loop shrinks by 1/√2 a pass: it converges to a point it never reaches
    dp = cells["dieudonne-petit-v1"]
    assert dp["verdict"] == "converges without gathering"
    cert = json.loads((out / dp["certificate"]).read_text())
    assert cert["kind"] == "non-gathering" and cert["model"]["scheduler"] == "round-robin"
    assert cells["gather-r2-v1"]["verdict"] == "gathers on everything tried"
    assert cells["gather-r2-v1"]["batch"]["outcomes"] == {"gathered": 2}
    # the paper's certificate against gather-r2: it gathers there
    (replay,) = rep["replays"]
    assert replay["against"] == "gather-r2-v1" and replay["outcome"] == "gathers"
    md = (out / "verdicts.md").read_text()
    assert "| `gather-r2-v1` | none: survives everything tried (1 models: " in md
    assert f"{cells['gather-r2-v1']['searches'][0]['states']:,} states searched exhaustively" in md
    assert "gatherlab compare --algorithms dieudonne-petit,gather-r2" in md


def test_the_async_rungs(run, tmp_path):
    from gatherlab.claims.certify_async import check_async

    out = tmp_path / "a"
    code, text = run("compare", "--algorithms", "dieudonne-petit", "--n", "3", "--runs", "1", "--schedulers",
                     "1-async", "--async-n", "3", "--max-states", "400", "--seed", "1", "--out", str(out))
    assert code == 0, text
    (row,) = json.loads((out / "verdicts.json").read_text())["rows"]
    assert row["model"] == "1-ASYNC, non-rigid moves, any frames, strong multiplicity"
    # the exhaustive search of the rung first (its volume stated), then the hunt's episodes
    assert row["searches"][0]["words"].startswith("n = 3: every start") and "1-ASYNC lc-atomic" in \
        row["searches"][0]["words"] and row["searches"][0]["states"] >= 400
    assert row["verdict"] == "fails" and row["broken"] == "Lemma cas1"
    assert check_async(json.loads((out / row["certificate"]).read_text())).startswith("valid")
    assert "fails (Lemma cas1): [certificate]" in (out / "verdicts.md").read_text()


def test_compare_refuses_what_it_cannot_do(run, tmp_path):
    for args, message in [(["--algorithms", "nope"], "unknown algorithm"),
                          (["--algorithms", "gather-r2", "--schedulers", "asynchronous"], "--schedulers takes"),
                          (["--algorithms", "gather-r2", "--runs", "-1"], "--runs must be"),
                          (["--algorithms", "gather-r2,gather-r2"], "twice")]:
        code, text = run("compare", *args, "--out", str(tmp_path / "x"))
        assert code == 2 and message in text and text.count("\n") == 1, text


def test_compare_checks_its_options_in_one_line(run, tmp_path):
    afile = tmp_path / "afile"
    afile.write_text("x")
    tiny = ["--algorithms", "gather-r2", "--n", "3", "--runs", "1", "--schedulers", "fsync", "--movements", "rigid",
            "--frames", "global"]
    for args, message in [(["--out", str(afile)], "--out: cannot write to folder"),
                          (["--out", "/proc/nope"], "--out: cannot write to folder"),
                          (["--out", ""], "--out: give a folder"),
                          (["--systematic-n", "4", "--out", str(tmp_path / "v")], "--systematic-n takes odd"),
                          (["--async-n", "3-5", "--out", str(tmp_path / "v")], "--async-n takes odd"),
                          (["--systematic-n", "0", "--out", str(tmp_path / "v")], "--systematic-n: the hunt needs"),
                          (["--multiplicities", "weak", "--out", str(tmp_path / "v")], "no model of the lattice"),
                          (["--n", "5-3", "--out", str(tmp_path / "v")], "the range 5-3 is empty")]:
        code, text = run("compare", *tiny, *args)
        assert code == 2 and message in text and text.count("\n") == 1, (args, text)


def test_the_verdict_table_takes_luminous_robots(tmp_path, monkeypatch):
    """Luminous robots are compared in their own models (two robots: SSYNC as
    instants, 1-ASYNC and ASYNC, rigid and not): the broken variant fails from
    SSYNC on, the algorithm survives what was tried; an algorithm of limited
    visibility is refused in one line."""
    import pytest

    from gatherlab.errors import GatherlabError
    from gatherlab.search import compare
    from gatherlab.search.compare import Compare

    monkeypatch.setattr(compare, "SPLIT_EPISODES", 300)  # the broken variant loops at once; the table's 3,000 elsewhere
    rep = Compare(["viglietta-3", "viglietta-3-halfway", "sec-centre"], ns="3", systematic_ns="3", runs=1, seed=0,
                  schedulers=("fsync", "ssync", "async"), movements=("rigid",), frames=("random",),
                  multiplicities=("strong",), out=tmp_path).run()
    assert not [r for r in rep["replays"] if r["against"].startswith("viglietta")]
    rep["rows"] = [r for r in rep["rows"] if r["algorithm"].startswith("viglietta")]
    rows = {(r["algorithm"], r["model"]): r["verdict"] for r in rep["rows"]}
    # FSYNC, SSYNC, ASYNC, ASYNC with strict Look-Compute and with split Compute (both kept with async), rigid:
    # the filters apply
    assert len(rows) == 10
    split = "ASYNC with split Compute (full), rigid moves, any frames, strong multiplicity"
    assert rows[("viglietta-3-halfway-v1", split)] != "gathers on everything tried"
    assert rows[("viglietta-3-halfway-v1", "SSYNC, rigid moves, any frames, strong multiplicity")] != \
        "gathers on everything tried"
    assert rows[("viglietta-3-halfway-v1", "ASYNC, rigid moves, any frames, strong multiplicity")] != \
        "gathers on everything tried"
    assert all(v == "gathers on everything tried" for (a, _), v in rows.items() if a == "viglietta-3-v1")
    with pytest.raises(GatherlabError, match="no model of the lattice is kept"):
        Compare(["ando"], ns="3", systematic_ns="3", runs=1, schedulers=("fsync",))


def test_the_verdict_table_takes_limited_visibility(tmp_path):
    """Algorithms of limited visibility are compared in their own models (V = 1):
    Ando et al.'s algorithm (float only: float runs) keeps connectivity on what
    was tried, its broken variant (exact: the hunt) fails with a certificate the
    certifier accepts, and neither is replayed against algorithms that see all."""
    from gatherlab.claims.certify import certify_file
    from gatherlab.search.compare import Compare, markdown

    rep = Compare(["ando", "ando-overshoot", "gather-r2"], ns="3", systematic_ns="3", runs=1, seed=0, visibility_ns="3",
                  schedulers=("ssync",), movements=("rigid",), frames=("random",), multiplicities=("strong",),
                  out=tmp_path).run()
    rows = {(r["algorithm"], r["model"]): r for r in rep["rows"]}
    model = "SSYNC, rigid moves, any frames, limited visibility V = 1"
    ando, broken = rows[("ando-v1", model)], rows[("ando-overshoot-v1", model)]
    assert ando["verdict"] == "keeps connectivity on everything tried"
    assert "100 float runs from the hunt's start shapes" in ando["searches"][0]["words"]
    assert broken["verdict"] == "fails" and broken["broken"] == "connectivity"
    ok, words = certify_file(tmp_path / broken["certificate"])
    assert ok and "connectivity broken" in words
    assert not [r for r in rep["replays"] if r["against"].startswith("ando")]
    table = markdown(rep, "gatherlab compare ...")
    assert "| `ando-v1` | none: survives everything tried (1 models: 101 random runs; each model's volume below) |" \
        in table


def test_ando_s_asynchronous_break_is_in_the_table_with_a_run_that_plays_it_again(tmp_path):
    """In ASYNC the stale-view search finds Ando et al.'s connectivity break (n = 5, float arithmetic): the
    cell says so, links the run's spec, and `gatherlab run --spec` on it breaks connectivity again."""
    import subprocess
    import sys

    from gatherlab.search.compare import Compare, markdown

    rep = Compare(["ando"], ns="3", systematic_ns="3", runs=1, seed=0, visibility_ns="3-5", schedulers=("async",),
                  movements=("non-rigid",), frames=("random",), multiplicities=("strong",), out=tmp_path).run()
    (row,) = rep["rows"]
    assert row["verdict"] == "fails in a float run" and row["broken"] == "connectivity"
    assert row["float_run"]["n"] == 5 and row["run"].startswith("verdicts/runs/ando-v1--async-")
    assert [s["stale"] for s in row["searches"]][:2] == [10, 40]
    table = markdown(rep, "gatherlab compare ...")
    assert f"[run]({row['run']})" in table and "stale-view search of each n of 3..5" in table
    p = subprocess.run([sys.executable, "-m", "gatherlab", "run", "--spec", str(tmp_path / row["run"])],
                       capture_output=True, text=True)
    assert p.returncode == 1 and "claim failed: connectivity" in p.stdout, p.stdout + p.stderr


def test_every_committed_verdict_certificate_is_valid():
    """The certificates docs/verdicts.md links to pass the certifier (SSYNC and ASYNC alike)."""
    import glob

    from gatherlab.claims.certify import certify_file
    files = sorted(glob.glob(str(Path(__file__).resolve().parents[2] / "docs" / "verdicts" / "*.json")))
    assert len(files) > 100
    for f in files:
        ok, words = certify_file(f)
        assert ok and words.startswith("valid"), (f, words)


def test_the_table_is_the_same_with_any_number_of_jobs(tmp_path):
    """Cells run anywhere, rows in order: one job or two give the same table (the
    exhaustive ASYNC rung's volume and certificate included)."""
    from gatherlab.search.compare import Compare

    kw = dict(ns="3", systematic_ns="3", runs=1, seed=0, schedulers=("round-robin", "async"), movements=("rigid",
              "non-rigid"), frames=("random",), multiplicities=("strong",), max_states=300, async_ns="3")
    one = Compare(["dieudonne-petit", "viglietta-2"], out=tmp_path / "one", jobs=1, **kw).run()
    two = Compare(["dieudonne-petit", "viglietta-2"], out=tmp_path / "two", jobs=2, **kw).run()
    one.pop("seconds"), two.pop("seconds")
    assert one == two
    async_rows = [r for r in one["rows"] if "ASYNC" in r["model"]]
    assert async_rows and all("states" in r["searches"][0] for r in async_rows)
    for r in one["rows"]:
        if "certificate" in r:
            assert (tmp_path / "one" / r["certificate"]).read_text() == (tmp_path / "two" / r["certificate"]).read_text()


def test_the_verdict_table_takes_the_new_families(tmp_path):
    """Stand-Up in its four crash models (kept by --schedulers: FSYNC here) survives
    both rows of its proved model, with and without a crash; the Weber point is
    searched by float runs and never replayed against (exact replays); the line
    algorithm from starts on a line; a luminous algorithm in FSYNC by the exhaustive
    search alone, its loop certified; the headline counts each one's proved rows."""
    from gatherlab.claims.certify_async import check_async
    from gatherlab.search.compare import FLOAT_RUNS, Compare, markdown

    rep = Compare(["standup", "weber", "gather-line", "3ext-nonqss", "dieudonne-petit"], ns="3", systematic_ns="3",
                  runs=1, seed=0, async_ns="3", schedulers=("fsync",), movements=("rigid", "non-rigid"),
                  frames=("global", "random"), multiplicities=("strong",), out=tmp_path, jobs=2).run()
    rows = {(r["algorithm"], r["model"]): r for r in rep["rows"]}
    crash = rows[("standup-v1", "FSYNC, non-rigid moves, fixed frames, no multiplicity detection, one crash at one "
                                "location")]
    calm = rows[("standup-v1", "FSYNC, non-rigid moves, fixed frames, no multiplicity detection, no crash")]
    assert len([r for r in rep["rows"] if r["algorithm"] == "standup-v1"]) == 2
    assert crash["proved"] and calm["proved"] and crash["verdict"] == calm["verdict"] == "gathers on everything tried"
    assert crash["searches"][0]["runs"] == 100 and "one robot crashed" in crash["searches"][0]["words"]
    assert calm["searches"][0]["states"] > 0 and crash["batch"]["outcomes"] == {"gathered": 1}
    weber = [r for r in rep["rows"] if r["algorithm"] == "weber-v1"]
    assert len(weber) == 4 and all(r["proved"] and r["verdict"] == "gathers on everything tried" for r in weber)
    assert all(s["runs"] == FLOAT_RUNS and "float runs" in s["words"] for r in weber for s in r["searches"])
    line = rows[("gather-line-v1", "FSYNC, rigid moves, global frames, strong multiplicity")]
    assert line["verdict"] == "gathers on everything tried" and "of one line" in line["searches"][0]["words"]
    lit = rows[("3ext-nonqss-v1", "FSYNC, rigid moves, any frames, strong multiplicity")]
    assert len(lit["searches"]) == 1 and "FSYNC instant" in lit["searches"][0]["short"]  # no episodes in FSYNC
    assert lit["verdict"] != "gathers on everything tried" and not lit["proved"]  # spin-light: fails in FSYNC
    assert check_async(json.loads((tmp_path / lit["certificate"]).read_text())).startswith("valid")
    assert not [r for r in rep["replays"] if r["against"] in ("weber-v1", "gather-line-v1")]
    md = markdown(rep, "gatherlab compare ...")
    head = {line.split(" | ")[0]: line for line in md.splitlines() if line.startswith("| `")}
    assert head["| `standup-v1`"].endswith("| survives all 2 of its rows |")
    assert head["| `3ext-nonqss-v1`"].endswith("| no row of the table |")  # its proof is lc-strict ASYNC
    assert head["| `dieudonne-petit-v1`"].endswith("| survives all 4 of its rows |")  # FSYNC alone here
    assert "the positive controls" in md and "`standup-v1`, `weber-v1`, `gather-line-v1`" in md
    assert "FSYNC, non-rigid moves, fixed frames, no multiplicity detection, no crash (*its proved model*)" in md


def test_a_crash_tolerant_algorithm_that_never_moves_fails_in_its_crash_model(tmp_path):
    """Quality: a tolerant plugin that stays where it is is found out in every crash
    model — by a certified loop without a crash, by a run that never moves with one
    (reported with its spec, which `gatherlab run --spec` plays again)."""
    import subprocess
    import sys

    from gatherlab.search.compare import Compare, markdown

    plugin = tmp_path / "stay.py"
    plugin.write_text('def stay(view, kernel):\n    """Stay."""\n    return (0, 0)\n\n\n'
                      'stay.requires = "none"\nstay.tolerates = ("one-location",)\nstay.frame_invariant = True\n')
    rep = Compare([f"{plugin}:stay"], ns="3", systematic_ns="3", runs=1, seed=0, async_ns="3", schedulers=("fsync",),
                  out=tmp_path / "v").run()
    rows = {r["model"].rsplit(", ", 1)[1]: r for r in rep["rows"]}
    assert rows["no crash"]["verdict"] == "fails" and rows["no crash"]["certificate"]
    bad = rows["one crash at one location"]
    assert bad["verdict"] == "fails in an exact run" and bad["broken"] == "does not gather"
    md = markdown(rep, "gatherlab compare ...")
    assert f"fails in an exact run (cycle detected, n = 3; a run, not a loop: no certificate): [run]({bad['run']})" in md
    p = subprocess.run([sys.executable, "-m", "gatherlab", "run", "--spec", str(tmp_path / "v" / bad["run"]), "--trust"],
                       capture_output=True, text=True, cwd=tmp_path)
    assert "cycle detected" in p.stdout, p.stdout + p.stderr
