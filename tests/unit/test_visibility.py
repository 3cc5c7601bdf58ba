"""Limited visibility (SPEC §8): a robot sees the robots within V (a closed disk);
the visibility graph's components are reported per run; Ando et al.'s bound,
against the paper's formula; a connected graph stays connected under Ando's
algorithm and the broken variant is caught."""
import math
from fractions import Fraction as F

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import gatherlab
from gatherlab.algorithms.base import get_algorithm
from gatherlab.errors import GatherlabError
from gatherlab.geometry.kernel import FloatKernel
from gatherlab.geometry.sec import smallest_enclosing_circle
from gatherlab.model.configuration import Configuration
from gatherlab.model.frames import Frame
from gatherlab.model.view import sense
from gatherlab.model.visibility import components

coords = st.fractions(min_value=-4, max_value=4, max_denominator=4)
points = st.lists(st.tuples(coords, coords), min_size=1, max_size=9)


@settings(max_examples=200, deadline=None)
@given(pts=points, v=st.fractions(min_value=F(1, 4), max_value=3, max_denominator=4))
def test_a_robot_sees_the_closed_disk_of_radius_v(pts, v):
    config = Configuration(tuple(pts))
    view, sources = sense(config, 0, Frame(pts[0], 1, 0, 1, False), "strong", None, v)
    near = {p for p in pts if (p[0] - pts[0][0]) ** 2 + (p[1] - pts[0][1]) ** 2 <= v * v}
    assert set(sources) == near and view.visibility == v
    # multiplicities cover what it sees: every robot at a seen point is counted
    assert sum(view.counts) == sum(1 for p in pts if p in near)


@settings(max_examples=200, deadline=None)
@given(pts=points, v=st.fractions(min_value=F(1, 4), max_value=3, max_denominator=4))
def test_components_against_a_plain_search(pts, v):
    n = len(pts)
    seen, count = set(), 0
    for s in range(n):
        if s in seen:
            continue
        count += 1
        stack = [s]
        seen.add(s)
        while stack:
            i = stack.pop()
            for j in range(n):
                if j not in seen and (pts[i][0] - pts[j][0]) ** 2 + (pts[i][1] - pts[j][1]) ** 2 <= v * v:
                    seen.add(j)
                    stack.append(j)
    assert components(pts, v) == count


@settings(max_examples=300, deadline=None)
@given(pts=st.lists(st.tuples(st.floats(-1, 1), st.floats(-1, 1)), min_size=2, max_size=7, unique=True),
       v=st.floats(0.3, 2.0))
def test_ando_moves_as_the_paper_says(pts, v):
    """The goal is at min(|c|, min_j l_j) along the direction to the SEC centre c of
    the robots in sight, l_j = (d_j/2) cos θ_j + sqrt((V/2)² − ((d_j/2) sin θ_j)²),
    written here with angles, as in the paper."""
    me = pts[0]
    config = Configuration(tuple((float(x), float(y)) for x, y in pts))
    view, sources = sense(config, 0, Frame(me, 1.0, 0.0, 1.0, False), "strong", None, v)
    d = get_algorithm("ando").compute(view, FloatKernel())
    got = view.points[d.target] if isinstance(d.target, int) else d.target
    seen = [(p[0] - me[0], p[1] - me[1]) for p in sources if p != me]
    if not seen:
        assert got == (0.0, 0.0)
        return
    k = FloatKernel().scaled(view.points)
    c = smallest_enclosing_circle(view.points, k).centre
    dc = math.hypot(*c)
    if dc <= k.eps:
        assert got == (0.0, 0.0)
        return
    heading = math.atan2(c[1], c[0])
    limits = []
    for p in seen:
        dj, theta = math.hypot(*p), math.atan2(p[1], p[0]) - heading
        limits.append(dj / 2 * math.cos(theta) + math.sqrt(max((v / 2) ** 2 - (dj / 2 * math.sin(theta)) ** 2, 0)))
    goal = min([dc] + limits)
    assert math.isclose(got[0], goal * math.cos(heading), abs_tol=1e-9)
    assert math.isclose(got[1], goal * math.sin(heading), abs_tol=1e-9)


