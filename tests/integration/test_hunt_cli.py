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
                         "--out", str(tmp_path), "--search", "random")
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
    (["hunt", "--systematic", "--episodes", "5"], "--episodes counts random episodes, and --search systematic runs none"),
    (["hunt", "--lattice", "--episodes", "5"], "--episodes counts random episodes, and --lattice has a fixed volume"),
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
           "OUT": str(tmp_path / "fresh" / "results"), "EPISODES": "2", "HALF_EPISODES": "2", "VARIANT_EPISODES": "2",
           "SYSTEMATIC_OPTIONS": "--max-states 30", "JOBS": "1"}
    proc = subprocess.run(["bash", str(root / "scripts" / "hunt_paper.sh")], env=env, capture_output=True,
                          text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "fresh" / "results" / "dieudonne-petit.json").is_file()
    rep = json.loads((tmp_path / "fresh" / "results" / "systematic-n11.json").read_text())
    assert "to depth 0 only (asked 1: the state budget (30) was spent)" in rep["systematic"][0]["words"]


def _hunt_until_a_file(tmp_path, sig):
    import os
    import signal
    import subprocess
    import sys
    import time
    from pathlib import Path

    exe = str(Path(sys.executable).parent / "gatherlab")
    out = tmp_path / "found"
    # as from a terminal: SIGINT at its default (a test run in the background inherits it ignored)
    proc = subprocess.Popen([exe, "hunt", "--n", "3", "--movement", "rigid", "--seed", "1", "--episodes", "100000",
                             "--out", str(out), "--json"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, env=os.environ,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    deadline = time.monotonic() + 600  # a hang guard
    while not (out / "non-gathering-n3.json").exists() and time.monotonic() < deadline:
        time.sleep(0.2)
    assert (out / "non-gathering-n3.json").exists(), "the hunt wrote nothing while it ran"
    proc.send_signal({"TERM": signal.SIGTERM, "INT": signal.SIGINT}[sig])
    stdout, stderr = proc.communicate(timeout=600)
    return proc.returncode, stdout, out


def test_sigterm_keeps_the_findings_and_the_summary(tmp_path):
    import json
    code, stdout, out = _hunt_until_a_file(tmp_path, "TERM")
    assert code == 143
    rep = json.loads(stdout)
    assert rep["interrupted"] == 143 and rep["claims"]["theorem"]["status"] == "broken"
    index = json.loads((out / "index.json").read_text())
    assert index["hunts"][0]["summary"]["interrupted"] == 143
    assert index["hunts"][0]["files"]["non-gathering-n3"] == "non-gathering-n3.json"
    assert not list(out.glob(".*.tmp"))  # whole files only


def test_sigint_exits_130(tmp_path):
    code, _, out = _hunt_until_a_file(tmp_path, "INT")
    assert code == 130 and (out / "index.json").exists()


def test_a_second_hunt_adds_to_the_folder(tmp_path):
    import json
    from gatherlab.search import Hunt

    for seed in (1, 2):
        Hunt("dieudonne-petit", "3", movement="rigid", seed=seed, episodes=400, out=tmp_path,
             search="random").run()
    names = sorted(p.name for p in tmp_path.glob("non-gathering-n3*.json"))
    assert names == ["non-gathering-n3-2.json", "non-gathering-n3.json"]
    hunts = json.loads((tmp_path / "index.json").read_text())["hunts"]
    assert [h["seed"] for h in hunts] == [1, 2] and hunts[1]["files"]["non-gathering-n3"] == names[0]
    Hunt("dieudonne-petit", "3", movement="rigid", seed=3, episodes=400, out=tmp_path, search="random",
         overwrite=True).run()
    assert sorted(p.name for p in tmp_path.glob("non-gathering-n3*.json")) == names


def test_the_budget_holds_inside_an_episode_and_the_answer_says_it_was_cut():
    """The wall budget is an outer guard: an episode it ends is counted as cut, and the
    answer says it is incomplete, what was not searched and how to complete it."""
    from gatherlab.search import Hunt
    from gatherlab.search.hunt import format_report

    # an episode of 1,001 robots lasts seconds: the half-second budget ends inside the first one (201 robots
    # made the first episode last about the budget itself, and a budget that ran out between two episodes
    # cut none)
    rep = Hunt("dieudonne-petit", "1001", seed=0, budget=0.5, max_steps=10_000, episodes=3).run()
    assert rep["by_n"][1001]["episodes"] >= 1 and rep["by_n"][1001]["cut"] >= 1
    assert rep["complete"] is False and rep["cut"]["by"] == "the --budget of 0.5 s ran out"
    assert any(line.startswith("the random episodes: ") and "of 3 run to their end" in line
               for line in rep["cut"]["incomplete"])
    assert all(v["status"] in ("broken", "no counterexample in the part searched (incomplete)")
               for v in rep["claims"].values())
    assert rep["head"] == format_report(rep).splitlines()[0]
    first = format_report(rep).splitlines()[0]
    assert first.startswith("hunt: dieudonne-petit-v1, seed 0: INCOMPLETE (the --budget of 0.5 s ran out): ")
    assert first.endswith("run it again without --budget (or with a larger one)")


def test_a_hunt_without_budget_runs_its_episodes_and_is_complete():
    from gatherlab.search import Hunt

    rep = Hunt("dieudonne-petit", "5", seed=4, episodes=7, search="random").run()
    assert rep["by_n"][5]["episodes"] == 7 and rep["complete"] is True and rep["cut"] is None
    assert rep["budget_seconds"] is None and rep["episodes"] == 7


def test_the_async_hunt_honours_the_budget_and_says_it_was_cut(capsys, tmp_path):
    """--budget was silently ignored by the ASYNC hunt: now it is its outer guard,
    and the first line of the answer says the search is incomplete."""
    code, out, _ = run(capsys, "hunt", "--timing", "async", "--n", "3", "--episodes", "1000000", "--budget", "0.5",
                       "--seed", "1", "--out", str(tmp_path))
    first = out.splitlines()[0]
    assert code == 0 and first.startswith("hunt: dieudonne-petit-v1, seed 1: INCOMPLETE (the --budget of 0.5 s "
                                          "ran out): n = 3: ") and "of 1000000 episodes" in first
    code, out, _ = run(capsys, "hunt", "--timing", "async", "--n", "3", "--episodes", "3", "--seed", "1",
                       "--out", str(tmp_path), "--json")
    import json
    rep = json.loads(out)
    assert rep["complete"] is True and rep["volume"][0]["episodes_run"] == 3
