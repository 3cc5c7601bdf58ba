"""Quality: `gatherlab certify` rejects tampered certificates."""
import copy
from fractions import Fraction
import json
from pathlib import Path

import pytest

from gatherlab.claims.certify import Invalid, check
from gatherlab.errors import GatherlabError

DOCS = Path(__file__).resolve().parents[2] / "docs" / "certificates"


@pytest.fixture(scope="module")
def loop_cert():
    """dp-halfway, n = 3: a shrinking loop of full moves that never gathers."""
    cert = {
        "format": "gatherlab-certificate-2", "kind": "non-gathering", "algorithm": "dp-halfway-v1", "n": 3,
        "model": {"scheduler": "fsync", "fairness_bound": 6, "movement": "non-rigid", "sigma": ["1/64"] * 3,
                  "multiplicity": "strong", "frames": "global"},
        "start_shape": "two points", "initial": [["0", "0"], ["0", "0"], ["8", "0"]],
        "steps": [{"active": [0, 1, 2], "stops": {"0": "1", "1": "1", "2": "1"}, "frames": {}}],
        "loop_start": 0, "permutation": [0, 1, 2],
        "similarity": {"z": ["1/2", "0"], "reflect": False, "w": ["0", "0"]}, "scale_squared": "1/4",
        "claims": [],
    }
    assert check(cert).startswith("valid")
    return cert


@pytest.fixture(scope="module")
def iso_loop_cert():
    """A loop at scale 1 with partial stops (legal when repeated), as the random
    hunt found it (seed 1, 150 episodes, before its adversary came to prefer
    whole moves); kept as a file so that the certifier's tests do not depend on
    what the search happens to find."""
    cert = json.loads((Path(__file__).resolve().parents[1] / "data" / "dp-ignore-closest-iso-loop-n5.json")
                      .read_text())
    assert cert["scale_squared"] == "1" and any(v != "1" for s in cert["steps"] for v in s["stops"].values())
    return cert


def tampered(cert, f):
    c = copy.deepcopy(cert)
    f(c)
    return c


def test_rejects_a_changed_stop(loop_cert):
    bad = tampered(loop_cert, lambda c: c["steps"][0]["stops"].update({"2": "1/2"}))
    with pytest.raises(Invalid, match="similarity maps|part-way"):
        check(bad)


def test_rejects_a_stop_short_of_sigma(loop_cert):
    bad = tampered(loop_cert, lambda c: c["steps"][0]["stops"].update({"2": "1/1000"}))
    with pytest.raises(Invalid, match="short of σ"):
        check(bad)


def test_rejects_a_robot_dropped_from_the_loop(loop_cert):
    def drop(c):
        c["steps"][0]["active"] = [0, 2]
        del c["steps"][0]["stops"]["1"]
    with pytest.raises(Invalid, match="robot 1 is never activated in the loop"):
        check(tampered(loop_cert, drop))


def test_rejects_a_wrong_permutation(loop_cert):
    with pytest.raises(Invalid, match="the similarity maps robot"):
        check(tampered(loop_cert, lambda c: c.update(permutation=[2, 1, 0])))
    with pytest.raises(Invalid, match="permutation must be"):
        check(tampered(loop_cert, lambda c: c.update(permutation=[0, 0, 1])))


def test_rejects_a_wrong_similarity(loop_cert):
    with pytest.raises(Invalid, match="similarity maps"):
        check(tampered(loop_cert, lambda c: c["similarity"].update(z=["1/3", "0"])))
    with pytest.raises(Invalid, match="not a similarity"):
        check(tampered(loop_cert, lambda c: c["similarity"].update(z=["0", "0"])))


def test_rejects_partial_stops_in_a_shrinking_loop():
    # dp-halfway again, but the lone robot stops part-way: 1/2 of the way to the
    # midpoint, i.e. a quarter of the way; the configuration is similar (scale
    # 3/4) but the stop cannot be repeated at smaller and smaller scales.
    cert = {"kind": "non-gathering", "algorithm": "dp-halfway", "n": 3,
            "model": {"sigma": ["1/64"] * 3},
            "initial": [["0", "0"], ["0", "0"], ["8", "0"]],
            "steps": [{"active": [0, 1, 2], "stops": {"2": "1/2"}}],
            "loop_start": 0, "permutation": [0, 1, 2],
            "similarity": {"z": ["3/4", "0"], "reflect": False, "w": ["0", "0"]}}
    with pytest.raises(Invalid, match="cannot be repeated"):
        check(cert)


@pytest.mark.slow
def test_isometric_loop_with_partial_stops_is_valid_and_tamper_proof(iso_loop_cert):
    assert check(iso_loop_cert).startswith("valid")
    frames_step = next(i for i, s in enumerate(iso_loop_cert["steps"]) if s["frames"])
    r = next(iter(iso_loop_cert["steps"][frames_step]["frames"]))
    bad = tampered(iso_loop_cert, lambda c: c["steps"][frames_step]["frames"][r].update(cos="1", sin="1"))
    with pytest.raises(Invalid, match="not a similarity frame"):
        check(bad)


