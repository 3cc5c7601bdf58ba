"""Bounds on a user's code, and the signals that stop gatherlab.

* :class:`TimeLimits`: how long one decision of a plugin may take
  (``--decision-time-limit``, 60 s unless changed) and how long one run may take
  (``--time-limit``, none unless given). :func:`decision` and :func:`run_limit`
  enforce them with the real-time interval timer (``SIGALRM``) of the process's
  main thread; past the limit the code is stopped by :class:`OutOfTime`, which
  derives from ``BaseException`` so that a plugin's ``except Exception`` cannot
  swallow it (and it is raised again every fifth of a second until it gets
  through). While a decision is waited for, a line every few seconds says so
  (unless quiet). A limit is an outer guard: what it stops is an error, never an
  answer.
* :func:`note_signal` / :func:`signalled`: whether a real SIGINT or SIGTERM
  reached this process, so that a plugin that raises ``KeyboardInterrupt`` itself
  is reported as a plugin error, not as Ctrl-C.
* :func:`worker_state` / :func:`worker_init`: what a worker process must share
  with the process that started it (the input limits, the time limits, quiet or
  not), and the set-up of a worker: Ctrl-C and SIGTERM stop it without a
  traceback, warnings are shown as gatherlab's or not at all, and it ends when
  the process that started it dies (even of ``kill -9``).
"""
from __future__ import annotations

import contextlib
import dataclasses
import os
import signal
import sys
import threading
import time
import warnings

from .errors import GatherlabError
from .inputs import limits, set_limits

#: how often a wait for a decision is reported, in seconds
PROGRESS_EVERY = 5.0
#: how long code may go on catching the stop of its time limit before its process is ended (when it may be:
#: gatherlab's command line and its worker processes, never a Python session that called gatherlab)
GRACE = 5.0
_hard_stop = False


def allow_hard_stop(allowed: bool = True) -> None:
    """Let a time limit end this process when the code it stops catches every
    attempt (the command line and worker processes do; see :data:`GRACE`)."""
    global _hard_stop
    _hard_stop = allowed


@dataclasses.dataclass(frozen=True)
class TimeLimits:
    """Wall-clock bounds on a user's code (seconds; None: no bound)."""

    #: one decision (one ``compute``) of a plugin algorithm
    decision: float | None = 60.0
    #: one whole run (``run``, a sweep's row)
    run: float | None = None
    #: no line while a decision is waited for
    quiet: bool = False

    def __post_init__(self):
        for name in ("decision", "run"):
            v = getattr(self, name)
            if v is not None and (isinstance(v, bool) or not isinstance(v, (int, float)) or not 0 < v < 10**7):
                option = "--decision-time-limit" if name == "decision" else "--time-limit"
                raise GatherlabError(f"{option} must be a number of seconds > 0 (at most 10^7), got {v!r}")


_time_limits = TimeLimits()


def time_limits() -> TimeLimits:
    return _time_limits


def set_time_limits(**changes) -> TimeLimits:
    """Change some time limits (``decision=``, ``run=``, ``quiet=``); the previous ones."""
    global _time_limits
    old, _time_limits = _time_limits, dataclasses.replace(_time_limits, **changes)
    return old


class OutOfTime(BaseException):
    """Raised inside the code that ran past a time limit (see the module docstring)."""

    kind = "decision"

    def __init__(self, kind: str | None = None, limit: float | None = None):
        super().__init__(kind, limit)
        self.kind, self.limit = kind or type(self).kind, limit


class _DecisionOutOfTime(OutOfTime):
    kind = "decision"  # (a watchdog raises the class: its kind says which limit struck)


class _RunOutOfTime(OutOfTime):
    kind = "run"


class Timeout(GatherlabError):
    """The error of a time limit: never an answer (a certifier or a check re-raises it, never counts it)."""


def _main_thread() -> bool:
    return threading.current_thread() is threading.main_thread() and hasattr(signal, "setitimer")


class _Entry:
    __slots__ = ("kind", "limit", "deadline", "start", "every", "waiting", "what", "raised")

    def __init__(self, kind, limit, start, every, waiting, what):
        self.kind, self.limit, self.deadline, self.start = kind, limit, start + limit, start
        self.every, self.waiting, self.what = every, waiting, what
        self.raised: float | None = None  # when its stop was first raised


