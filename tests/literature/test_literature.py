"""The conformance suite of published results: every case of
``gatherlab/literature/cases`` passes, and the checks can fail."""
import copy
import json

import pytest

from gatherlab.errors import GatherlabError
from gatherlab.literature import CHECKS, case_files, load_case, load_cases, run_case

CASES = load_cases()


@pytest.mark.parametrize("case", CASES, ids=[c["id"] for c in CASES])
def test_published_result(case):
    r = run_case(case)
    assert r.ok, f"{r.id}: expected {r.expected}; observed {r.observed} ({r.source})"


def test_the_suite_covers_what_it_must():
    ids = {c["id"] for c in CASES}
    assert {"bivalent-no-algorithm-gathers", "gather-r2-right-isosceles-round-robin",
            "weighted-centre-of-gravity-fsync-gathers", "centre-of-gravity-two-robots-round-robin-loop",
            "dieudonne-petit-right-isosceles-n3", "dieudonne-petit-right-isosceles-n9",
            "dieudonne-petit-right-isosceles-n15"} <= ids
    assert all(c["source"] and c["statement"] for c in CASES)
    assert {c["check"] for c in CASES} == set(CHECKS)


def _case(case_id):
    return copy.deepcopy(next(c for c in CASES if c["id"] == case_id))


def test_a_wrong_expectation_fails():
    # the paper's algorithm on the loop's start: it does not gather there
    case = _case("gather-r2-right-isosceles-round-robin")
    case["algorithm"] = "dieudonne-petit"
    case["options"]["max_instants"] = 60
    assert not run_case(case).ok
    cert = _case("dieudonne-petit-right-isosceles-n3")
    cert["certificate"]["steps"][0]["active"] = [1]
    assert not run_case(cert).ok
    hunt = _case("centre-of-gravity-two-robots-round-robin-loop")
    hunt["algorithm"], hunt["n"] = "gather-r2", 3  # gather-r2 gathers there: nothing to find
    assert not run_case(hunt).ok
    conv = _case("centre-of-gravity-two-robots-round-robin-converges")
    conv["options"]["scheduler"] = "fsync"  # both reach the midpoint at once: gathered
    assert not run_case(conv).ok


def test_fixtures_are_checked(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"format": "gatherlab-literature-1", "id": "x"}))
    with pytest.raises(GatherlabError, match="missing field 'version'"):
        load_case(bad)
    bad.write_text("{")
    with pytest.raises(GatherlabError, match="not a literature case"):
        load_case(bad)
    assert len(case_files()) == len(CASES)


def test_the_command(capsys):
    from gatherlab.cli import main

    def go(*argv):
        with pytest.raises(SystemExit) as e:
            main(list(argv))
        out = capsys.readouterr()
        return e.value.code, out.out, out.err

    code, out, _ = go("literature", "--case", "right-isosceles")
    assert code == 0 and out.splitlines()[0].startswith("| case | result |") and "4 of 4 cases pass" in out
    code, out, _ = go("literature", "--case", "gather-r2", "--json")
    rows = json.loads(out)
    assert code == 0 and {r["id"] for r in rows} == {"gather-r2-random-starts v1", "gather-r2-right-isosceles-round-robin v1"}
    assert all(r["ok"] and r["source"] for r in rows)
    code, _, err = go("literature", "--case", "no-such-case")
    assert code == 2 and "no literature case" in err and err.count("\n") == 1
