"""gatherlab report: the summary's figures are those of the dataset, the 95 %
intervals are Student's t, the PNGs are drawn (not blank), the slowest runs come
with spec files that run them again, and bad folders get one line."""
import json
import math
import subprocess
import sys

import pytest

pd = pytest.importorskip("pandas")
stats = pytest.importorskip("scipy.stats")

from gatherlab.experiments.sweep import Sweep, read, sweep  # noqa: E402
from gatherlab.viz.report import report  # noqa: E402

SPEC = """seeds = 12
[fixed]
algorithm = "dieudonne-petit"
movement = "rigid"
[grid]
n = [5, 7]
scheduler = ["fsync", "random"]
"""


@pytest.fixture(scope="module")
def swept(tmp_path_factory):
    d = tmp_path_factory.mktemp("sweep")
    (d / "sweep.toml").write_text(SPEC)
    sweep(Sweep.load(d / "sweep.toml"), d / "out", jobs=1, quiet=True)
    return d / "out", report(d / "out")


def test_the_summary_holds_the_dataset_figures(swept):
    folder, rep = swept
    df = read(folder)
    summary = pd.read_csv(folder / "report" / "summary.csv")
    assert list(summary.columns[:2]) == ["scheduler", "n"] and len(summary) == 4
    for r in summary.to_dict("records"):
        g = df[(df.scheduler == r["scheduler"]) & (df.n == r["n"]) & (df.outcome == "gathered")]
        assert r["runs"] == 12 and math.isclose(r["instants mean"], round(g.instants.mean(), 3))
        half = stats.t.ppf(0.975, len(g) - 1) * g.instants.std(ddof=1) / math.sqrt(len(g))
        lo, hi = r["instants ci_low"], r["instants ci_high"]
        assert isinstance(lo, float) and isinstance(hi, float)  # numbers, not a string
        assert math.isclose(lo, g.instants.mean() - half, abs_tol=1e-3)
        assert math.isclose(hi, g.instants.mean() + half, abs_tol=1e-3)
    assert rep["models"] == ["scheduler=fsync", "scheduler=random"]


def test_the_figures_are_drawn(swept):
    import matplotlib.image as mpimg
    folder, rep = swept
    assert set(rep["figures"]) == {"instants_vs_n.png", "epochs_vs_n.png", "outcomes.png", "instants_hist.png"}
    for name in rep["figures"]:
        img = mpimg.imread(folder / "report" / name)
        assert img.shape[0] > 200 and img.shape[1] > 400 and img[..., :3].std() > 0.05, name


def test_the_slowest_runs_run_again(swept):
    folder, _ = swept
    text = (folder / "report" / "slowest.md").read_text()
    line = text.splitlines()[4]
    cmd = line.split("`")[1]
    key, instants = line.split("|")[1].strip(), int(line.split("|")[6])
    assert cmd.startswith("gatherlab run --spec ")
    out = subprocess.run([sys.executable, "-m", "gatherlab", "run", "--spec", cmd.split()[-1], "--json"],
                         capture_output=True, text=True)
    assert json.loads(out.stdout)["instants"] == instants
    df = read(folder)
    assert instants == df.instants.max() and key in set(df.key)


def test_bad_folders_get_one_line(tmp_path):
    for folder in (tmp_path / "nothing", tmp_path):
        out = subprocess.run([sys.executable, "-m", "gatherlab", "report", str(folder)], capture_output=True,
                             text=True)
        assert out.returncode == 2 and "no sweep dataset here" in out.stderr
        assert len(out.stderr.strip().splitlines()) == 1