_stack: list[_Entry] = []  # the alarms in force, outermost first
_previous: list = [None]   # the SIGALRM handler that was there before ours (called when none of ours is due)
_foreign: list = []        # a timer set outside gatherlab while ours run: (deadline, interval)
_installed: list = []      # our handler was installed once
_busy = False              # an alarm is being pushed or popped (the handler must not raise then)


def _due() -> _Entry:
    return min(_stack, key=lambda e: e.deadline)


def _arm(now: float) -> None:
    """Arm the timer for the next alarm; if one is due already, strike now (guard's own code calls this only
    where the alarms are in order, so a stop raised here leaves nothing behind)."""
    top, due = _stack[-1], _due()
    if now >= due.deadline - 1e-3:
        _strike(due, now)
    step = due.deadline - now
    if top.every is not None:
        step = min(step, top.every - (now - top.start) % top.every)
    signal.setitimer(signal.ITIMER_REAL, max(step, 1e-6), 0)


def _strike(due: _Entry, now: float) -> None:
    """Raise the stop of an alarm that is due (or end the process: see :data:`GRACE`)."""
    if due.raised is None:
        due.raised = now
    elif now - due.raised > GRACE and _hard_stop:  # code that swallowed every stop for GRACE s: it ends
        option = "--decision-time-limit" if due.kind == "decision" else "--time-limit"
        print(f"gatherlab: error: timeout: {due.what} went on {GRACE:g} s past its limit of {due.limit:g} s, "
              f"catching every attempt to stop it: stopped hard (raise the limit with {option})",
              file=sys.stderr, flush=True)
        os._exit(2)
    signal.setitimer(signal.ITIMER_REAL, 0.2, 0.2)  # again and again, until it gets through
    raise OutOfTime(due.kind, due.limit)


def _on_alarm(signum, frame):
    if not _stack:  # not ours: the handler that was there before
        prev = _previous[0]
        if callable(prev):
            prev(signum, frame)
        return
    now = time.monotonic()
    if _busy or (frame is not None and frame.f_code.co_filename == __file__):
        # in the middle of pushing or popping an alarm (even at the first instruction of __exit__, before
        # it could mark itself busy): raising there would leave an alarm behind. Come back in a moment
        # (or the push or pop, which looks at the clock when it is done, strikes first).
        signal.setitimer(signal.ITIMER_REAL, 0.01, 0)
        return
    due = _due()
    if now >= due.deadline - 1e-3:
        _strike(due, now)
    top = _stack[-1]
    if top.waiting and top.every is not None and now - top.start >= top.every * 0.999:
        print(f"gatherlab: waiting for {top.what}: {now - top.start:.0f} s (it is stopped at {top.limit:g} s: "
              f"--decision-time-limit)", file=sys.stderr, flush=True)
    _arm(now)


class _alarm:
    """SIGALRM after ``limit`` seconds, or when an enclosing alarm comes due
    first (a run's limit strikes inside a decision too), with a
    line on stderr every ``every`` seconds before (``waiting``); a timer set outside
    gatherlab is kept. One handler serves every alarm (installing a handler costs
    more than a decision of a small plugin)."""

    __slots__ = ("entry",)

    def __init__(self, kind: str, limit: float, every: float | None, waiting: bool = False, what: str = "the code"):
        self.entry = _Entry(kind, limit, time.monotonic(), every, waiting, what)

    def __enter__(self):
        global _busy
        start = self.entry.start
        _busy = True
        try:
            self._push(start)
            _busy = False
            _arm(start)
        except BaseException:  # (an enclosing alarm came due right here: this one never began)
            self.__exit__(None, None, None)
            raise
        return self

    def _push(self, start) -> None:
        if not _stack:
            delay, interval = signal.getitimer(signal.ITIMER_REAL)
            if delay or interval:
                _foreign.append((start + delay if delay else 0.0, interval))
            # (looking at the handler costs ten times arming the timer: only at first, or when a timer of
            # someone else's is armed, whose handler may have replaced ours)
            if not _installed or delay or interval:
                if signal.getsignal(signal.SIGALRM) is not _on_alarm:
                    _previous[0] = signal.signal(signal.SIGALRM, _on_alarm)
                _installed.append(True)
        _stack.append(self.entry)

    def __exit__(self, *exc):
        global _busy
        _busy = True
        try:
            signal.setitimer(signal.ITIMER_REAL, 0, 0)
            for i in range(len(_stack) - 1, -1, -1):  # its own entry (by identity), wherever it is
                if _stack[i] is self.entry:
                    del _stack[i]
                    break
        finally:
            _busy = False
        if _stack:  # the enclosing alarm goes on (at once if it came due meanwhile)
            _arm(time.monotonic())
        elif _foreign:  # a timer of someone else's goes on
            deadline, interval = _foreign.pop()
            left = deadline - time.monotonic() if deadline else 0.0
            signal.setitimer(signal.ITIMER_REAL, max(left, 1e-6) if deadline else 0.0, interval)
        return False


