"""gatherlab.guard: time limits strike where they must and nowhere else, an
enclosing or foreign timer is kept, and worker processes get the limits of the
process that started them."""
import concurrent.futures as cf
import multiprocessing as mp
import signal
import threading
import time

import pytest

from gatherlab import guard
from gatherlab.inputs import limits, raised_limits


@pytest.fixture(autouse=True)
def fresh_limits():
    old = guard.set_time_limits(decision=60.0, run=None, quiet=True)
    yield
    guard.set_time_limits(**{k: getattr(old, k) for k in ("decision", "run", "quiet")})
    signal.setitimer(signal.ITIMER_REAL, 0, 0)


def spin(seconds):
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        pass


def test_a_decision_past_its_limit_is_stopped():
    guard.set_time_limits(decision=0.2)
    with pytest.raises(guard.OutOfTime) as e:
        with guard.decision("a test"):
            spin(30)
    assert e.value.kind == "decision" and e.value.limit == 0.2
    assert issubclass(guard.OutOfTime, BaseException) and not issubclass(guard.OutOfTime, Exception)
    assert signal.getitimer(signal.ITIMER_REAL) == (0.0, 0.0) and not guard._stack  # nothing left armed


def test_a_sleep_is_stopped_too():
    guard.set_time_limits(decision=0.2)
    with pytest.raises(guard.OutOfTime):
        with guard.decision("a test"):
            time.sleep(30)


def test_a_decision_within_its_limit_leaves_nothing_armed():
    for _ in range(100):
        with guard.decision("a test"):
            pass
    assert signal.getitimer(signal.ITIMER_REAL) == (0.0, 0.0) and not guard._stack


def test_a_run_limit_strikes_inside_a_decision():
    guard.set_time_limits(decision=30, run=0.3)
    with pytest.raises(guard.OutOfTime) as e:
        with guard.run_limit():
            with guard.decision("a test"):
                spin(30)
    assert e.value.kind == "run" and e.value.limit == 0.3


def test_a_run_limit_goes_on_after_its_decisions():
    guard.set_time_limits(decision=30, run=0.5)
    with pytest.raises(guard.OutOfTime) as e:
        with guard.run_limit():
            for _ in range(1000):
                with guard.decision("a test"):
                    spin(0.001)
            spin(30)
    assert e.value.kind == "run"


def test_a_foreign_timer_is_kept():
    fired = []
    old = signal.signal(signal.SIGALRM, lambda s, f: fired.append(time.monotonic()))
    try:
        signal.setitimer(signal.ITIMER_REAL, 0.4, 0)
        t0 = time.monotonic()
        with guard.decision("a test"):
            spin(0.05)
        assert not fired
        spin(1.5)
        assert len(fired) == 1 and fired[0] - t0 >= 0.35  # its own moment, not ours
    finally:
        signal.signal(signal.SIGALRM, old)


def test_no_limit_no_timer():
    guard.set_time_limits(decision=None)
    with guard.decision("a test"):
        assert signal.getitimer(signal.ITIMER_REAL) == (0.0, 0.0)


def test_a_thread_is_stopped_by_the_watchdog():
    guard.set_time_limits(decision=0.3)
    got = []

    def work():
        try:
            with guard.decision("a test"):
                spin(30)
        except guard.OutOfTime as e:
            got.append(e)
    t = threading.Thread(target=work)
    t.start()
    t.join(60)
    assert not t.is_alive() and len(got) == 1 and not guard._threads


def _limits_in_worker(_):
    return limits().max_robots, guard.time_limits().decision, guard.time_limits().run


def test_worker_processes_get_the_limits_of_their_parent():
    guard.set_time_limits(decision=7.5, run=99.0)
    with raised_limits(max_robots=12345):
        state = guard.worker_state()
        ctx = mp.get_context("forkserver")
        with cf.ProcessPoolExecutor(1, mp_context=ctx, initializer=guard.worker_init, initargs=(state,)) as ex:
            assert ex.submit(_limits_in_worker, 0).result(timeout=120) == (12345, 7.5, 99.0)


