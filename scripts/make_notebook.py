"""Write docs/notebook.ipynb, the example notebook (unexecuted: `make test`
executes it, tests/docs/test_notebook.py).

    .venv/bin/python scripts/make_notebook.py
"""
from pathlib import Path

import nbformat

ROOT = Path(__file__).resolve().parents[1]

CELLS = [
    ("md", "# gatherlab in a notebook\n\nRun, sweep, hunt and watch: every result displays itself (a summary "
           "and the inline player), and every collection of runs is a DataFrame. Run from the repository's root "
           "(`jupyter lab docs/notebook.ipynb`) or anywhere gatherlab is installed (`pip install "
           "'gatherlab[notebook]'`)."),
    ("code", "import gatherlab\n\nr = gatherlab.simulate(n=7, seed=1, scheduler=\"fsync\", movement=\"rigid\")\nr"),
    ("md", "A result's `repr` is one line whatever n; `r.to_dict()` has every field (as `gatherlab run --json`)."),
    ("code", "print(repr(r))\nr.outcome, r.instants, r.point"),
    ("md", "## Many runs: `simulate_many` and `.to_pandas()`\n\nThe batched engine advances the runs together; "
           "the table has the sweep's Parquet columns (docs/sweep.md)."),
    ("code", "rs = gatherlab.simulate_many(range(300), n=11, movement=\"rigid\")\ndf = rs.to_pandas()\n"
             "df.groupby(\"outcome\").instants.describe()"),
    ("md", "## A sweep, read back as a DataFrame"),
    ("code", "import tempfile\nfrom pathlib import Path\nfrom gatherlab.experiments.sweep import Sweep, sweep\n\n"
             "folder = Path(tempfile.mkdtemp())\n(folder / \"s.toml\").write_text('''\nseeds = 20\n[fixed]\n"
             "movement = \"rigid\"\n[grid]\nn = [5, 7]\nscheduler = [\"fsync\", \"round-robin\"]\n''')\n"
             "sweep(Sweep.load(folder / \"s.toml\"), folder / \"out\", jobs=1, quiet=True)\n"
             "data = gatherlab.read_sweep(folder / \"out\")\n"
             "data.pivot_table(index=\"n\", columns=\"scheduler\", values=\"instants\", aggfunc=\"mean\")"),
    ("md", "## A hunt: its volume, its claims, its certificates\n\nThe systematic search of n = 3 under rigid "
           "moves finds the paper's loop (docs/findings.md)."),
    ("code", "h = gatherlab.hunt(\"dieudonne-petit\", 3, movement=\"rigid\", search=\"systematic\", seed=0)\nh"),
    ("code", "h.volume[\"systematic\"], {c: v[\"status\"] for c, v in h.claims.items() if v[\"status\"] == \"broken\"}"),
    ("code", "cert = h.certificate(\"non-gathering-n3\")\ncert"),
    ("md", "## A loop recognised by a run\n\nIn exact arithmetic, under a deterministic schedule, a run "
           "recognises a loop up to similarity and carries its certificate."),
    ("code", "loop = gatherlab.simulate(config=[[1, 1], [0, 1], [0, 2]], scheduler=\"round-robin\", "
             "movement=\"rigid\", arithmetic=\"exact\")\n"
             "loop.cycle[\"kind\"], loop.cycle[\"scale2\"], gatherlab.Certificate.from_dict(loop.cycle[\"certificate\"]).kind"),
    ("md", "## The verdict table"),
    ("code", "from gatherlab.viz.notebook import VerdictTable\n\nVerdictTable(\"verdicts.json\" if "
             "Path(\"verdicts.json\").exists() else \"docs/verdicts.json\")"),
]


def main() -> None:
    nb = nbformat.v4.new_notebook()
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    nb.cells = [nbformat.v4.new_markdown_cell(src) if kind == "md" else nbformat.v4.new_code_cell(src)
                for kind, src in CELLS]
    for i, c in enumerate(nb.cells):
        c["id"] = f"cell-{i}"
    nbformat.write(nb, ROOT / "docs" / "notebook.ipynb")


if __name__ == "__main__":
    main()
