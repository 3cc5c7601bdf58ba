"""Answers a person can read: long exact numbers rounded with a marker (exact in
--json), hunt tables that add up, one σ when every robot has it, the wording of
the impossibility and of multiplicity needs, and the certifier's note when a
certificate's model gives less detection than its algorithm needs."""
import json
import subprocess
import sys
from fractions import Fraction
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def cli(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "gatherlab", *args], capture_output=True, text=True, cwd=cwd)


def test_long_exact_numbers_are_rounded_with_a_marker_and_exact_in_json():
    args = ["run", "--n", "7", "--arithmetic", "exact", "--seed", "2", "--init", "polygon"]
    text = cli(*args).stdout
    line = next(ln for ln in text.splitlines() if ln.startswith("outcome: gathered"))
    assert "≈" in line and "(≈: an exact number rounded for reading; --json has it exactly)" in text
    point = json.loads(cli(*args, "--json").stdout)["point"]
    x = Fraction(point[0])  # exact in the JSON
    assert len(point[0]) > 16 and f"≈{float(x):.7g}" in line
    short = cli("run", "--n", "7", "--arithmetic", "exact", "--seed", "3").stdout
    assert "≈" not in short and "at (-419/2048, 285/2048)" in short  # a short fraction is shown as it is


def test_the_hunt_table_adds_up(tmp_path):
    p = cli("hunt", "--n", "4", "--episodes", "60", "--seed", "0", "--out", str(tmp_path / "h"))
    assert p.returncode == 0, p.stderr
    rows = [ln.split() for ln in p.stdout.splitlines() if ln.strip().startswith("4 ")]
    (row,) = rows
    episodes, _instants, *ends, bivalent = map(int, row[1:])
    assert sum(ends) == episodes == 60 and bivalent >= 1
    index = json.loads((tmp_path / "h" / "index.json").read_text())
    by = index["hunts"][-1]["summary"]["by_n"]["4"]
    assert by["gathered"] + by["cycles"] + by["broken"] + by["too_large"] + by["unfinished"] + by["cut"] == 60
    assert "the impossibility every gathering claim excludes, not a counterexample" in p.stdout


def test_one_sigma_is_shown_once_and_several_each():
    one = cli("run", "--n", "5", "--timing", "async", "--seed", "1").stdout.splitlines()[0]
    assert "(σ = 0.05)" in one and "per robot" not in one
    each = cli("run", "--n", "3", "--timing", "async", "--seed", "1", "--sigma", "1/20,1/10,1/5", "--arithmetic",
               "exact").stdout.splitlines()[0]
    assert "(σ = per robot: 1/20, 1/10, 1/5)" in each


def test_the_listing_says_what_detection_an_algorithm_needs():
    text = cli("algorithms").stdout
    assert "needs no multiplicity detection" in text and "needs strong multiplicity detection" in text
    assert "needs none multiplicity" not in text


def test_certify_notes_a_model_weaker_than_the_algorithm_needs(tmp_path):
    cert = json.loads((ROOT / "docs" / "certificates" / "dieudonne-petit-right-isosceles-n3.json").read_text())
    strong = cli("certify", str(ROOT / "docs" / "certificates" / "dieudonne-petit-right-isosceles-n3.json")).stdout
    assert strong.startswith("valid") and "note:" not in strong
    cert["model"]["multiplicity"] = "weak"  # three distinct points: the same execution, with weak detection
    (tmp_path / "weak.json").write_text(json.dumps(cert))
    p = cli("certify", str(tmp_path / "weak.json"))
    assert p.returncode == 0 and p.stdout.startswith("valid")
    assert ("note: its model gives weak multiplicity detection, less than the strong that dieudonne-petit-v1 needs, "
            "so it is no counterexample to dieudonne-petit-v1's claims") in p.stdout


def test_the_sweep_summary_has_numeric_interval_columns(tmp_path):
    import csv
    rows = list(csv.DictReader((ROOT / "docs" / "sweep" / "report" / "summary.csv").open()))
    assert rows and all(float(r["instants ci_low"]) <= float(r["instants mean"]) <= float(r["instants ci_high"])
                        for r in rows)
    assert not any("95% CI" in k for k in rows[0])