def reset() -> None:
    """Disarm every alarm of this process and forget its signals (a command's end)."""
    global _busy
    _busy = False
    _stack.clear()
    _foreign.clear()
    _signals.clear()
    if _main_thread():
        signal.setitimer(signal.ITIMER_REAL, 0, 0)
        if _installed and signal.getsignal(signal.SIGALRM) is _on_alarm:
            signal.signal(signal.SIGALRM, _previous[0] if _previous[0] is not None else signal.SIG_DFL)
        _installed.clear()


# A thread other than the main one (a Dask worker's) has no signals: a watchdog
# thread raises OutOfTime in it (between two bytecodes: a C call such as
# time.sleep ends first).
_threads: dict[int, list] = {}  # thread id -> its alarms, outermost first: [deadline, kind, fired]
_threads_lock = threading.Lock()
_watchdog: list = []


def _watchdog_loop() -> None:
    import ctypes
    while True:
        time.sleep(0.1)
        now = time.monotonic()
        with _threads_lock:
            for tid, alarms in _threads.items():
                if not alarms:
                    continue
                due = min(alarms, key=lambda a: a[0])
                if now >= due[0]:
                    frame = sys._current_frames().get(tid)
                    if frame is not None and frame.f_code.co_filename == __file__:
                        continue  # (taking an alarm down: at the next look)
                    cls = _RunOutOfTime if due[1] == "run" else _DecisionOutOfTime
                    ctypes.pythonapi.PyThreadState_SetAsyncExc(ctypes.c_ulong(tid), ctypes.py_object(cls))
                    due[0] = now + 0.2  # again, until it gets through (only while this alarm is in force)


class _thread_alarm:
    """An alarm of a thread other than the main one (see the watchdog)."""

    __slots__ = ("mine",)

    def __init__(self, limit: float, kind: str = "decision"):
        self.mine = [time.monotonic() + limit, kind, False]

    def __enter__(self):
        with _threads_lock:
            if not _watchdog:
                _watchdog.append(threading.Thread(target=_watchdog_loop, name="gatherlab-time-limits", daemon=True))
                _watchdog[0].start()
            _threads.setdefault(threading.get_ident(), []).append(self.mine)
        return self

    def __exit__(self, *exc):
        while True:  # (a stop delivered while this alarm is taken down belongs to it: taken down anyway)
            try:
                with _threads_lock:  # under the lock: the watchdog never raises in a thread once its alarm ended
                    alarms = _threads.get(threading.get_ident(), [])
                    for i in range(len(alarms) - 1, -1, -1):
                        if alarms[i] is self.mine:
                            del alarms[i]
                            break
                    if not alarms:
                        _threads.pop(threading.get_ident(), None)
                break
            except OutOfTime:
                continue
        return False


_NOTHING = contextlib.nullcontext()


def decision(what: str):
    """One decision of a user's code, as a context manager (``what`` names it in
    the waiting lines and errors)."""
    limit = _time_limits.decision
    if limit is None:
        return _NOTHING
    if not _main_thread():
        return _thread_alarm(limit)
    return _alarm("decision", limit, PROGRESS_EVERY, not _time_limits.quiet, what)


def run_limit():
    """One run, within ``--time-limit`` (if one is given), as a context manager:
    past it, :class:`OutOfTime` is raised wherever the run is."""
    limit = _time_limits.run
    if limit is None:
        return _NOTHING
    if not _main_thread():
        return _thread_alarm(limit, "run")
    return _alarm("run", limit, None, what="the run")


