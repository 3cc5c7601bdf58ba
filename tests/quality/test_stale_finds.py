"""Quality: the stale-view search of limited visibility finds Ando et al.'s
connectivity break in ASYNC (float arithmetic: the event engine's replay is the
evidence, and `gatherlab run --spec` plays it again), finds the broken variant's
in exact arithmetic, counts exactly the volume it states, and refuses what it
cannot search."""
import itertools
import json
import math
import subprocess
import sys
from fractions import Fraction

import pytest

from gatherlab.algorithms.base import get_algorithm
from gatherlab.errors import GatherlabError
from gatherlab.experiments.run import run as run_spec
from gatherlab.experiments.runspec import RunSpec
from gatherlab.model.visibility import components
from gatherlab.search.stale import GAPS, StaleSearch, line_starts


@pytest.fixture(scope="module")
def ando():
    return StaleSearch(get_algorithm("ando"), [3, 4, 5], movement="non-rigid").run()


def test_ando_s_stale_view_break_is_found_and_replayed_by_the_engine(ando, tmp_path):
    found = ando["found"]
    assert found is not None and found["n"] == 5 and found["events"] == 6, ando["words"]  # as docs/algorithms.md says
    spec = found["run"]
    assert spec["timing"] == "async" and spec["scheduler"] == "replay" and spec["arithmetic"] == "float"
    assert spec["frames"] == "global"  # the very execution searched: no frame's rounding enters the replay
    # every robot on one line, the gaps of the class, connected at the start
    xs = [Fraction(x) for x, y in spec["config"]]
    assert all(Fraction(y) == 0 for _, y in spec["config"])
    assert {b - a for a, b in zip(xs, xs[1:])} <= set(GAPS) and components(
        [(x, Fraction(0)) for x in xs], 1) == 1
    # the split is real in floats: across it every distance exceeds V by far more than a rounding
    assert found["closest_across"] > 1.01
    # the engine splits the graph on these very events, from the spec alone
    r = run_spec(RunSpec(**{k: tuple(map(tuple, v)) if k == "events" else v for k, v in spec.items()}))
    assert any(v["claim"] == "connectivity" for v in r.violations)
    f = tmp_path / "spec.json"
    f.write_text(json.dumps(spec))
    p = subprocess.run([sys.executable, "-m", "gatherlab", "run", "--spec", str(f)], capture_output=True, text=True)
    assert p.returncode == 1 and "claim failed: connectivity" in p.stdout, p.stdout + p.stderr
    # n = 3 and 4 were searched in full and never split; n = 5 stopped at its first split
    v3, v4, v5 = ando["volume"]
    assert (v3["searched"], v4["searched"]) == (v3["starts"], v4["starts"]) and v3["splits"] == v4["splits"] == 0
    assert v5["searched"] < v5["starts"] and "never split" in ando["words"][0] and "split (the event engine's replay" in \
        ando["words"][2]


def test_the_volume_is_the_class_and_every_interleaving():
    """Counted independently: the line starts up to reversal are (4^(n-1) + 4^⌈(n-1)/2⌉) / 2, and each pair
    of robots plays every prefix of every interleaving of two sequences of 2·cycles events (no split at n = 3)."""
    for n in (2, 3, 4, 5):
        palindromes = len(GAPS) ** math.ceil((n - 1) / 2)
        assert len(line_starts(n, Fraction(1))) == (len(GAPS) ** (n - 1) + palindromes) // 2
        assert len(set(line_starts(n, Fraction(1)))) == len(line_starts(n, Fraction(1)))
    for cycles in (1, 2):
        rep = StaleSearch(get_algorithm("ando"), [3], cycles=cycles).run()
        v = rep["volume"][0]
        m = 2 * cycles  # a Look and a whole move per cycle
        prefixes = sum(math.comb(a + b, a) for a, b in itertools.product(range(m + 1), repeat=2)) - 1
        pairs = sum(1 for pos in line_starts(3, Fraction(1)) for i, j in itertools.combinations(range(3), 2)
                    if abs(pos[i][0] - pos[j][0]) <= 1)
        assert (v["pairs"], v["events"], v["splits"], v["rounding"]) == (pairs, pairs * prefixes, 0, 0), v
        assert f"{v['events']:,} events" in rep["words"][0] and "never split" in rep["words"][0]


def test_the_broken_variant_splits_in_exact_arithmetic():
    rep = StaleSearch(get_algorithm("ando-overshoot"), [3, 4], movement="rigid").run()
    found = rep["found"]
    assert found is not None and found["run"]["arithmetic"] == "exact" and "closest_across" not in found
    r = run_spec(RunSpec(**{k: tuple(map(tuple, v)) if k == "events" else v for k, v in found["run"].items()}))
    assert any(v["claim"] == "connectivity" for v in r.violations)


@pytest.mark.parametrize("alg, kw, message", [
    ("dieudonne-petit", {}, "limited visibility"),
    ("ando", {"ns": [7]}, "n from 2 to 6"),
    ("ando", {"ns": []}, "n from 2 to 6"),
    ("ando", {"cycles": 0}, "cycles must be"),
    ("ando", {"cycles": True}, "cycles must be"),
    ("ando", {"movement": "flexible"}, "movement is rigid or non-rigid"),
])
def test_what_it_cannot_search_is_refused(alg, kw, message):
    ns = kw.pop("ns", [3])
    with pytest.raises(GatherlabError, match=message):
        StaleSearch(get_algorithm(alg), ns, **kw)


def test_in_floats_a_look_within_a_rounding_of_v_ends_its_branch():
    """A Look that sees a robot at V(1 + 10⁻¹²) could decide otherwise in exact arithmetic: the branch ends
    there and is counted, never searched on; a robot at exactly V, or clearly within it, is seen as it is."""
    from gatherlab.engine.asynchrony import AsyncState
    from gatherlab.geometry.kernel import FloatKernel
    from gatherlab.model.configuration import Configuration
    from gatherlab.search.stale import _Pair

    pair = _Pair(get_algorithm("ando"), FloatKernel(), 1.0, 1 / 20, 1)
    for x, near in ((1 + 1e-12, True), (1.0, False), (0.5, False), (1 - 1e-12, True)):
        state = AsyncState.start(Configuration(((0.0, 0.0), (x, 0.0), (x + 0.25, 0.0))))
        assert pair.near_v(state, 0) is near, x
        before = pair.rounding
        pair.search(state, (0, 1), {0: 0, 1: 0}, [])
        assert (pair.rounding > before) is near, x
