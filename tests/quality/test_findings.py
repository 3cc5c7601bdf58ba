"""The evidence behind docs/findings.md stays valid: every committed certificate
re-checks, and the right-isosceles loop of the paper's algorithm refutes the
theorem for odd n."""
import json
from pathlib import Path

import pytest

from gatherlab.claims.certify import check

DOCS = Path(__file__).resolve().parents[2] / "docs" / "certificates"
CERTS = sorted(p for p in DOCS.glob("*.json") if "artefact" not in p.name)


@pytest.mark.parametrize("path", CERTS, ids=[p.stem for p in CERTS])
def test_committed_certificate_is_valid(path):
    assert check(json.loads(path.read_text())).startswith("valid")


@pytest.mark.parametrize("n", [3, 9, 15])
def test_right_isosceles_loop_refutes_the_theorem(n):
    cert = json.loads((DOCS / f"dieudonne-petit-right-isosceles-n{n}.json").read_text())
    assert cert["algorithm"] == "dieudonne-petit-v1" and n % 2 == 1
    assert cert["model"]["multiplicity"] == "strong" and "theorem" in cert["claims"]
    # every move is a full move of length at most sigma = 1: legal under every
    # reading of the paper's movement model
    assert all(v == "1" for s in cert["steps"] for v in s["stops"].values())
    assert check(cert).startswith("valid: a fair loop of 3 instants")
    # the schedule, repeated forever with its relabelling, is the plain round-robin
    # of the three groups: group t mod 3 at instant t
    assert cert["permutation"] == list(range(n))
    groups = [sorted(range(g * n // 3, (g + 1) * n // 3)) for g in range(3)]
    assert [s["active"] for s in cert["steps"]] == [groups[t % 3] for t in range(len(cert["steps"]))]


def test_fairness_is_checked_on_the_loop_repeated_with_its_relabelling():
    """The loop of the first version of these certificates: groups 0, 1, 2 from the
    start, relabelling [1, 2, 0]. Repeated, robot 0 acts at instants 0, 5, 7, 9, ...:
    it waits 4 instants, past the stated bound 3, though the listed steps look fair."""
    from gatherlab.claims.certify import Invalid

    cert = json.loads((DOCS / "dieudonne-petit-right-isosceles-n3.json").read_text())
    old = {**cert, "steps": cert["steps"][:3], "loop_start": 0, "permutation": [1, 2, 0],
           "similarity": {"z": ["-1/4", "-1/4"], "reflect": False, "w": ["0", "2"]}}
    with pytest.raises(Invalid, match=r"robot 0 has been idle 3 instants in a row; the stated fairness bound 3"):
        check(old)
    assert check({**old, "model": {**old["model"], "fairness_bound": 5}}).startswith("valid")


def test_the_loop_is_exactly_the_round_robin_scheduler():
    """The same execution from `gatherlab run`: round-robin, rigid, exact. It never
    gathers: the run recognises the committed certificate's loop (the same start,
    loop start, length and scale), its own certificate passes the certifier, and
    --check-claims reports the claims the loop refutes."""
    import gatherlab
    cert = json.loads((DOCS / "dieudonne-petit-right-isosceles-n3.json").read_text())
    r = gatherlab.simulate(cert["initial"], scheduler="round-robin", movement="rigid", arithmetic="exact",
                           seed=0, max_bits=256, check_claims=True)
    assert r.outcome == "cycle detected" and r.cases == ["sec-no-inside"]
    # the loop refutes the progress claims it breaks: Lemma der and Theorem 1, as the certificate says
    assert sorted(v["claim"] for v in r.violations) == sorted(cert["claims"]) == ["der", "theorem"]
    c = r.cycle
    assert (c["kind"], c["start"], c["length"], c["scale2"]) == ("similarity", cert["loop_start"],
                                                                len(cert["steps"]) - cert["loop_start"],
                                                                cert["scale_squared"])
    assert check(c["certificate"]).startswith("valid: a fair loop of 3 instants from instant 1")


@pytest.mark.parametrize("engine", ["fast", "faithful"])
def test_float_run_stops_before_round_off_decides(engine):
    """Without the precision stop, the float run of this loop 'gathers' at a point
    0.13 away from the exact limit; with it, it stops honestly, in both engines."""
    import gatherlab
    r = gatherlab.simulate([(1, 1), (0, 1), (0, 2)], scheduler="round-robin", movement="rigid", seed=0,
                           engine=engine)
    assert r.outcome == "float precision exhausted" and not r.gathered
    assert r.cases == ["sec-no-inside"] and r.instants == 38


def test_resolution_lost():
    from gatherlab.engine.loop import resolution_lost
    assert not resolution_lost([(0.0, 0.0), (1.0, 1.0)], 1e-9)
    assert not resolution_lost([(1.0, 1.0), (1.0, 1.0)], 1e-9)  # gathered: nothing to resolve
    assert resolution_lost([(1.0, 1.0), (1.0 + 1e-9, 1.0)], 1e-9)
    assert not resolution_lost([(1.0, 1.0), (1.0 + 1e-5, 1.0)], 1e-9)
    assert not resolution_lost([(1e-12, 0.0), (0.0, 0.0)], 1e-9)  # small but near the origin
