"""Quality: the ASYNC hunt finds a broken closure where there is one, its
certificates are checked by the certifier's own replay, and tampered ones are
rejected; budgets in episodes, never seconds."""
import copy
import json
from fractions import Fraction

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
    rep = AsyncHunt("gather-r2", [3], episodes=20, seed=2, k=1).run()
    assert not rep["found"] and rep["claims"] == ["closure", "non-gathering"]
    assert rep["words"][0].startswith("n = 3: 20 random ASYNC episodes (lc-atomic) of at most 400 events")
    assert "k = 1, non-rigid moves" in rep["words"][0]
    assert rep["words"][0].endswith("closure, loops up to similarity watched: nothing broken (nothing is claimed "
                                    "beyond these episodes)")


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


@pytest.fixture(scope="module")
def gather_r2_loop():
    return AsyncHunt("gather-r2", [3], episodes=100, seed=0).run()["found"]["non-gathering-n3"]


def test_correct_in_ssync_loops_in_async(gather_r2_loop):
    """gather-r2 is proved in SSYNC (Pactole, Coq) and nothing breaks it in the
    SSYNC search (every start of [-1, 1]² for n = 3, every activation set and stop
    kind to depth 2); in ASYNC the hunt finds a loop: a robot seen mid-path
    shifts the SEC's centre, the middle robot follows it, and the stale robot's
    move ends where the next triangle needs it."""
    from gatherlab.search.systematic import Adversary, Systematic

    ssync = Systematic("gather-r2", 3, Adversary(stops="all"), box=1, depth=2).run()
    assert "non-gathering" not in ssync["found"] and ssync["volume"]["complete_depth"] == 2
    cert = gather_r2_loop
    said = check_async(cert)
    assert said.startswith("valid: a fair ASYNC loop") and "never gathers" in said
    # an ASYNC loop, not an SSYNC one: a robot looks while another is part-way on its path
    moving, mid_path_look = {}, False
    for ev in cert["events"]:
        if "look" in ev:
            mid_path_look |= any(done not in ("0", "1") for done in moving.values())
            moving[ev["look"]] = "0"
        elif ev["end"]:
            moving.pop(ev["move"], None)
        else:
            moving[ev["move"]] = ev["to"]
    assert mid_path_look


def _moving_ends(cert):
    """The events at which a robot's move ends away from where it looked."""
    from gatherlab.algorithms.base import get_algorithm
    from gatherlab.engine.asynchrony import AsyncState, look, move
    from gatherlab.geometry.kernel import ExactKernel
    from gatherlab.model.configuration import Configuration
    from gatherlab.search.adversary import make_frame

    k, alg = ExactKernel(), get_algorithm(cert["algorithm"])
    st = AsyncState.start(Configuration(tuple((Fraction(x), Fraction(y)) for x, y in cert["initial"])))
    out = []
    for i, e in enumerate(cert["events"]):
        if "look" in e:
            f, r = e["frame"], e["look"]
            frame = make_frame(st.config.positions[r], (Fraction(f["cos"]), Fraction(f["sin"]), f["mirror"]))
            st = look(st, r, frame, alg, k, "strong")
        else:
            ph = st.robots[e["move"]]
            if e["end"] and ph.origin != ph.target:
                out.append(i)
            st = move(st, e["move"], Fraction(e["to"]), e["end"], Fraction(1, 64), k)
    return out


def _tampered_loop(cert, how):
    c = copy.deepcopy(cert)
    L = c["loop_start"]
    if how == "similarity":
        c["similarity"]["w"][0] = str(Fraction(c["similarity"]["w"][0]) + 1)
    elif how == "permutation":
        c["permutation"] = c["permutation"][1:] + c["permutation"][:1]
    elif how == "unfair":  # the loop cut before its last robot's cycle ends
        last = max(i for i, e in enumerate(c["events"]) if "move" in e and e["end"])
        del c["events"][last:]
    elif how == "chirality":
        c["model"]["frames"] = "chirality"
        c["similarity"]["reflect"] = True
    elif how == "fixed":
        c["model"]["frames"] = "fixed"
    elif how == "loop_start":
        c["loop_start"] = len(c["events"])
    elif how == "k_fair":  # the loop's schedule is not 1-fair
        c["model"]["k_fair"] = 1
    elif how == "k":
        c["model"]["k"] = 1
    elif how == "shrinking-stop":  # a move of the loop ends part-way, beyond σ, while the loop shrinks
        i = next(i for i in _moving_ends(c) if i >= L)
        c["events"][i]["to"] = "99/100"
    return c


