"""The exhaustive search against spin-light's own model checking (docs/spinlight.md
records SPIN's verdicts, run as that page says): for two robots under rigid moves,
in every timing model the two share, the same verdict — SPIN's "fails" is a fair
loop the search finds (within 3,000 states), SPIN's "holds" is a closed state
graph without one."""
import re
from pathlib import Path

import pytest

from gatherlab.search.exhaustive import Exhaustive

TABLE = (Path(__file__).resolve().parents[2] / "docs" / "spinlight.md").read_text()
ROWS = [m.groups() for m in re.finditer(
    r"^\| `(viglietta-[23])` \| `\w+` \| rigid \| (holds|fails) \([\d,]+ states\) \| ([\w-]+)(?:, (\w+) reads)? \|",
    TABLE, re.M)]


def test_the_table_is_read():
    assert len(ROWS) >= 14 and {r[0] for r in ROWS} == {"viglietta-2", "viglietta-3"}


@pytest.mark.parametrize("alg, spin, model, reads", ROWS, ids=[f"{r[0]}-{r[2]}-{r[3] or 'atomic'}" for r in ROWS])
def test_the_same_verdict_as_spin(alg, spin, model, reads):
    rep = Exhaustive(alg, 2, async_model=model, reads=reads or "atomic", movement="rigid", max_states=3000,
                     until={"non-gathering"}).run()
    if spin == "fails":  # a fair loop, certified
        assert rep["found"]["non-gathering"]["verdict"].startswith("valid: a fair ASYNC loop"), rep["words"]
    else:  # the whole state graph, and no fair cycle in it
        assert rep["volume"]["closed"] and not rep["found"], rep["words"]