def test_rejects_a_gathered_loop():
    cert = {"kind": "non-gathering", "algorithm": "dieudonne-petit", "n": 3, "model": {"sigma": ["1"] * 3},
            "initial": [["1", "1"]] * 3, "steps": [{"active": [0, 1, 2]}], "loop_start": 0,
            "permutation": [0, 1, 2], "similarity": {"z": ["1", "0"], "w": ["0", "0"]}}
    with pytest.raises(Invalid, match="gathered"):
        check(cert)


def test_safety_certificate_is_rechecked():
    # dp-careless-maxp2 at n = 7: MaxP = {(0,0), (6,0)} with 2 robots each; the
    # robot at (3,1)... is not in the way; the one at (1,0) is closest to (0,0)?
    # Build by hand: (4,0) goes to (6,0) through (5,0); stopping on (5,0) makes
    # a third point with 2 robots.
    cert = {"kind": "safety", "claim": "cas2", "instant": 1, "algorithm": "dp-careless-maxp2", "n": 7,
            "model": {"sigma": ["1/64"] * 7},
            "initial": [["0", "0"], ["0", "0"], ["6", "0"], ["6", "0"], ["4", "0"], ["5", "0"], ["0", "5"]],
            "steps": [{"active": [4], "stops": {"4": "1/2"}}]}
    assert check(cert) == "valid: claim cas2 fails at instant 1; dp-careless-maxp2, n = 7"
    # the same trace under the paper's algorithm: robot 4 is blocked, the claim holds
    with pytest.raises(Invalid, match="holds at instant 1"):
        check(tampered(cert, lambda c: c.update(algorithm="dieudonne-petit")))
    with pytest.raises(Invalid, match="holds at instant 1"):
        check(tampered(cert, lambda c: c.update(claim="cas1")))
    # an algorithm this gatherlab does not have cannot be checked: a one-line error (exit 2)
    with pytest.raises(GatherlabError, match="unknown algorithm"):
        check(tampered(cert, lambda c: c.update(algorithm="nope")))
    with pytest.raises(GatherlabError, match="has no version v7"):
        check(tampered(cert, lambda c: c.update(algorithm="dp-careless-maxp2-v7")))


def test_certify_cli_exit_codes(tmp_path, loop_cert, capsys):
    from gatherlab.cli import main
    good = tmp_path / "good.json"
    good.write_text(json.dumps(loop_cert))
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(tampered(loop_cert, lambda c: c.update(permutation=[2, 1, 0]))))
    broken = tmp_path / "broken.json"
    broken.write_text("{nope")
    malformed = tmp_path / "malformed.json"
    malformed.write_text(json.dumps(tampered(loop_cert, lambda c: c["steps"][0].update(active=[]))))
    future = tmp_path / "future.json"
    future.write_text(json.dumps(tampered(loop_cert, lambda c: c.update(algorithm="dp-halfway-v9"))))
    for path, code, text in [(good, 0, "valid"), (bad, 1, "invalid: the similarity maps robot"),
                             (broken, 2, "JSON"), (malformed, 2, "steps/0/active"),
                             (future, 2, "dp-halfway has no version v9")]:
        with pytest.raises(SystemExit) as e:
            main(["certify", str(path)])
        out, err = capsys.readouterr()
        assert e.value.code == code and text in (out + err)
    png = tmp_path / "loop.png"
    with pytest.raises(SystemExit):
        main(["certify", str(good), "--plot", str(png)])
    assert png.read_bytes()[:4] == b"\x89PNG"


def test_fairness_unrolls_by_the_order_of_the_relabelling():
    from gatherlab.claims.certify import _order

    assert _order([1, 2, 0]) == 3 and _order([1, 0, 3, 4, 2]) == 6 and _order(list(range(5))) == 1
    # Landau: an order beyond n³ (n = 47: 120120 > 103823) is computed, not refused
    cycles, start, perm = [3, 5, 7, 11, 13, 8], 0, []
    for c in cycles:
        perm += [start + (i + 1) % c for i in range(c)]
        start += c
    assert len(perm) == 47 and _order(perm) == 120120


def test_the_replay_honours_the_declared_frame_policy():
    """A bivalent certificate (frames turned by 180°, some mirrored) is valid
    under random frames only as far as its frames are allowed."""
    base = json.loads((DOCS / "dieudonne-petit--bivalent-n4.json").read_text())
    assert check(base).startswith("valid")
    turned = tampered(base, lambda c: c["model"].update(frames="global"))
    with pytest.raises(Invalid, match="the model declares global frames"):
        check(turned)
    mirrored = tampered(base, lambda c: (c["model"].update(frames="chirality"),
                                         c["steps"][0]["frames"]["0"].update(mirror=True)))
    with pytest.raises(Invalid, match="mirrored frame, but the model declares common chirality"):
        check(mirrored)
    fixed = tampered(base, lambda c: c["model"].update(frames="fixed"))
    assert check(fixed).startswith("valid")  # one instant: each robot has one frame

    def twice(c):
        c["model"].update(frames="fixed")
        again = copy.deepcopy(c["steps"][0])
        again["frames"]["0"].update(cos="0", sin="1")
        c["steps"].append(again)
    with pytest.raises(Invalid, match="step 1: robot 0 gets another frame than before"):
        check(tampered(base, twice))


