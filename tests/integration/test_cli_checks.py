"""check-algorithm, artefact, certify --plot, the hunt's options and report, versioned ids,
outcomes and observers."""
import json
import sys
from pathlib import Path

import pytest

import gatherlab
from gatherlab import Outcome
from gatherlab.cli import main

DOCS = Path(__file__).resolve().parents[2] / "docs" / "certificates"


def run(capsys, *argv):
    with pytest.raises(SystemExit) as e:
        main(list(argv))
    out, err = capsys.readouterr()
    return e.value.code, out, err


@pytest.mark.parametrize("name", ["dieudonne-petit", "centroid-v1"])
def test_check_algorithm_command_passes(capsys, name):
    """(tests/unit/test_check_algorithm.py runs the checker on every registered algorithm.)"""
    code, out, _ = run(capsys, "check-algorithm", name)
    lines = out.strip().splitlines()
    assert code == 0 and len(lines) == 6 and not any(line.startswith("FAIL") for line in lines), out


def test_check_algorithm_fails_with_a_counter_example(capsys, tmp_path, monkeypatch):
    (tmp_path / "liar.py").write_text(
        "def east(view, kernel):\n    return (kernel.num(1), kernel.num(0))\neast.frame_invariant = True\n")
    monkeypatch.chdir(tmp_path)
    code, out, _ = run(capsys, "check-algorithm", "liar.py:east")
    assert code == 1 and "FAIL  frame-equivariant" in out and "counter-example view: points=(" in out


def test_versioned_ids_and_aliases(capsys):
    code, out, _ = run(capsys, "algorithms")
    line = next(line for line in out.splitlines() if line.startswith("dieudonne-petit-v1"))
    assert code == 0 and "(= dieudonne-petit)" in line
    code, _, err = run(capsys, "run", "--algorithm", "dieudonne-petit-v3")
    assert code == 2 and "dieudonne-petit has no version v3" in err


def test_hunt_refuses_fixed_frames_and_reports_the_default_bound(capsys, tmp_path):
    code, _, err = run(capsys, "hunt", "--frames", "fixed", "--n", "3", "--episodes", "1")
    assert code == 2 and "--frames fixed is not supported by the hunt" in err
    code, out, _ = run(capsys, "hunt", "--n", "3", "--episodes", "2", "--seed", "0", "--json",
                       "--out", str(tmp_path / "h"), "--search", "random")
    assert code == 0 and json.loads(out)["model"]["fairness_bound"] == "2n"
    code, out, _ = run(capsys, "hunt", "--n", "3", "--episodes", "2", "--seed", "0", "--json",
                       "--fairness-bound", "5", "--out", str(tmp_path / "h"), "--search", "random")
    assert json.loads(out)["model"]["fairness_bound"] == 5


def test_the_readme_hunt_finds_what_certify_then_accepts(capsys, tmp_path):
    out_dir = tmp_path / "hunt"
    # the default, non-rigid search (systematic for n = 3 first)
    code, _, _ = run(capsys, "hunt", "--n", "3", "--episodes", "300", "--seed", "1", "--out", str(out_dir))
    assert code == 0
    code, out, _ = run(capsys, "certify", str(out_dir / "non-gathering-n3.json"))
    assert code == 0 and out.startswith("valid: a fair loop")
    for artefact in out_dir.glob("artefact-*.json"):
        code, out, _ = run(capsys, "artefact", str(artefact))
        assert code == 0 and out.startswith("reproduced")


def test_artefacts_have_their_own_command(capsys, tmp_path):
    path = DOCS / "dp-halfway--artefact-0.json"
    code, _, err = run(capsys, "certify", str(path))
    assert code == 2 and "check it with `gatherlab artefact" in err
    code, out, _ = run(capsys, "artefact", str(path))
    assert code == 0 and "float at instant 55" in out
    # a changed claim is not reproduced
    d = json.loads(path.read_text())
    d["differences"]["gathered"]["float"] = "at instant 7"
    bad = tmp_path / "a.json"
    bad.write_text(json.dumps(d))
    code, out, _ = run(capsys, "artefact", str(bad))
    assert code == 1 and out.startswith("not reproduced: gathered")


