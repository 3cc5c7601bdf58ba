"""Quality: the ASYNC hunt finds a broken closure where there is one, its
certificates are checked by the certifier's own replay, and tampered ones are
rejected; budgets in episodes, never seconds."""
import copy
import json

import pytest

from gatherlab.claims.certify import Invalid
from gatherlab.claims.certify_async import check_async
from gatherlab.search.async_hunt import AsyncHunt


@pytest.fixture(scope="module")
def restless():
    return AsyncHunt("dp-restless", [3, 4], episodes=40, seed=1).run()


def test_the_hunt_finds_a_broken_closure(restless):
    assert {"closure-n3", "closure-n4"} <= set(restless["found"])
    cert = restless["found"]["closure-n3"]
    assert check_async(cert).startswith("valid") and cert["claim"] == "closure"
    assert all("closure" in v["found"] for v in restless["volume"])
    # the same seed and episode count: the same certificates
    again = AsyncHunt("dp-restless", [3, 4], episodes=40, seed=1).run()
    assert json.dumps(again["found"], sort_keys=True) == json.dumps(restless["found"], sort_keys=True)


def test_a_negative_answer_states_its_volume():
    rep = AsyncHunt("gather-r2", [3], episodes=20, seed=2).run()
    assert not rep["found"] and rep["claims"] == ["closure"]
    assert rep["words"][0].startswith("n = 3: 20 random ASYNC episodes of at most 400 events")
    assert rep["words"][0].endswith("closure watched: nothing broken (nothing is claimed beyond these episodes)")


def test_what_holds_in_ssync_breaks_in_async():
    """Algorithm 1's Lemma cas1 holds in the SSYNC search, every start of [-1, 1]² for
    n = 3, every activation set, to depth 3; in ASYNC a robot that looked before
    its point became the unique maximal one leaves it on its old snapshot."""
    from gatherlab.search.systematic import Adversary, Systematic

    ssync = Systematic("dieudonne-petit", 3, Adversary(stops="full"), box=1, depth=3).run()
    assert "cas1" not in ssync["found"] and ssync["volume"]["complete_depth"] == 3
    rep = AsyncHunt("dieudonne-petit", [3], episodes=100, seed=1).run()
    cert = rep["found"]["cas1-n3"]
    assert check_async(cert).startswith("valid") and "Lemma cas1 broken" in check_async(cert)


def _tampered(cert, how):
    c = copy.deepcopy(cert)
    looks = [i for i, e in enumerate(c["events"]) if "look" in e]
    if how == "order":  # a move before its look
        c["events"].insert(0, {"move": c["events"][looks[0]]["look"], "to": "1", "end": True})
        c["instant"] += 1
    elif how == "chirality":
        c["model"]["frames"] = "chirality"
        c["events"][looks[0]]["frame"]["mirror"] = True
    elif how == "backwards":  # half-way, then back to a quarter
        r = c["events"][looks[0]]["look"]
        c["events"][looks[0] + 1:looks[0] + 1] = [{"move": r, "to": "1/2", "end": False},
                                                  {"move": r, "to": "1/4", "end": False}]
        c["instant"] += 2
    elif how == "start":
        c["initial"][0] = ["100", "100"]
    elif how == "sigma":
        c["model"]["sigma"] = ["1000"] * c["n"]
    elif how == "instant":
        c["instant"] -= 1
    return c


@pytest.mark.parametrize("how, message", [("order", "moves before it looked"), ("chirality", "mirrored frame"),
                                          ("backwards", "must move forward"),
                                          ("start", "closure is not broken|moves before|looks while"),
                                          ("instant", "index of the last event")])
def test_tampered_certificates_are_rejected(restless, how, message):
    with pytest.raises(Invalid, match=message):
        check_async(_tampered(restless["found"]["closure-n3"], how))


def test_the_commands(restless, tmp_path, capsys):
    from gatherlab.cli import main

    def go(*argv):
        with pytest.raises(SystemExit) as e:
            main(list(argv))
        out = capsys.readouterr()
        return e.value.code, out.out, out.err

    code, out, _ = go("hunt", "--timing", "async", "--algorithm", "dp-restless", "--n", "3", "--episodes", "40",
                      "--seed", "1", "--out", str(tmp_path / "h"))
    assert code == 0 and "closure broken (certificate)" in out and "Lemma cas1 watched" in out
    code, out, _ = go("certify", str(tmp_path / "h" / "async-closure-n3.json"))
    assert code == 0 and out.startswith("valid: ") and "closure broken" in out
    bad = _tampered(restless["found"]["closure-n3"], "chirality")
    (tmp_path / "bad.json").write_text(json.dumps(bad))
    code, out, _ = go("certify", str(tmp_path / "bad.json"))
    assert code == 1 and out.startswith("invalid: ")
    for argv, message in [(["--lattice"], "--lattice does not apply to --timing async"),
                          (["--k", "0"], "k (k-ASYNC) must be a whole number >= 1")]:
        code, _, err = go("hunt", "--timing", "async", "--n", "3", *argv)
        assert code == 2 and message in err and err.count("\n") == 1
