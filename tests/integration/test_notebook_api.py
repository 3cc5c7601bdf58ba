"""The Python side of notebooks: short reprs, HTML displays, results as the
sweep's DataFrame, the hunt from Python, the player of a run or a certificate."""
import json
from pathlib import Path

import pytest

import gatherlab
from gatherlab.claims.certify import check
from gatherlab.errors import GatherlabError
from gatherlab.experiments.sweep import Sweep, sweep
from gatherlab.viz.notebook import Player, VerdictTable

ROOT = Path(__file__).resolve().parents[2]


def test_a_result_repr_is_short_whatever_n():
    r = gatherlab.simulate(n=2000, seed=1, scheduler="fsync", movement="rigid")
    assert len(repr(r)) < 200 and repr(r).startswith("RunResult(outcome=")
    assert len(r.to_dict()["final"]) == 2000  # everything is still there


def test_a_result_displays_a_summary_and_its_player():
    r = gatherlab.simulate(n=5, seed=3, scheduler="round-robin", movement="rigid")
    page = r._repr_html_()
    assert "<table>" in page and "gathered" in page and "<iframe" in page and "srcdoc=" in page


def test_simulate_many_gives_the_sweeps_columns(tmp_path):
    rs = gatherlab.simulate_many(range(6), n=5, scheduler="fsync", movement="rigid")
    assert isinstance(rs, list) and len(rs) == 6 and repr(rs) == "Results(6 runs: 6 gathered)"
    df = rs.to_pandas()
    (tmp_path / "s.toml").write_text('seeds = 6\n[fixed]\nn = 5\nscheduler = "fsync"\nmovement = "rigid"\n')
    sweep(Sweep.load(tmp_path / "s.toml"), tmp_path / "out", jobs=1, quiet=True)
    data = gatherlab.read_sweep(tmp_path / "out")
    assert set(df.columns) == set(data.columns)
    ours = df.sort_values("seed")[["seed", "outcome", "instants", "epochs", "key"]].reset_index(drop=True)
    theirs = data.sort_values("seed")[["seed", "outcome", "instants", "epochs", "key"]].reset_index(drop=True)
    assert ours.equals(theirs)  # the same runs, the same keys as the sweep names them
    with pytest.raises(GatherlabError, match="no sweep dataset here"):
        gatherlab.read_sweep(tmp_path)


def test_the_hunt_from_python():
    h = gatherlab.hunt("dieudonne-petit", 3, movement="rigid", search="systematic", seed=0)
    assert h.complete and h.claims["theorem"]["status"] == "broken"
    assert "non-gathering-n3" in h.certificates and check(h.certificates["non-gathering-n3"]).startswith("valid")
    assert h.volume["systematic"] and "states" in h.volume["systematic"][0]
    assert "hunt: dieudonne-petit-v1" in str(h) and "<pre>" in h._repr_html_()
    assert h.certificate("non-gathering-n3").kind == "non-gathering"
    with pytest.raises(GatherlabError, match="no certificate 'nope'"):
        h.certificate("nope")
    with pytest.raises(GatherlabError, match="hunt\\(\\) has no option"):
        gatherlab.hunt("dieudonne-petit", 3, episods=3)


def test_the_player_of_a_certificate(tmp_path):
    cert = json.loads((ROOT / "docs" / "certificates" / "dieudonne-petit-right-isosceles-n3.json").read_text())
    p = gatherlab.player(cert)
    assert isinstance(p, Player) and '<script id="film"' in p.page and "/*FILM*/null" not in p.page
    assert p.save(tmp_path / "p.html").read_text() == p.page
    c = gatherlab.Certificate.from_dict(cert)
    assert "valid: a fair loop" in c._repr_html_()


def test_the_verdict_table_displays_its_headline(tmp_path):
    t = VerdictTable(ROOT / "docs" / "verdicts.json")
    assert "survives everything tried" in t._repr_html_() and len(t.to_pandas()) == len(t.rows)
    (tmp_path / "bad.json").write_text("[]")
    with pytest.raises(GatherlabError, match="not a verdict table"):
        VerdictTable(tmp_path / "bad.json")