def test_certify_plot_without_matplotlib_is_the_run_plot_hint(capsys, tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "matplotlib", None)  # import matplotlib now raises ImportError
    cert = DOCS / "dieudonne-petit-right-isosceles-n3.json"
    code, out, err = run(capsys, "certify", str(cert), "--plot", str(tmp_path / "x.png"))
    assert code == 2 and out == "" and err.strip() == (
        "gatherlab: error: --plot needs matplotlib: pip install 'gatherlab[plot]'")
    code, _, err = run(capsys, "run", "--n", "5", "--plot", str(tmp_path / "x.png"))
    assert code == 2 and "needs matplotlib" in err


def test_outcome_is_an_enum_that_reads_as_its_text():
    r = gatherlab.simulate(n=5, seed=1, scheduler="fsync", movement="rigid")
    assert r.outcome is Outcome.GATHERED and r.outcome == "gathered"
    assert json.loads(json.dumps(r.to_dict()))["outcome"] == "gathered"
    import dataclasses

    with pytest.raises(dataclasses.FrozenInstanceError):
        r.outcome = Outcome.BUDGET  # RunResult is frozen


def test_observers_see_every_instant():
    class Count:
        needs_steps = False

        def __init__(self):
            self.seen, self.ended = 0, None

        def start(self, state, backend):
            return []

        def step(self, t, before, after, report):
            self.seen += 1
            return []

        def finish(self, outcome, t, cycle, cases_seen):
            self.ended = outcome
            return [{"claim": "mine", "instant": t, "detail": "the end"}]

    c = Count()
    r = gatherlab.simulate(n=7, seed=2, observers=[c])
    assert c.seen >= r.instants and c.ended == r.outcome
    assert r.violations[-1]["claim"] == "mine"


def test_progress_lines_for_long_runs(capsys):
    from gatherlab.engine import Progress

    lines = []
    gatherlab.simulate(n=9, seed=1, observers=[Progress(lines.append, every=0)])
    assert lines and lines[0].startswith("[") and "instant 0" in lines[0]
    code, out, err = run(capsys, "run", "--n", "9", "--seed", "1", "--progress")
    assert code == 0 and "outcome: gathered" in out  # a short run: no line is due, nothing on stderr
    assert err == ""


def test_hunt_refuses_sigma_with_rigid_moves_and_a_bad_out_folder_at_once(capsys, tmp_path):
    code, _, err = run(capsys, "hunt", "--movement", "rigid", "--sigma", "0.1", "--n", "3", "--episodes", "1")
    assert code == 2 and "--sigma does not apply to rigid moves" in err
    blocker = tmp_path / "file"
    blocker.write_text("")
    code, _, err = run(capsys, "hunt", "--n", "3", "--budget", "600", "--out", str(blocker / "sub"))
    assert code == 2 and err.startswith("gatherlab: error: --out: cannot make the folder")
    code, _, err = run(capsys, "check-algorithm", "dieudonne-petit", "--seed", "-1")
    assert code == 2 and "--seed must be" in err


def test_certify_reads_deep_json_as_malformed(capsys, tmp_path):
    f = tmp_path / "deep.json"
    f.write_text("[" * 100_000 + "]" * 100_000)
    for cmd in ("certify", "artefact"):
        code, _, err = run(capsys, cmd, str(f))
        assert code == 2 and len(err.strip().splitlines()) == 1, (cmd, err)


def test_exit_codes_for_scripts(capsys):
    code, _, _ = run(capsys, "run", "--n", "5", "--seed", "1", "--max-instants", "2", "--fail-on", "budget")
    assert code == 3
    code, _, _ = run(capsys, "run", "--n", "5", "--seed", "1", "--max-instants", "2",
                     "--fail-on", "not gathered within budget")
    assert code == 3
    code, _, _ = run(capsys, "run", "--n", "9", "--seed", "1", "--scheduler", "fsync", "--movement", "rigid",
                     "--fail-on", "not-gathered")
    assert code == 0
    code, _, err = run(capsys, "run", "--n", "5", "--fail-on", "bogus")
    assert code == 2 and "--fail-on 'bogus'" in err
    # a monitored claim that fails is exit 1 (closure is always monitored)
    code, out, _ = run(capsys, "run", "--n", "3", "--algorithm", "dp-restless", "--init", "gathered",
                       "--seed", "0", "--max-instants", "5")
    assert code == 1 and "claim failed: closure" in out
