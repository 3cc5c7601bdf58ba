"""The certifier's own smallest enclosing circle (Welzl, checked exactly) against
its brute force, and the certifier's cheap checks before its expensive ones."""
import json
import subprocess
import sys
from fractions import Fraction
from pathlib import Path

import pytest

from hypothesis import given, settings
from hypothesis import strategies as st

from gatherlab.claims.certify import _is_sec, _sec, _sec_brute
from tests.strategies import configurations

BIN = Path(sys.executable).parent / "gatherlab"
DOCS = Path(__file__).resolve().parents[2] / "docs" / "certificates"

# points on the unit circle with rational coordinates: many co-circular ties
_TRIPLES = [(3, 4, 5), (5, 12, 13), (8, 15, 17), (7, 24, 25), (1, 0, 1)]
on_circle = st.builds(lambda t, sx, sy, swap: (Fraction(sy * t[1], t[2]), Fraction(sx * t[0], t[2])) if swap
                      else (Fraction(sx * t[0], t[2]), Fraction(sy * t[1], t[2])),
                      st.sampled_from(_TRIPLES), st.sampled_from([1, -1]), st.sampled_from([1, -1]), st.booleans())


@settings(max_examples=300, deadline=None)
@given(configurations(max_size=9) | st.lists(on_circle, min_size=1, max_size=9))
def test_welzl_is_the_brute_force_circle(points):
    c, r2 = _sec(points)
    assert (c, r2) == _sec_brute(points)
    assert _is_sec(c, r2, list(dict.fromkeys(points)))


def test_the_minimality_check_refuses_a_larger_circle():
    pts = [(Fraction(0), Fraction(0)), (Fraction(2), Fraction(0))]
    assert _is_sec((Fraction(1), Fraction(0)), Fraction(1), pts)
    assert not _is_sec((Fraction(1), Fraction(0)), Fraction(2), pts)  # encloses, not smallest
    assert not _is_sec((Fraction(1), Fraction(1)), Fraction(2), pts)  # both on it, centre off the segment
    assert not _is_sec((Fraction(1), Fraction(0)), Fraction(1, 2), pts)  # does not enclose


def test_a_large_configuration_in_expected_linear_time(monkeypatch):
    """The brute force took over two minutes at 120 points."""
    import random

    rng = random.Random(3)
    pts = [(Fraction(rng.randint(-10 ** 6, 10 ** 6), 7), Fraction(rng.randint(-10 ** 6, 10 ** 6), 3))
           for _ in range(5000)]
    import gatherlab.claims.certify as certify_module

    plain, calls = certify_module._d2, [0]

    def counted(a, b):
        calls[0] += 1
        return plain(a, b)

    monkeypatch.setattr(certify_module, "_d2", counted)
    c, r2 = _sec(pts)
    # work counted, not timed: about 5 to 20 distances a point (Welzl's expected linear
    # time), against millions for anything quadratic
    assert calls[0] < len(pts) ** 2 // 20, calls[0]
    monkeypatch.undo()
    assert max((p[0] - c[0]) ** 2 + (p[1] - c[1]) ** 2 for p in pts) == r2


def test_an_unfair_schedule_is_reported_before_the_schema_and_the_replay(tmp_path):
    """200,000 robots, one never activated: once over a minute (the schema and the
    replay came first), now the schedule's check answers at once."""
    n = 200_000
    d = json.loads((DOCS / "dieudonne-petit-right-isosceles-n3.json").read_text())
    d.update(n=n, initial=[[str(i), "0"] for i in range(n)], loop_start=0, permutation=list(range(n)),
             steps=[{"active": list(range(n - 1)), "stops": {}, "frames": {}}])
    d["model"]["sigma"] = ["1"] * n
    (tmp_path / "c.json").write_text(json.dumps(d))
    p = subprocess.run([str(BIN), "certify", "c.json"], cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert p.returncode == 1 and p.stdout.strip() == (
        f"invalid: robot {n - 1} is never activated in the loop: repeating it is not fair")
    # before the schema and the replay (no clock: neither is reached)
    import gatherlab.claims.certify as certify_module

    def not_reached(*args, **kwargs):
        raise AssertionError("the schema or the replay ran before the schedule's check")

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(certify_module.Certificate, "from_dict", not_reached)
        mp.setattr(certify_module, "certify", not_reached)
        assert certify_module.certify_file(tmp_path / "c.json") == (False, p.stdout.strip())
    p = subprocess.run([str(BIN), "certify", "c.json", "--max-robots", "1000"], cwd=tmp_path, capture_output=True,
                       text=True, timeout=600)
    assert p.returncode == 2 and "n = 200000 robots is above the limit of 1000" in p.stderr
