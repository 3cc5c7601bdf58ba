"""docs/notebook.ipynb runs from top to bottom (nbclient, a fresh kernel) and its
rendered HTML (nbconvert) holds the inline player of a run and of a certificate,
the DataFrames and the hunt's table; scripts/make_notebook.py wrote it as it is."""
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
nbformat = pytest.importorskip("nbformat")


@pytest.fixture(scope="module")
def executed():
    from nbclient import NotebookClient
    nb = nbformat.read(ROOT / "docs" / "notebook.ipynb", as_version=4)
    NotebookClient(nb, timeout=600, kernel_name="python3", resources={"metadata": {"path": str(ROOT / "docs")}}).execute()
    return nb


def test_the_notebook_is_the_one_the_script_writes(tmp_path):
    text = (ROOT / "docs" / "notebook.ipynb").read_text()
    subprocess.run([sys.executable, str(ROOT / "scripts" / "make_notebook.py")], check=True, cwd=ROOT)
    assert (ROOT / "docs" / "notebook.ipynb").read_text() == text, "run scripts/make_notebook.py"


def test_every_cell_runs_and_shows_what_it_should(executed):
    code = [c for c in executed.cells if c.cell_type == "code"]
    errors = [o for c in code for o in c.get("outputs", []) if o.get("output_type") == "error"]
    assert not errors, errors
    html = [o["data"].get("text/html", "") for c in code for o in c.get("outputs", []) if "data" in o]
    run_cell = code[0]["outputs"][0]["data"]
    assert "<iframe" in run_cell["text/html"] and "srcdoc=" in run_cell["text/html"]
    assert run_cell["text/plain"].startswith("RunResult(outcome='gathered', n=7")
    assert any("<table" in h and "instants" in h for h in html)   # the DataFrames
    assert any("hunt: dieudonne-petit-v1" in h for h in html)     # the hunt's table
    cert = [o["data"] for c in code for o in c.get("outputs", []) if "data" in o and
            "a fair loop" in o["data"].get("text/html", "")]
    assert cert and "<iframe" in cert[0]["text/html"]              # a certificate's verdict and its player
    assert any("survives everything tried" in h for h in html)    # the verdict table


def test_the_rendered_html_holds_the_player(executed):
    from nbconvert import HTMLExporter
    body, _ = HTMLExporter().from_notebook_node(executed)
    # the player page, embedded (escaped) in an iframe's srcdoc: its canvas and its film's data
    assert body.count("<iframe") >= 2 and body.count("srcdoc=") >= 2
    assert 'id=&quot;film&quot;' in body and "&quot;panels&quot;" in body and "/*FILM*/null" not in body
