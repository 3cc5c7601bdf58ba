"""Quality: the exhaustive search of the event model finds what the literature
says is there, and nothing where it says there is nothing; every volume counted."""
import json

import pytest

from gatherlab.claims.certify_async import check_async
from gatherlab.search.exhaustive import Exhaustive, run_exhaustive


def _run(alg, n, **kw):
    rep = Exhaustive(alg, n, **kw).run()
    return rep, rep["volume"]


def test_viglietta_2_has_a_fair_loop_in_split_rigid_async():
    """Viglietta (ALGOSENSORS 2013): two colours are not enough in rigid ASYNC when a
    Look may read a light being computed; the search closes its state graph and finds
    the loop in a strongly connected component."""
    rep, v = _run("viglietta-2", 2, async_model="full", movement="rigid")
    assert v["closed"] and v["states"] < 500, rep["words"]
    cert = rep["found"]["non-gathering"]
    assert check_async(json.loads(json.dumps(cert))).startswith("valid: a fair ASYNC loop (full)")
    assert "every depth" in rep["words"] and "found non-gathering" in rep["words"]


@pytest.mark.parametrize("alg, model", [("viglietta-3", "full"), ("viglietta-2", "lc-atomic"),
                                        ("viglietta-3", "lc-atomic")])
def test_nothing_where_the_literature_proves_gathering(alg, model):
    """Three colours suffice (split model); with the Look and Compute one event, two
    do: the whole state graph of rigid moves, every depth, and no fair cycle in it."""
    rep, v = _run(alg, 2, async_model=model, movement="rigid")
    assert v["closed"] and not rep["found"] and v["components"] >= 1, rep["words"]
    assert rep["words"].endswith("nothing found")


def test_the_paper_s_algorithm_breaks_cas1_and_loops_in_async_within_stated_states():
    rep, v = _run("dieudonne-petit", 3, movement="rigid", box=1, max_states=3000)
    assert {"cas1", "non-gathering"} <= set(rep["found"]), rep["words"]
    assert v["states"] <= 3500
    for cert in rep["found"].values():
        assert check_async(json.loads(json.dumps(cert))).startswith("valid")


def test_a_broken_variant_s_closure_within_stated_states():
    rep, v = _run("dp-restless", 3, box=1, max_states=3000, until={"closure"})
    assert "closure" in rep["found"] and v["states"] <= 3500, rep["words"]
    assert check_async(rep["found"]["closure"]).startswith("valid")


def test_one_job_two_jobs_and_a_dask_cluster_search_the_same_states():
    def once(**kw):
        rep = run_exhaustive([Exhaustive("dieudonne-petit", 3, movement="rigid", box=1, max_states=600)], **kw)
        return [{k: x for k, x in v.items() if k != "seconds"} for v in rep["volume"]], \
            json.dumps(rep["found"], sort_keys=True)

    one = once(jobs=1)
    assert once(jobs=2) == one
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None) as cluster:
        assert once(executor="dask", address=cluster.scheduler_address) == one


def test_the_workers_do_expand_the_frontier(monkeypatch):
    """jobs=2 hands the frontier to the pool (not a silent fall-back to this process)."""
    import gatherlab.search.hunt as hunt

    calls = []
    real = hunt.ProcessPool.map

    def counted(self, fn, arglists):
        calls.append(len(arglists))
        return real(self, fn, arglists)

    monkeypatch.setattr(hunt.ProcessPool, "map", counted)
    run_exhaustive([Exhaustive("viglietta-2", 2, async_model="full", movement="rigid")], jobs=2)
    assert calls and sum(calls) >= 1
