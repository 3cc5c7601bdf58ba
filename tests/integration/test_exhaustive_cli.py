"""``gatherlab hunt --timing async --search exhaustive``: its answer, its
certificates, its refusals."""
import json

import pytest

from gatherlab.cli import main


def run(capsys, *argv):
    with pytest.raises(SystemExit) as e:
        main(list(argv))
    out = capsys.readouterr()
    return e.value.code, out.out, out.err


def test_the_exhaustive_hunt_writes_a_certificate_certify_accepts(capsys, tmp_path):
    code, out, _ = run(capsys, "hunt", "--algorithm", "viglietta-2", "--n", "2", "--timing", "async",
                       "--async-model", "full", "--movement", "rigid", "--search", "exhaustive", "--jobs", "1",
                       "--out", str(tmp_path))
    lines = out.splitlines()
    assert code == 0 and lines[0] == ("exhaustive search: viglietta-2-v1: complete (no budget cut it: every volume "
                                      "below was searched as stated)")
    assert lines[1].startswith("n = 2: the two-robot start with every assignment of its 2 lights")
    assert "every depth" in lines[1] and "1 of them fair" in lines[1] and lines[1].endswith(
        "found non-gathering (18 events)")
    cert = tmp_path / "exhaustive-non-gathering-n2.json"
    assert lines[2] == f"certificate: {cert}"
    code, out, _ = run(capsys, "certify", str(cert))
    assert code == 0 and out.startswith("valid: a fair ASYNC loop (full)")
    code, out, _ = run(capsys, "hunt", "--algorithm", "viglietta-3", "--n", "2", "--timing", "async",
                       "--async-model", "full", "--movement", "rigid", "--search", "exhaustive", "--jobs", "1",
                       "--out", str(tmp_path), "--json")
    rep = json.loads(out)
    assert code == 0 and rep["complete"] and rep["certificates"] == {}
    assert rep["volume"][0]["closed"] and rep["volume"][0]["timing"] == "full"
    assert rep["volume"][0]["components"] >= 1 and rep["volume"][0]["fair_components"] == 0


def test_ssync_instants_of_the_event_core(capsys, tmp_path):
    """--timing ssync --search exhaustive: every SSYNC instant as events of the core;
    the right-isosceles loop of Algorithm 1 (one robot an instant) is a fair cycle."""
    code, out, _ = run(capsys, "hunt", "--n", "3", "--search", "exhaustive", "--movement", "rigid", "--box", "1",
                       "--jobs", "1", "--out", str(tmp_path))
    lines = out.splitlines()
    assert code == 0 and "SSYNC instants" in lines[1] and "every depth" in lines[1]
    assert "found non-gathering" in lines[1]
    code, out, _ = run(capsys, "certify", str(tmp_path / "exhaustive-non-gathering-n3.json"))
    assert code == 0 and out.startswith("valid: ")


@pytest.mark.parametrize("argv, message", [
    (["--search", "exhaustive", "--reads", "safe"], "--reads applies to --timing async only"),
    (["--timing", "async", "--cuts", "1/2"], "--cuts applies to --search exhaustive"),
    (["--timing", "async", "--search", "exhaustive", "--cuts", "3/2"], "strictly between 0 and 1"),
    (["--timing", "async", "--search", "exhaustive", "--k", "0"], "k (k-ASYNC) must be a whole number >= 1"),
    (["--timing", "ssync", "--search", "exhaustive", "--k", "1"], "--k and --k-fair bound ASYNC cycles"),
    (["--timing", "async", "--search", "exhaustive", "--k", "1", "--crash", "1", "--n", "3"],
     "--crash with --k or --k-fair is not searched"),
    (["--timing", "async", "--search", "exhaustive", "--episodes", "5"], "--episodes does not apply to --search "
                                                                         "exhaustive"),
    (["--timing", "async", "--search", "exhaustive", "--max-memory", "0"], "--max-memory must be a number"),
    (["--timing", "async", "--search", "systematic"], "--search systematic does not apply to --timing async"),
    (["--timing", "async", "--search", "exhaustive", "--n", "9"], "at most 6"),
    (["--search", "exhaustive", "--frames", "global"], "which global frames do not allow"),
])
def test_refused_in_one_line(capsys, tmp_path, argv, message):
    code, _, err = run(capsys, "hunt", "--n", "3", *argv, "--out", str(tmp_path))
    assert code == 2 and message in err and err.count("\n") == 1, err


def test_a_second_search_keeps_the_first_s_certificate(capsys, tmp_path):
    argv = ["hunt", "--algorithm", "viglietta-2", "--n", "2", "--timing", "async", "--async-model", "full",
            "--movement", "rigid", "--search", "exhaustive", "--jobs", "1", "--out", str(tmp_path)]
    assert run(capsys, *argv)[0] == 0 and run(capsys, *argv)[0] == 0
    names = sorted(p.name for p in tmp_path.glob("exhaustive-*.json"))
    assert names == ["exhaustive-non-gathering-n2-2.json", "exhaustive-non-gathering-n2.json"]
    assert run(capsys, *argv, "--overwrite")[0] == 0
    assert sorted(p.name for p in tmp_path.glob("exhaustive-*.json")) == names


@pytest.mark.parametrize("flag", [["--seed", "3"], ["--stops", "all"], ["--lookahead", "3"], ["--max-steps", "9"],
                                  ["--partial-depth", "1"]])
def test_options_of_other_searches_are_refused(capsys, tmp_path, flag):
    code, _, err = run(capsys, "hunt", "--timing", "async", "--search", "exhaustive", *flag, "--out", str(tmp_path))
    assert code == 2 and f"{flag[0]} does not apply to --search exhaustive" in err
