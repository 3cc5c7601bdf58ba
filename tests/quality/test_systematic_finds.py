"""Quality: the systematic search finds what it must, with budgets in depth and
states (never seconds), whatever runs it (one process, a pool, a Dask cluster)."""
import json
from fractions import Fraction

import pytest

from gatherlab.claims.certify import check, replay
from gatherlab.search import Hunt
from gatherlab.search.systematic import Adversary, Systematic

pytestmark = pytest.mark.slow


def _right_isosceles(points) -> bool:
    (ax, ay), (bx, by), (cx, cy) = [(Fraction(x), Fraction(y)) for x, y in points]
    for (px, py), (qx, qy), (rx, ry) in [((ax, ay), (bx, by), (cx, cy)), ((bx, by), (cx, cy), (ax, ay)),
                                         ((cx, cy), (ax, ay), (bx, by))]:
        u, v = (qx - px, qy - py), (rx - px, ry - py)
        if u[0] * v[0] + u[1] * v[1] == 0 and u[0] ** 2 + u[1] ** 2 == v[0] ** 2 + v[1] ** 2:
            return True
    return False


def test_the_right_isosceles_loop_for_n3():
    rep = Systematic("dieudonne-petit", 3, box=2, depth=8).run()
    cert = rep["found"]["non-gathering"]
    assert check(cert).startswith("valid")
    # every configuration of the execution is a right isosceles triangle, every move whole
    configs = replay(cert)[0]
    assert all(_right_isosceles(c) for c in configs) and len(configs) == len(cert["steps"]) + 1
    assert all(v == "1" for s in cert["steps"] for v in s["stops"].values())
    assert {"der", "theorem"} <= set(cert["claims"])
    assert cert["model"]["movement"] == "non-rigid" and cert["model"]["frames"] == "random"


VARIANTS = [  # (variant, n, box, depth, stops, the claim it breaks)
    ("dp-restless", 3, 1, 3, "full", "closure"),
    # its break needs three points of multiplicity 2 on the SEC, one robot on it
    # alone and one at its centre: n = 8, every start on the circle x² + y² = 5
    ("dp-all-boundary", 8, "circle:5", 1, "full", "truc"),
    ("dp-careless-maxp1", 4, 2, 1, "all", "cas1"),
    ("dp-careless-maxp2", 6, 1, 1, "all", "cas2"),
    ("dp-ignore-closest", 6, 1, 1, "all", "cas2"),
    ("dp-halfway", 3, 1, 3, "full", "non-gathering"),
]


@pytest.fixture(scope="module")
def pool():
    from gatherlab.search.hunt import ProcessPool

    p = ProcessPool(2)  # the machine's two cores: the searches below are the slowest tests
    yield p
    p.close()


def test_every_variant_is_searched():
    from gatherlab.algorithms.base import algorithm_names, get_algorithm

    dp = {name.rsplit("-v", 1)[0] for name in algorithm_names() if name.startswith("dp-")}
    assert dp == {v[0] for v in VARIANTS}
    # and for the claim it declares it breaks
    assert all(v[5] == get_algorithm(v[0]).breaks or v[0] == "dp-halfway" for v in VARIANTS)


@pytest.mark.parametrize("variant, n, box, depth, stops, claim", VARIANTS)
def test_each_variant_s_break(pool, variant, n, box, depth, stops, claim):
    from gatherlab.search.systematic import expand_chunk

    adv = Adversary(stops=stops)
    mapper = lambda chunks: pool.map(expand_chunk, [(variant, adv, c) for c in chunks])  # noqa: E731
    where = {"starts": box} if isinstance(box, str) else {"box": box}
    rep = Systematic(variant, n, adv, depth=depth, until={claim}, mapper=mapper, **where).run()
    assert claim in rep["found"], rep["words"]
    assert check(rep["found"][claim]).startswith("valid")
    if variant == "dp-halfway":
        assert "cas1-convergence" in rep["found"][claim]["claims"]


def _volumes(rep):
    return [{k: v for k, v in s.items() if k != "seconds"} for s in rep["systematic"]]


