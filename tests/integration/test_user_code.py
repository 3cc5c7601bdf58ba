"""A user's code is bounded (docs/reliability.md): whatever a plugin raises is a
plugin error in one line (a real Ctrl-C is an interrupt), a decision or a run
past its time limit is a ``timeout:`` error (a sweep's row ``error: timeout``),
a plugin's prints never reach ``--json``, and worker processes stop quietly on a
signal and end with the process that started them, even when it is killed with
``kill -9``."""
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

BIN = Path(sys.executable).parent / "gatherlab"
PLUGINS = '''
import time


class Sleepy:
    def compute(self, view, kernel):
        time.sleep(10**6)


class Stubborn:  # loops, and swallows every exception thrown at it
    def compute(self, view, kernel):
        while True:
            try:
                while True:
                    pass
            except BaseException:
                pass


class Slow:  # five seconds on its first decision, then a centre of mass
    calls = 0

    def compute(self, view, kernel):
        Slow.calls += 1
        if Slow.calls == 1:
            time.sleep(6)
        return (sum(p[0] for p in view.points) / len(view.points), sum(p[1] for p in view.points) / len(view.points))


class Interrupts:
    def compute(self, view, kernel):
        raise KeyboardInterrupt("raised by the plugin itself")


class Exits:
    def compute(self, view, kernel):
        raise GeneratorExit


class Odd(BaseException):
    pass


class RaisesOdd:
    def compute(self, view, kernel):
        raise Odd("not an Exception")


class Marks:  # says it has begun (a file "started"), then sleeps
    def compute(self, view, kernel):
        open("started", "w").close()
        time.sleep(10**6)


class Talks:
    def compute(self, view, kernel):
        print("hello from the plugin")
        return view.points[view.me]
'''


@pytest.fixture
def here(tmp_path):
    (tmp_path / "plug.py").write_text(PLUGINS)
    return tmp_path


def cli(*argv, cwd, timeout=300):
    return subprocess.run([str(BIN), *map(str, argv)], cwd=cwd, capture_output=True, text=True, timeout=timeout)


def refused(p, *words):
    lines = p.stderr.strip().splitlines()
    assert p.returncode == 2 and lines and lines[-1].startswith("gatherlab: error: "), p.stderr[-2000:]
    assert "Traceback" not in p.stderr, p.stderr[-2000:]
    for w in words:
        assert w in lines[-1], lines[-1]
    return lines[-1]


@pytest.mark.parametrize("name, said", [
    ("Interrupts", "raised KeyboardInterrupt: raised by the plugin itself on the view points="),
    ("Exits", "raised GeneratorExit on the view points="),
    ("RaisesOdd", "raised Odd: not an Exception on the view points="),
])
def test_whatever_a_plugin_raises_is_its_error(here, name, said):
    p = cli("run", "--n", "3", "--algorithm", f"plug.py:{name}", cwd=here)
    assert len(p.stderr.strip().splitlines()) == 1
    refused(p, f"algorithm plug.py:{name} {said}")


def _wait_for(path: Path, proc) -> None:
    deadline = time.monotonic() + 600  # a hang guard, not a speed check
    while not path.exists() and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
    assert path.exists(), "the plugin never began"


