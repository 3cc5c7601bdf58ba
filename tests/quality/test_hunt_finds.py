"""Quality: the hunt finds what it must.

Each broken variant of Algorithm 1 changes one rule; the hunt must find the claim
that the change breaks, and `gatherlab certify` must accept what it found. Budgets
are counted in episodes (not seconds) so the results do not depend on the machine.
"""
import json

import pytest

from gatherlab.algorithms import get_algorithm
from gatherlab.claims.certify import check
from gatherlab.search import Hunt

pytestmark = pytest.mark.slow  # whole searches; make test runs them, pytest -m "not slow" skips them

CASES = [  # (variant, n, claim it breaks, episodes, start shapes or None for all)
    ("dp-restless", "3-5", "closure", 20, None),
    ("dp-careless-maxp1", "4-7", "cas1", 100, None),
    ("dp-careless-maxp2", "5-7", "cas2", 100, None),
    # the safety part of Lemma cas2's proof does not use the parity of n
    ("dp-ignore-closest", "6", "cas2", 80, None),
    # 160: its episodes gather sooner since the adversary prefers whole moves (80 found truc for 16 of 20 seeds, 160 for 20 of 20)
    ("dp-all-boundary", "8-9", "truc", 160, ["lopsided", "centre"]),
    ("dp-halfway", "3-5", "cas1-convergence", 30, None),
]


@pytest.mark.parametrize("variant, ns, claim, episodes, shapes", CASES)
def test_hunt_finds_the_claim_each_variant_breaks(tmp_path, variant, ns, claim, episodes, shapes):
    assert get_algorithm(variant).breaks == claim
    rep = Hunt(variant, ns, seed=1, episodes=episodes, out=tmp_path, shapes=shapes,
               search="random").run()
    found = rep["claims"][claim]
    assert found["status"] == "broken", rep["claims"]
    with open(found["certificate"]) as f:
        cert = json.load(f)
    assert check(cert).startswith("valid")
    if claim.endswith("convergence"):
        assert cert["kind"] == "non-gathering" and "theorem" in rep["claims"] and \
            rep["claims"]["theorem"]["status"] == "broken"


def test_every_certificate_the_hunt_writes_is_valid(tmp_path):
    Hunt("dp-ignore-closest", "4-6", seed=3, episodes=60, out=tmp_path, search="random").run()
    files = sorted(tmp_path.glob("*.json"))
    assert files
    for f in files:
        if f.name.startswith("artefact") or f.name == "index.json":
            continue
        assert check(json.loads(f.read_text())).startswith("valid"), f.name


@pytest.mark.parametrize("algorithm", ["dieudonne-petit", "sec-centre", "centroid", "dp-halfway",
                                       "dp-ignore-closest", "dp-restless"])
@pytest.mark.parametrize("n", [2, 4, 6])
def test_even_n_bivalent_impossibility_for_every_algorithm(algorithm, n):
    rep_hunt = Hunt(algorithm, str(n), seed=0, episodes=1, force=True)
    cert = rep_hunt.bivalent_adversary(n)
    assert cert["kind"] == "non-gathering" and cert["start_shape"] == "bivalent"
    assert check(cert).startswith("valid")
    # the paper's claims are for odd n: nothing is refuted
    assert cert["claims"] == []


def test_report_table_and_even_n(tmp_path, capsys):
    from gatherlab.search import format_report
    rep = Hunt("dieudonne-petit", "4,5", seed=2, episodes=40, out=tmp_path, search="random").run()
    text = format_report(rep)
    assert "episodes" in text and "even n = 4" in text and "claim" in text
    assert rep["by_n"][4]["episodes"] + rep["by_n"][5]["episodes"] == 40
    assert (tmp_path / "bivalent-n4.json").exists()