def test_the_paper_s_weakest_breaking_model(tmp_path):
    """The walk's answer, with one job or two: the same models, volumes and certificates
    (every volume is counted, none timed)."""
    rep = Hunt("dieudonne-petit", "3", lattice=True, out=tmp_path / "two", depth=2, partial_depth=1,
               jobs=2, seed=1).run()
    one = Hunt("dieudonne-petit", "3", lattice=True, out=tmp_path / "one", depth=2, partial_depth=1,
               jobs=1, seed=1).run()
    assert rep["complete"] and one["complete"]
    assert _volumes(rep) == _volumes(one)
    strip = lambda lat: {c: {n: {**v, "certificate": None} for n, v in by.items()}  # noqa: E731
                         for c, by in lat.items()}
    assert strip(rep["lattice"]) == strip(one["lattice"])
    for c, by in rep["lattice"].items():
        for n, v in by.items():
            assert json.loads(open(v["certificate"]).read()) == json.loads(open(one["lattice"][c][n]["certificate"]).read())
    first = rep["lattice"]["theorem"]["3"]
    # (under one global frame the loop would have to turn the frame: states are identified up to translation
    # and scale there, and the first model with a loop is common chirality's)
    assert first["model"] == "round-robin, rigid moves, common chirality, strong multiplicity"
    assert json.loads(open(first["certificate"]).read())["similarity"]["reflect"] is False
    cert = json.loads(open(first["certificate"]).read())
    assert check(cert).startswith("valid") and cert["model"]["scheduler"] == "round-robin"
    # FSYNC: every model point before it was searched and found nothing
    fsync = [v for v in rep["systematic"] if v.get("scheduler") == "fsync"]
    assert fsync and all(not v["found"] for v in fsync)
    # Lemma cas1 holds in every SSYNC model searched and breaks first on an ASYNC rung
    cas1 = rep["lattice"]["cas1"]["3"]
    assert cas1["model"].endswith("ASYNC, non-rigid moves, any frames, strong multiplicity")
    # each ASYNC rung: the exhaustive search of the event model (its volume stated), then, for the claims it
    # left unbroken, the episodes; as docs/search.md says, in 1-ASYNC the 3,000 states reach depth 4, short of the 5 events
    # cas1 needs, and the episodes find it; in ASYNC the exhaustive search finds it
    rungs = [v for v in rep["systematic"] if "ASYNC" in v["model"]]
    assert [v["model"].split(",")[0] for v in rungs] == ["1-ASYNC", "ASYNC"]
    for v in rungs:
        assert "every start with integer coordinates in [-1, 1]^2" in v["words"] and "states up to isometry" in \
            v["words"] and v["found"] == ["cas1"], v["words"]
    one, unbounded = (v["words"].split("; then ") for v in rungs)
    assert "complete to depth 4 only" in one[0] and one[0].endswith("nothing found") and "random ASYNC episodes" \
        in one[1] and one[1].endswith("Lemma cas1 broken (certificate)")
    assert unbounded[0].endswith("found cas1 (5 events)") and "random ASYNC episodes" in unbounded[1]  # (loops)
    from gatherlab.claims.certify_async import check_async

    assert check_async(json.loads(open(cas1["certificate"]).read())).startswith("valid")


def _findings(rep_hunt):
    return {k: v for k, v in rep_hunt.found.items()}


def _hunt(**kw):
    h = Hunt("dieudonne-petit", "3-5", seed=11, episodes=24, box=1, depth=3, **kw)
    h.run()
    return h


def test_one_job_or_two_give_the_same_findings():
    one, two = _hunt(jobs=1), _hunt(jobs=2)
    assert one.found and _findings(one) == _findings(two)
    assert [s["words"] for s in one.systematic] == [s["words"] for s in two.systematic]
    assert {n: vars(s) for n, s in one.stats.items()} == {n: vars(s) for n, s in two.stats.items()}


def test_a_dask_cluster_gives_the_same_findings():
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None) as cluster:
        on_dask = _hunt(executor="dask", address=cluster.scheduler_address)
    here = _hunt(jobs=1)
    assert _findings(on_dask) == _findings(here)
    assert {n: vars(s) for n, s in on_dask.stats.items()} == {n: vars(s) for n, s in here.stats.items()}