@pytest.mark.parametrize("how, message", [
    ("similarity", "the similarity maps robot"), ("permutation", "the similarity maps robot|not mapped"),
    ("unfair", "ends no cycle in the loop|the similarity maps|is idle at the loop|under way at the loop"),
    ("chirality", "mirrored frame|reflects"), ("fixed", "not certified under fixed frames|another frame"),
    ("loop_start", "loop_start must be the index"), ("k_fair", "more than k_fair = 1 times between two Looks"),
    ("k", "more than k = 1 times during robot"), ("shrinking-stop", "ends part-way; the loop shrinks")])
def test_tampered_loops_are_rejected(gather_r2_loop, how, message):
    with pytest.raises(Invalid, match=message):
        check_async(_tampered_loop(gather_r2_loop, how))


def test_every_ssync_loop_of_the_findings_is_an_async_loop():
    """Every SSYNC counterexample is an ASYNC one: each non-gathering certificate
    in docs/certificates, played as 1-ASYNC events, is a valid ASYNC loop; a loop
    under one global frame is refused by name (the ASYNC check composes each
    robot's frame with the similarity, which a global frame does not allow)."""
    import glob

    from gatherlab.claims.certificate import Certificate, CertificateFormatError

    files = [f for f in sorted(glob.glob("docs/certificates/*.json"))
             if json.load(open(f)).get("kind") == "non-gathering"]
    assert len(files) >= 10
    turned = 0
    for f in files:
        cert = Certificate.load(f)
        if cert.model.frames in ("fixed", "global"):
            with pytest.raises(CertificateFormatError, match=f"under {cert.model.frames} frames"):
                cert.as_async()
            continue
        turned += 1
        a = cert.as_async().to_dict()
        assert a["model"]["k"] == 1
        assert check_async(a).startswith("valid: a fair ASYNC loop"), f
    assert turned >= 10


@pytest.mark.parametrize("change, message", [
    ({"model": {"frames": "Fixed"}}, "model.frames must be one of"),
    ({"model": {"frames": "chirality "}}, "model.frames must be one of"),
    ({"model": {"movement": "Rigid"}}, "model.movement must be one of"),
    ({"model": {"multiplicity": "bogus"}}, "model.multiplicity must be one of"),
    ({"model": {"multiplicity": "none"}}, "needs strong multiplicity"),
    ({"similarity": {"z": ["1e-999999999", "0"], "w": ["0", "0"]}}, "exponent"),
    ({"events": [{"look": 1}, {"move": 1, "to": "1e-999999999", "end": False}]}, "exponent"),
    ({"permutation": ["x", 0, 1]}, "permutation must be a permutation"),
    ({"permutation": [0.0, 1, 2]}, "permutation must be a permutation"),
    ({"permutation": [0, 1, 2, "x"]}, "permutation must be a permutation"),
    ({"algorithm": 5}, "algorithm must be an algorithm id")])
def test_malformed_loop_certificates_are_invalid_at_once(gather_r2_loop, change, message):
    """A misspelled model never falls through to a weaker one; numbers too large
    to convert are refused before conversion; odd fields are invalid, never a
    traceback."""
    c = copy.deepcopy(gather_r2_loop)
    for key, value in change.items():
        if key == "model":
            c["model"].update(value)
        else:
            c[key] = value
    with pytest.raises(Invalid, match=message):
        check_async(c)


def test_certify_as_async_refuses_what_it_cannot_convert(tmp_path, capsys):
    from gatherlab.cli import main

    # a valid loop under one global frame (the unrolled homothety), refused by name
    f = "docs/certificates/dieudonne-petit-global--non-gathering-n3.json"
    for args, message in [([f, "--as-async", str(tmp_path / "a.json")], "not turned into an ASYNC certificate"),
                          (["docs/certificates/async/gather-r2-non-gathering-n3.json", "--as-async",
                            str(tmp_path / "b.json")], "this one is ASYNC already"),
                          (["docs/certificates/dieudonne-petit-right-isosceles-n3.json", "--as-async",
                            str(tmp_path / "c.json"), "--against", "gather-r2"], "--as-async and --against"),
                          (["docs/certificates/async/gather-r2-non-gathering-n3.json", "--plot",
                            str(tmp_path / "p.png")], "does not draw ASYNC certificates")]:
        with pytest.raises(SystemExit) as e:
            main(["certify", *args])
        err = capsys.readouterr().err
        assert e.value.code == 2 and err.count("\n") == 1 and message in err, err