def test_a_real_ctrl_c_in_a_plugin_is_an_interrupt(here):
    proc = subprocess.Popen([str(BIN), "run", "--n", "3", "--algorithm", "plug.py:Marks"], cwd=here,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    _wait_for(here / "started", proc)
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 130 and err.strip() == "gatherlab: interrupted", err


@pytest.mark.parametrize("name", ["Sleepy", "Stubborn"])
def test_a_decision_past_its_time_limit_is_a_timeout(here, name):
    p = cli("run", "--n", "3", "--algorithm", f"plug.py:{name}", "--decision-time-limit", "1", cwd=here)
    line = refused(p, f"timeout: algorithm plug.py:{name}", "raise the limit with --decision-time-limit")
    # stopped by the limit, or (a plugin that catches every stop) ended 5 s later
    assert ": one decision took more than 1 s" in line or (
        name == "Stubborn" and "decision went on 5 s past its limit of 1 s, catching every attempt" in line), line


def test_a_long_decision_is_reported_while_it_is_waited_for(here):
    p = cli("run", "--n", "3", "--algorithm", "plug.py:Slow", "--max-instants", "5", "--decision-time-limit", "60",
            cwd=here)
    assert p.returncode == 0, p.stderr
    waiting = [line for line in p.stderr.splitlines() if line.startswith("gatherlab: waiting for")]
    assert waiting and "algorithm plug.py:Slow's decision: 5 s (it is stopped at 60 s: --decision-time-limit)" \
        in waiting[0], p.stderr


def test_a_run_past_its_time_limit_is_a_timeout(here):
    refused(cli("run", "--n", "3", "--algorithm", "plug.py:Sleepy", "--time-limit", "1", cwd=here),
            "timeout: algorithm plug.py:Sleepy: the run took more than 1 s", "--time-limit")
    # and a built-in algorithm's long run too (exact arithmetic, 20,001 robots: some 15 s here, where the
    # 2,001 robots this test once ran took 0.9 s on an idle machine, under the limit)
    refused(cli("run", "--n", "20001", "--arithmetic", "exact", "--time-limit", "1", cwd=here),
            "timeout: the run of n = 20001 robots: the run took more than 1 s")


@pytest.mark.parametrize("bad", ["0", "-1", "nan", "inf", "1e9"])
def test_time_limits_are_checked(here, bad):
    for option in ("--time-limit", "--decision-time-limit"):
        refused(cli("run", "--n", "3", option, bad, cwd=here), option)


def test_a_sweep_row_of_a_plugin_that_never_returns_is_a_timeout(here):
    (here / "s.toml").write_text('seeds = 2\n[fixed]\nalgorithm = "plug.py:Sleepy"\nn = 3\n')
    p = cli("sweep", "s.toml", "--out", "o", "--trust", "--jobs", "2", "--decision-time-limit", "1", cwd=here)
    assert p.returncode == 0, p.stderr
    from gatherlab.experiments.sweep import read
    df = read(here / "o")
    assert list(df.outcome) == ["error", "error"]
    assert all(e.startswith("timeout: algorithm plug.py:Sleepy: one decision took more than 1 s") for e in df.error)


def test_a_plugin_print_does_not_corrupt_json(here):
    p = cli("run", "--n", "3", "--algorithm", "plug.py:Talks", "--max-instants", "3", "--json", cwd=here)
    assert p.returncode == 0, p.stderr
    assert json.loads(p.stdout)["outcome"] == "not gathered within budget"
    assert "hello from the plugin" in p.stderr


def _family(pid: int) -> set:
    """The pids of ``pid``'s descendants."""
    out, todo = set(), [pid]
    while todo:
        p = todo.pop()
        try:
            kids = Path(f"/proc/{p}/task/{p}/children").read_text().split()
        except OSError:
            continue
        for k in map(int, kids):
            if k not in out:
                out.add(k)
                todo.append(k)
    return out


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


@pytest.mark.skipif(not Path("/proc/self/task").exists(), reason="needs Linux's /proc")
def test_a_sweep_killed_with_sigkill_takes_its_workers_with_it(here):
    (here / "long.toml").write_text("seeds = 100000\n[fixed]\nn = 41\n")
    proc = subprocess.Popen([str(BIN), "sweep", "long.toml", "--out", "o", "--jobs", "2", "--quiet"], cwd=here,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 600  # a hang guard, not a speed check
        family: set = set()
        while time.monotonic() < deadline and len(family) < 3:  # a fork server and its two workers at least
            time.sleep(0.2)
            family = _family(proc.pid)
        assert len(family) >= 3, family
        proc.kill()
        proc.wait(60)
        deadline = time.monotonic() + 600  # a hang guard, not a speed check
        while time.monotonic() < deadline and any(_alive(p) for p in family):
            time.sleep(0.2)
        left = [p for p in family if _alive(p)]
        assert not left, f"still running after the sweep was killed: {left}"
    finally:
        for p in _family(proc.pid) | {proc.pid}:
            try:
                os.kill(p, signal.SIGKILL)
            except OSError:
                pass


@pytest.mark.parametrize("sig, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_an_interrupted_hunt_prints_no_worker_traceback(here, sig, code):
    proc = subprocess.Popen([str(BIN), "hunt", "--n", "5-9", "--jobs", "2", "--search", "random", "--out", "h"],
                            cwd=here, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)
    deadline = time.monotonic() + 600  # a hang guard, not a speed check
    while len(_family(proc.pid)) < 2 and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.1)  # (its worker processes: the hunt is under way)
    time.sleep(1)
    os.killpg(proc.pid, sig)  # as Ctrl-C does: the whole process group
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == code, err[-2000:]
    assert "Traceback" not in err and "Interrupted" not in err, err[-3000:]


def test_sigterm_of_a_run_with_a_trace_keeps_the_old_trace(here):
    (here / "t.jsonl").write_text("old trace\n")
    proc = subprocess.Popen([str(BIN), "run", "--n", "3", "--algorithm", "plug.py:Marks", "--trace", "t.jsonl"],
                            cwd=here, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    _wait_for(here / "started", proc)
    proc.send_signal(signal.SIGTERM)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 143 and err.strip() == "gatherlab: interrupted (SIGTERM)", err
    assert (here / "t.jsonl").read_text() == "old trace\n"
    assert [p.name for p in here.iterdir() if p.name.startswith(".")] == []  # no half-written trace


def test_check_algorithm_of_a_plugin_past_its_time_limit_is_a_timeout(here):
    """A timeout is an error, never a check's counter-example (exit 1) or a pass."""
    refused(cli("check-algorithm", "plug.py:Sleepy", "--decision-time-limit", "1", cwd=here),
            "timeout: algorithm plug.py:Sleepy", "one decision took more than 1 s")
