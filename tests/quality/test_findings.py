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
    assert cert["algorithm"] == "dieudonne-petit" and n % 2 == 1
    assert cert["model"]["multiplicity"] == "strong" and "theorem" in cert["claims"]
    # every move is a full move of length at most sigma = 1: legal under every
    # reading of the paper's movement model
    assert all(v == "1" for s in cert["steps"] for v in s["stops"].values())
    assert check(cert).startswith("valid: a fair loop of 3 instants")


def test_the_loop_is_exactly_the_round_robin_scheduler():
    """The same execution from `gatherlab run`: round-robin, rigid, exact. It never
    gathers; the run stops when the exact numbers outgrow --max-bits."""
    import gatherlab
    cert = json.loads((DOCS / "dieudonne-petit-right-isosceles-n3.json").read_text())
    r = gatherlab.simulate(cert["initial"], scheduler="round-robin", movement="rigid", arithmetic="exact",
                           seed=0, max_bits=256, check_claims=True)
    assert r.outcome == "exact numbers too large" and r.cases == ["sec-no-inside"] and not r.violations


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
    from gatherlab.engine.simulation import resolution_lost
    assert not resolution_lost([(0.0, 0.0), (1.0, 1.0)], 1e-9)
    assert not resolution_lost([(1.0, 1.0), (1.0, 1.0)], 1e-9)  # gathered: nothing to resolve
    assert resolution_lost([(1.0, 1.0), (1.0 + 1e-9, 1.0)], 1e-9)
    assert not resolution_lost([(1.0, 1.0), (1.0 + 1e-5, 1.0)], 1e-9)
    assert not resolution_lost([(1e-12, 0.0), (0.0, 0.0)], 1e-9)  # small but near the origin