def test_nested_limits_never_leak_an_alarm():
    """A run limit that comes due while a decision's alarm is pushed or popped
    (a stress of the moments in between) leaves nothing armed behind it."""
    import random
    rng = random.Random(7)
    for _ in range(300):
        guard.set_time_limits(decision=rng.choice([0.01, 0.03, 5.0]), run=rng.uniform(0.005, 0.05))
        with pytest.raises(guard.OutOfTime):
            with guard.run_limit():
                while True:
                    try:
                        with guard.decision("a test"):
                            sum(range(rng.randint(1, 3000)))
                    except guard.OutOfTime as e:
                        if e.kind == "run":
                            raise
        assert not guard._stack and signal.getitimer(signal.ITIMER_REAL) == (0.0, 0.0)


def test_a_stop_that_comes_late_is_not_a_hard_stop(tmp_path):
    """The handler runs late when the code was in one long C call (here: SIGALRM
    blocked for 6 s): its first stop is raised, the process is not ended."""
    import subprocess
    import sys
    script = (
        "import signal, time\n"
        "from gatherlab import guard\n"
        "guard.allow_hard_stop(True)\n"
        "guard.set_time_limits(decision=0.2)\n"
        "try:\n"
        "    with guard.decision('a test'):\n"
        "        signal.pthread_sigmask(signal.SIG_BLOCK, [signal.SIGALRM])\n"
        "        time.sleep(6)\n"
        "        signal.pthread_sigmask(signal.SIG_UNBLOCK, [signal.SIGALRM])\n"
        "        time.sleep(30)\n"
        "except guard.OutOfTime:\n"
        "    print('stopped')\n")
    p = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0 and p.stdout.strip() == "stopped", (p.returncode, p.stdout, p.stderr)


def test_a_thread_keeps_its_run_limit_across_decisions():
    guard.set_time_limits(decision=5.0, run=0.5)
    got = []

    def work():
        try:
            with guard.run_limit():
                while True:
                    with guard.decision("a test"):
                        spin(0.01)
        except guard.OutOfTime as e:
            got.append(e.kind)
    t = threading.Thread(target=work)
    t.start()
    t.join(60)
    assert not t.is_alive() and got == ["run"] and not guard._threads


def test_a_command_leaves_no_signal_and_no_limit_behind(capsys):
    from gatherlab.cli import main
    guard.note_signal(signal.SIGINT)
    with pytest.raises(SystemExit):
        main(["run", "--n", "3", "--seed", "1", "--decision-time-limit", "7", "--time-limit", "9"])
    assert not guard.signalled() and guard.time_limits().decision == 60.0 and guard.time_limits().run is None
    assert not guard._stack and signal.getitimer(signal.ITIMER_REAL) == (0.0, 0.0)


def _sleep(seconds: float) -> float:
    time.sleep(seconds)
    return seconds


@pytest.mark.parametrize("interrupted", [True, False])
def test_a_stopped_pool_leaves_no_thread_of_its_own(interrupted):
    """Interrupted, the pool's workers are stopped at once, and its own thread has
    ended when stop_pool returns: a thread left running closes its wake-up pipe
    while the interpreter's exit writes to it ("Exception ignored ... Bad file
    descriptor" after a clean Ctrl-C, as a loaded machine showed)."""
    ex = cf.ProcessPoolExecutor(2, mp_context=mp.get_context("spawn"), initializer=guard.worker_init)
    futures = [ex.submit(_sleep, 0.01 if not interrupted else 600) for _ in range(4)]
    thread = None
    while thread is None:  # (the pool starts its thread with its first task)
        thread = ex._executor_manager_thread
    if not interrupted:
        assert [f.result() for f in futures] == [0.01] * 4
    processes = list(ex._processes.values())
    guard.stop_pool(ex, interrupted)
    assert not thread.is_alive()
    assert not any(p.is_alive() for p in processes)
    if interrupted:
        assert all(f.done() for f in futures)  # given up, never waited for
