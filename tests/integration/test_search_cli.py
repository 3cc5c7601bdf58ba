"""The search's commands as a user types them: the default hunt finds the n = 3
loop from any seed, non-rigid and rigid alike; certify --against; hunt --from."""
import json
from pathlib import Path

import pytest

from gatherlab.cli import main
from gatherlab.search.hunt import certificate_starts
from gatherlab.search.systematic import identity_key

DOCS = Path(__file__).resolve().parents[2] / "docs" / "certificates"


def run(capsys, *argv):
    with pytest.raises(SystemExit) as e:
        main(list(argv))
    out = capsys.readouterr()
    return e.value.code, out.out, out.err


@pytest.mark.slow
@pytest.mark.parametrize("seed, movement", [(0, "non-rigid"), (5, "non-rigid"), (6, "non-rigid"), (5, "rigid")])
def test_the_default_hunt_finds_the_n3_loop_from_any_seed(capsys, tmp_path, seed, movement):
    code, out, _ = run(capsys, "hunt", "--n", "3", "--seed", str(seed), "--movement", movement,
                       "--episodes", "1", "--out", str(tmp_path), "--json", "--jobs", "1")
    rep = json.loads(out)
    assert code == 0 and rep["claims"]["theorem"]["status"] == "broken"
    assert rep["systematic"][0]["found"] == ["non-gathering"]
    code, out, _ = run(capsys, "certify", str(tmp_path / "non-gathering-n3.json"))
    assert code == 0 and out.startswith("valid: a fair loop")


@pytest.mark.parametrize("algorithm, expected, outcome", [
    ("dp-halfway", "makes the same moves as dieudonne-petit-v1 here: the same loop, from instant 1", "same loop"),
    ("gather-r2", "gathers at instant 3 on this schedule", "gathers"),
    # held to closure only (not to Algorithm 1's lemmas): it converges on this schedule
    ("centroid", "neither gathers, nor loops, nor breaks a claim in the 91 instants played", "undecided"),
])
def test_certify_against_another_algorithm(capsys, algorithm, expected, outcome):
    cert = str(DOCS / "dieudonne-petit-right-isosceles-n3.json")
    code, out, _ = run(capsys, "certify", cert, "--against", algorithm)
    assert code == 0 and expected in out
    code, out, _ = run(capsys, "certify", cert, "--against", algorithm, "--json")
    ans = json.loads(out)
    assert ans["algorithm"].startswith(algorithm) and ans["outcome"] == outcome


def test_each_algorithm_is_held_to_its_own_claims():
    from gatherlab.algorithms import get_algorithm
    from gatherlab.claims.monitors import SAFETY
    from gatherlab.search.against import against, claims_of

    assert claims_of(get_algorithm("dieudonne-petit-repaired")) == SAFETY == claims_of(get_algorithm("dp-restless"))
    assert set(claims_of(get_algorithm("gather-r2"))) == {"closure"}
    # held to Algorithm 1's lemmas, the centroid breaks Lemma truc on the paper's loop
    cert = json.loads((DOCS / "dieudonne-petit-right-isosceles-n3.json").read_text())
    assert against(cert, "centroid", claims=SAFETY)["claim"] == "truc"


def test_certify_against_says_when_the_other_algorithm_gathers_or_loops_on_its_own(capsys):
    code, out, _ = run(capsys, "certify", str(DOCS / "dp-halfway--non-gathering-n3.json"), "--against",
                       "dieudonne-petit", "--json")
    ans = json.loads(out)
    assert code == 0 and ans["outcome"] == "gathers" and ans["instant"] == 1
    # the paper's loop against "every robot to the SEC centre": with no two robots on a point
    # and none inside the SEC, that is Algorithm 1's move too
    code, out, _ = run(capsys, "certify", str(DOCS / "dieudonne-petit-rigid--non-gathering-n3.json"),
                       "--against", "sec-centre", "--json")
    assert json.loads(out)["outcome"] == "same loop"


def test_certify_against_refuses_what_it_cannot_do(capsys, tmp_path):
    cert = str(DOCS / "dieudonne-petit-right-isosceles-n3.json")
    code, _, err = run(capsys, "certify", cert, "--against", "no-such-algorithm")
    assert code == 2 and "unknown algorithm" in err
    code, _, err = run(capsys, "certify", cert, "--against", "centroid", "--passes", "0")
    assert code == 2 and "--passes must be >= 1" in err
    bad = json.loads(Path(cert).read_text())
    bad["steps"][1]["stops"]["1"] = "1/2"
    (tmp_path / "bad.json").write_text(json.dumps(bad))
    code, _, err = run(capsys, "certify", str(tmp_path / "bad.json"), "--against", "centroid")
    assert code == 2 and "is not a valid certificate" in err


def test_hunt_from_a_folder_of_certificates(capsys, tmp_path):
    code, out, _ = run(capsys, "hunt", "--algorithm", "dp-halfway", "--n", "3", "--from", str(DOCS), "--systematic",
                       "--box", "1", "--depth", "2", "--jobs", "1", "--out", str(tmp_path / "h"), "--json")
    rep = json.loads(out)
    # (the n = 3 certificates of docs/, one start per class up to similarity)
    classes = {identity_key(pos, None, "similarity") for _, pos in certificate_starts(DOCS)[3] if len(set(pos)) > 1}
    assert code == 0 and f"the starts of {len(classes)} certificate(s) first" in rep["systematic"][0]["words"]
    cert = json.loads((tmp_path / "h" / "non-gathering-n3.json").read_text())
    assert cert["start_shape"].startswith("the start of ")
    code, _, err = run(capsys, "hunt", "--n", "3", "--from", str(tmp_path / "nowhere"), "--episodes", "1")
    assert code == 2 and "--from" in err and "not a folder" in err


def test_a_circle_of_starts(capsys, tmp_path):
    code, out, _ = run(capsys, "hunt", "--n", "3", "--systematic", "--starts", "circle:2", "--depth", "2",
                       "--jobs", "1", "--out", str(tmp_path / "h"), "--json")
    words = json.loads(out)["systematic"][0]["words"]
    assert code == 0 and "every start on the 4 integer points of the circle x² + y² = 2 and its centre" in words
    code, _, err = run(capsys, "hunt", "--n", "3", "--systematic", "--starts", "circle:7", "--jobs", "1")
    assert code == 2 and err.strip().count("\n") == 0 and "x² + y² = 7 has no integer points" in err