def _chains(count, seed=1):
    """Connected starts: chains of hops of 0.8 to 1 (V = 1)."""
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < count:
        n = int(rng.integers(3, 8))
        pts = [(0.0, 0.0)]
        for _ in range(n - 1):
            a, d = rng.uniform(0, 2 * np.pi), rng.uniform(0.8, 1.0)
            x, y = pts[int(rng.integers(len(pts)))]
            pts.append((x + d * np.cos(a), y + d * np.sin(a)))
        if components(pts, 1.0) == 1:
            out.append(pts)
    return out


def test_ando_keeps_the_graph_connected_and_the_broken_variant_does_not():
    """Ando et al.: a connected visibility graph stays connected (SSYNC, the
    paper's model). 90 connected starts (chains, V = 1) under SSYNC (random,
    FSYNC, round-robin), at most 300 events each: no connectivity break for ando;
    the variant that goes past the SEC centre breaks it."""
    broken = {"ando": 0, "ando-overshoot": 0}
    models = [dict(scheduler="random"), dict(scheduler="fsync"), dict(scheduler="round-robin")]
    for i, pts in enumerate(_chains(90)):
        for alg in broken:
            r = gatherlab.simulate(pts, algorithm=alg, visibility="1", movement="rigid", max_instants=300, seed=i,
                                   **models[i % 3])
            assert r.visibility["components"][0] == [0, 1]
            broken[alg] += any(v["claim"] == "connectivity" for v in r.violations)
    assert broken["ando"] == 0 and broken["ando-overshoot"] >= 5


def test_the_report_and_the_cli(tmp_path, capsys):
    from gatherlab.cli import main

    r = gatherlab.simulate([(0, 0), (0.5, 0), (5, 0)], algorithm="sec-centre", visibility="1", scheduler="fsync",
                           movement="rigid", max_instants=8, seed=0)
    assert r.final[:2] == [[0.25, 0.0], [0.25, 0.0]] and r.visibility == {"V": 1.0, "components": [[0, 2]]}
    assert r.spec["visibility"] == "1" and r.parameters["visibility"] == "1"
    f = tmp_path / "c.json"
    f.write_text('{"robots": [[0, 0], [0.5, 0], [5, 0]]}')
    with pytest.raises(SystemExit) as e:
        main(["run", "--config", str(f), "--algorithm", "ando", "--visibility", "1", "--seed", "0",
              "--max-instants", "50"])
    out = capsys.readouterr().out
    assert e.value.code == 0 and "visibility V = 1: the visibility graph had 2 component(s) at the start" in out


@pytest.mark.parametrize("options, message", [
    ({"algorithm": "ando"}, "an algorithm of limited visibility: give visibility"),
    ({"algorithm": "ando", "visibility": "1", "arithmetic": "exact"}, "computes square roots"),
    ({"visibility": "0"}, "visibility must be a positive number"),
    ({"visibility": "-1/2"}, "visibility must be a positive number"),
    ({"visibility": "x"}, "visibility must be a positive number"),
    ({"visibility": "1", "engine": "fast"}, "engine fast does not apply to limited visibility"),
])
def test_bad_visibility_options_are_refused(options, message):
    with pytest.raises(GatherlabError, match=message):
        gatherlab.simulate(n=5, seed=0, **options)


def test_connectivity_is_a_claim_of_the_algorithms_that_make_it():
    """The components are reported for every algorithm; a split is a violation
    only for an algorithm that claims to keep the graph connected."""
    split = {}
    for i, pts in enumerate(_chains(40)):
        for alg in ("ando-overshoot", "sec-centre"):
            r = gatherlab.simulate(pts, algorithm=alg, visibility="1", movement="rigid", max_instants=300, seed=i)
            split[alg] = split.get(alg, 0) + (max(c for _, c in r.visibility["components"]) > 1)
            assert any(v["claim"] == "connectivity" for v in r.violations) == (
                alg == "ando-overshoot" and max(c for _, c in r.visibility["components"]) > 1)
    assert split["ando-overshoot"] >= 1
