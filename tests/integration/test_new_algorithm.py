"""`gatherlab new-algorithm NAME`: the plugin template."""
import subprocess
import sys


def cli(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "gatherlab", *args], capture_output=True, text=True, cwd=cwd)


def test_new_algorithm_writes_a_plugin_that_passes_check_algorithm(tmp_path):
    """The template: a file check-algorithm passes as written, which runs, and
    which is never overwritten; a bad NAME is one line, exit 2."""
    p = cli("new-algorithm", "my-rule", cwd=tmp_path)
    assert p.returncode == 0 and "wrote my_rule.py (class MyRule)" in p.stdout, p.stderr
    check = cli("check-algorithm", "my_rule.py:MyRule", cwd=tmp_path)
    assert check.returncode == 0 and check.stdout.count("pass ") == 6, check.stdout
    run = cli("run", "--algorithm", "my_rule.py:MyRule", "--n", "5", "--seed", "2", "--arithmetic", "exact",
              "--check-claims", cwd=tmp_path)
    assert run.returncode == 0 and "claims: every monitored claim held" in run.stdout, run.stdout + run.stderr
    before = (tmp_path / "my_rule.py").read_text()
    again = cli("new-algorithm", "my-rule", cwd=tmp_path)
    assert again.returncode == 2 and "exists" in again.stderr and (tmp_path / "my_rule.py").read_text() == before
    for bad in ("1x", "a b", "class", "x" * 70, "None", "True", "decision", "json", "random", "print"):
        q = cli("new-algorithm", bad, cwd=tmp_path)
        assert q.returncode == 2 and q.stderr.count("\n") == 1 and "new-algorithm" in q.stderr, (bad, q.stderr)
    q = cli("new-algorithm", "other", "--dir", str(tmp_path / "missing"), cwd=tmp_path)
    assert q.returncode == 2 and "is not a folder" in q.stderr