def test_the_turning_loop_unrolled_to_a_homothety_is_a_global_frame_loop():
    """The paper's round-robin loop turns by 45° a pass; with every robot in the
    one global frame its eight passes come back to a homothety of the start (scale
    1/4096), which the certifier accepts under global frames (the committed
    docs/certificates/dieudonne-petit-global--non-gathering-n3.json); fewer passes
    turn, and are refused there."""
    from gatherlab.claims.certify import replay
    from gatherlab.geometry.kernel import exact_str
    from gatherlab.geometry.canonical import labelled_similarity

    loop = json.loads((Path(__file__).resolve().parents[1] / "data" / "dp-round-robin-chirality-loop-n3.json")
                      .read_text())
    one = {"cos": "1", "sin": "0", "scale": "1", "mirror": False}
    for passes, valid in ((1, False), (4, False), (8, True)):
        c = copy.deepcopy(loop)
        c["model"]["frames"] = "global"
        c["steps"] = [dict(s, frames={str(r): one for r in s["active"]}) for s in loop["steps"]] * passes
        configs, *_ = replay(c)
        homothety = labelled_similarity(configs[0], [0] * 3, configs[-1], [0] * 3, "homothety")
        assert (homothety is not None) == valid
        if valid:
            (z, reflect, w), perm = homothety
            c["similarity"] = {"z": [exact_str(z[0]), exact_str(z[1])], "reflect": reflect,
                               "w": [exact_str(w[0]), exact_str(w[1])]}
            c["permutation"], c["scale_squared"] = perm, exact_str(z[0] ** 2 + z[1] ** 2)
            assert check(c).startswith("valid: a fair loop of 24 instants") and z == (Fraction(1, 4096), 0)
            committed = json.loads((DOCS / "dieudonne-petit-global--non-gathering-n3.json").read_text())
            assert committed["steps"] == c["steps"] and committed["similarity"] == c["similarity"]
        else:
            c["similarity"]["z"] = ["1/4", "0"]  # (any homothety: the configurations are not homothetic)
            with pytest.raises(Invalid):
                check(c)


def test_a_loop_repeats_only_with_frames_the_model_allows():
    """A loop is repeated by composing every robot's frame with the similarity:
    under a global frame it may translate and scale the configuration, not turn or
    mirror it; under common chirality it may turn it, not mirror it. The paper's
    round-robin loop turns by 45° a pass: valid for disoriented robots and for
    robots of one chirality, refused under a global frame (where the systematic
    search does not find it)."""
    cert = json.loads((Path(__file__).resolve().parents[1] / "data" / "dp-round-robin-chirality-loop-n3.json")
                      .read_text())  # (compare's, kept as a file)
    z = cert["similarity"]["z"]
    assert z[1] != "0" and not cert["similarity"]["reflect"] and check(cert).startswith("valid")
    assert check(tampered(cert, lambda c: c["model"].update(frames="random"))).startswith("valid")
    with pytest.raises(Invalid, match="turns or mirrors the configuration, but the model declares global frames"):
        check(tampered(cert, lambda c: c["model"].update(frames="global")))

    def mirrored(c):  # the similarity declared as reflecting
        c["similarity"]["reflect"] = True

    with pytest.raises(Invalid, match="the similarity reflects, but the model declares common chirality"):
        check(tampered(cert, mirrored))
    with pytest.raises(Invalid, match="turns or mirrors"):
        check(tampered(cert, lambda c: (c["model"].update(frames="global"), c["similarity"].update(z=["1/4", "0"]),
                                        c["similarity"].update(reflect=True))))


def test_under_a_global_frame_a_scaling_loop_needs_an_algorithm_that_scales(monkeypatch):
    """The unrolled global-frame loop shrinks by 1/4096: it repeats only if the
    algorithm's decisions scale with its view (``frame_invariant``). Without the
    declaration it is refused; under fixed frames a loop that relabels robots is
    refused too (a robot would take another's frame)."""
    from dataclasses import replace

    from gatherlab.algorithms.base import capabilities, get_algorithm

    cert = json.loads((DOCS / "dieudonne-petit-global--non-gathering-n3.json").read_text())
    assert check(cert).startswith("valid")
    alg = get_algorithm("dieudonne-petit")
    assert capabilities(alg).frame_invariant
    monkeypatch.setattr(type(alg), "capabilities", replace(capabilities(alg), frame_invariant=False))
    with pytest.raises(Invalid, match="the algorithm does not declare frame_invariant"):
        check(cert)
    monkeypatch.undo()
    assert check(tampered(cert, lambda c: c["model"].update(frames="fixed"))).startswith("valid")
    from gatherlab.claims.certify import _similarity_allowed

    _similarity_allowed("random", (Fraction(1, 2), Fraction(1, 2)), True, [1, 0, 2], False)  # anything goes
    with pytest.raises(Invalid, match="the permutation moves robots, but the model declares fixed frames"):
        _similarity_allowed("fixed", (Fraction(1, 4096), 0), False, [1, 0, 2], True)