def timeout_error(e: OutOfTime, what: str, kind: str | None = None) -> Timeout:
    """The one-line error of a time limit (it starts ``timeout:``, as a sweep's row error does)."""
    kind = kind or e.kind
    limit = e.limit or (_time_limits.decision if kind == "decision" else _time_limits.run)
    option = "--decision-time-limit" if kind == "decision" else "--time-limit"
    span = "one decision" if kind == "decision" else "the run"
    return Timeout(f"timeout: {what}: {span} took more than {limit:g} s (raise the limit with {option})")


# -- signals ---------------------------------------------------------------------
_signals: list[int] = []


def note_signal(signum: int) -> None:
    """Record that a real signal reached this process (the handlers call it)."""
    _signals.append(signum)


def signalled() -> bool:
    """Whether a real SIGINT or SIGTERM reached this process."""
    return bool(_signals)


class Terminated(BaseException):
    """SIGTERM, as an exception: the command's ``finally`` blocks run (a half-written file is removed)."""

    from_signal = True


def on_sigterm(signum, frame):
    """The SIGTERM handler of gatherlab's commands."""
    note_signal(signum)
    raise Terminated


def on_sigint(signum, frame):
    """The SIGINT handler of gatherlab's commands: Ctrl-C, recorded, as KeyboardInterrupt."""
    note_signal(signum)
    raise KeyboardInterrupt


# -- worker processes ------------------------------------------------------------
def worker_state() -> dict:
    """What a worker must share with this process (pass it to :func:`worker_init`)."""
    return {"limits": dataclasses.asdict(limits()), "time_limits": dataclasses.asdict(_time_limits),
            "parent": os.getpid(), "warnings": _warnings_shown()}


def _warnings_shown() -> bool:
    return not _time_limits.quiet


def worker_init(state: dict | None = None) -> None:
    """Set up a worker process (a pool's ``initializer``; a Dask task calls it first)."""
    # Ctrl-C goes to the whole process group, and the pool's owner stops its workers with
    # SIGTERM: either ends a worker quietly (the owner reports the interrupt, once)
    if threading.current_thread() is threading.main_thread():  # (a Dask task runs in a worker's thread)
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        signal.signal(signal.SIGTERM, signal.SIG_DFL)
    if state is None:
        return
    key = repr(sorted(state.items()))
    if _worker_state and _worker_state[-1] == key:  # (a Dask worker calls this before every task: once is enough)
        return
    _worker_state[:] = [key]
    allow_hard_stop(state.get("parent") is not None)  # (a Dask worker is not ours to end)
    set_limits(**state["limits"])
    set_time_limits(**state["time_limits"])
    # each warning once per worker (a sweep's thousand runs do not say it a thousand times), or none
    warnings.simplefilter("default" if state["warnings"] else "ignore")
    warnings.showwarning = _show_warning
    parent = state.get("parent")
    if parent and parent != os.getpid() and not _watching:
        _watching.append(parent)
        threading.Thread(target=_watch, args=(parent, os.getppid()), name="gatherlab-parent-watch",
                         daemon=True).start()


def stop_pool(ex, interrupted: bool) -> None:
    """Shut a ``ProcessPoolExecutor`` down; interrupted, at once: its workers are
    stopped and their tasks in flight given up. The pool's own thread is then
    joined (it ends as soon as it has seen its workers stop): left running, it
    closes its wake-up pipe while the interpreter's exit writes to it, and
    Python prints "Exception ignored ... Bad file descriptor" after a clean
    interrupt."""
    if not interrupted:
        ex.shutdown(cancel_futures=True)
        return
    thread = getattr(ex, "_executor_manager_thread", None)
    for proc in list((getattr(ex, "_processes", None) or {}).values()):
        proc.terminate()
    ex.shutdown(wait=False, cancel_futures=True)
    if thread is not None and thread is not threading.current_thread():
        thread.join(timeout=60)  # (a hang guard: the workers are already stopped)


_watching: list[int] = []
_worker_state: list[str] = []


def _show_warning(message, category, filename, lineno, file=None, line=None):
    print(f"gatherlab: warning: {message}", file=sys.stderr, flush=True)


def _watch(parent: int, ppid: int) -> None:
    """End this worker when the process that started the pool, or its own parent
    (a fork server), is gone: killed, even with -9."""
    while True:
        time.sleep(0.5)
        if os.getppid() != ppid:
            os._exit(1)
        try:
            os.kill(parent, 0)
        except (ProcessLookupError, PermissionError):  # (a pid taken by another user's process: ours is gone)
            os._exit(1)
