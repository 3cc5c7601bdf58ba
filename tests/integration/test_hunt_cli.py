"""gatherlab hunt and gatherlab certify from the command line."""
import json

import pytest

from gatherlab.cli import main


def run(capsys, *argv):
    with pytest.raises(SystemExit) as e:
        main(list(argv))
    out, err = capsys.readouterr()
    return e.value.code, out, err


def test_hunt_prints_progress_and_table(capsys, tmp_path):
    code, out, err = run(capsys, "hunt", "--n", "3-4", "--episodes", "12", "--seed", "1",
                         "--out", str(tmp_path), "--budget", "120")
    assert code == 0
    assert "episodes" in out and "claim" in out and "closure" in out and "theorem" in out
    assert "even n = 4" in out and (tmp_path / "bivalent-n4.json").exists()
    code, out, _ = run(capsys, "certify", str(tmp_path / "bivalent-n4.json"))
    assert code == 0 and out.startswith("valid")


def test_hunt_json(capsys, tmp_path):
    code, out, err = run(capsys, "hunt", "--algorithm", "dp-restless", "--n", "3", "--episodes", "10",
                         "--seed", "2", "--out", str(tmp_path), "--json")
    rep = json.loads(out)
    assert code == 0 and rep["claims"]["closure"]["status"] == "broken" and err == ""
    assert rep["by_n"]["3"]["episodes"] == 10


@pytest.mark.parametrize("argv, msg", [
    (["hunt", "--n", "x"], "--n must be"),
    (["hunt", "--n", "1"], "n >= 2"),
    (["hunt", "--budget", "0"], "--budget must be"),
    (["hunt", "--movement", "sigma"], "non-rigid or rigid"),
    (["hunt", "--algorithm", "dieudone-petit"], "did you mean"),
    (["hunt", "--sigma", "-1"], "--sigma must be > 0"),
    (["hunt", "--episodes", "0"], "--episodes must be"),
    (["hunt", "--frames", "sideways"], "--frames for the hunt"),
    (["hunt", "--multiplicity", "weak"], "needs strong multiplicity"),
    (["certify", "/nonexistent.json"], "certificate not found"),
])
def test_hunt_bad_input(capsys, argv, msg):
    code, out, err = run(capsys, *argv)
    assert code == 2 and len(err.strip().splitlines()) == 1 and msg in err


def test_hunt_paper_script_runs_on_a_fresh_clone(tmp_path):
    """The script makes its own output folder (tiny episode counts here)."""
    import os
    import subprocess
    import sys
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]
    env = {**os.environ, "GATHERLAB": str(Path(sys.executable).parent / "gatherlab"),
           "OUT": str(tmp_path / "fresh" / "results"), "EPISODES": "2", "VARIANT_EPISODES": "2"}
    proc = subprocess.run(["bash", str(root / "scripts" / "hunt_paper.sh")], env=env, capture_output=True,
                          text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "fresh" / "results" / "dieudonne-petit.json").is_file()
