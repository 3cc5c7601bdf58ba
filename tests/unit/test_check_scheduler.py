"""One scheduler contract: every registered scheduler keeps it, check-scheduler
finds the schedulers that break it, and a scheduler written to the contract runs
wherever the SSYNC schedulers run (lights and crash faults included)."""
import copy
import json

import numpy as np
import pytest

import gatherlab
from gatherlab import GatherlabError
from gatherlab.cli import main
from gatherlab.policies import SCHEDULERS, Scheduler, scheduler
from gatherlab.claims.certify import certify_file
from gatherlab.engine.schedule_check import CHECKS, check_scheduler


@pytest.mark.parametrize("name", sorted(SCHEDULERS))
def test_every_registered_scheduler_keeps_the_contract(name):
    report = check_scheduler(name)
    assert report.ok, str(report)
    assert [r.name for r in report.results] == list(CHECKS)
    assert isinstance(SCHEDULERS[name].create(3, np.random.default_rng(0), **{
        o: v for o, v in {"p": 0.5, "replay": [[0, 1, 2]]}.items() if o in SCHEDULERS[name].options}), Scheduler)


class _Base:
    summary = "a test scheduler"
    options: tuple = ()
    deterministic = True

    @classmethod
    def create(cls, n, rng, **options):
        return cls(n, rng)

    def __init__(self, n, rng):
        self.n, self.rng, self.bound, self.period = n, rng, n + 1, None


class Starver(_Base):
    """Never activates robot n - 1 (when n > 1), yet states a bound."""

    def active(self, t):
        return np.array([t % max(self.n - 1, 1)])


class Empty(_Base):
    def active(self, t):
        return np.array([], dtype=np.int64) if t == 7 else np.arange(self.n)


class Liar(_Base):
    """Declares itself deterministic but draws from its generator."""

    def active(self, t):
        return np.array([int(self.rng.integers(self.n))]) if t % 2 else np.arange(self.n)


class WrongPeriod(_Base):
    def __init__(self, n, rng):
        super().__init__(n, rng)
        self.period = 1

    def active(self, t):
        return np.array([t % self.n])


class Mute(_Base):
    def active(self, t):
        return np.arange(self.n)

    def describe(self):
        return {"name": "mute"}


@pytest.mark.parametrize("cls, check", [
    (Starver, "fairness bound kept"), (Empty, "non-empty sets of robots"),
    (Liar, "declared deterministic honest"), (WrongPeriod, "declared period honest"),
    (Mute, "declared options honoured"),
])
def test_check_scheduler_finds_each_broken_promise(cls, check):
    cls.name = cls.__name__.lower()
    report = check_scheduler(cls)
    assert not report.ok
    failed = [r for r in report.results if r.status == "fail"]
    assert check in [r.name for r in failed], str(report)


def test_registering_checks_the_contract():
    with pytest.raises(GatherlabError, match="must declare deterministic"):
        @scheduler("test-no-declaration")
        class Bad:
            summary = "no declarations"

            @classmethod
            def create(cls, n, rng):
                return cls()

            def active(self, t):
                return np.arange(1)
    with pytest.raises(GatherlabError, match="must define active"):
        @scheduler("test-no-active")
        class Bad2:
            summary, deterministic = "no active", True

            @classmethod
            def create(cls, n, rng):
                return cls()
    assert "test-no-declaration" not in SCHEDULERS and "test-no-active" not in SCHEDULERS


@pytest.fixture(scope="module")
def pairs():
    """A scheduler written to the contract with only active(t) (activate and
    describe come from the contract's defaults) and an option."""
    if "test-pairs" not in SCHEDULERS:
        @scheduler("test-pairs")
        class Pairs:
            """Two consecutive robots per instant, in turn."""
            summary = "two consecutive robots per instant, in turn (a test scheduler)"
            options = ("fairness_bound",)
            examples = {"fairness_bound": (None,)}
            deterministic = True

            @classmethod
            def create(cls, n, rng, fairness_bound=None, **options):
                return cls(n)

            def __init__(self, n):
                self.n = n
                self.period = n
                self.bound = n

            def active(self, t):
                return np.array(sorted({t % self.n, (t + 1) % self.n}))
    return "test-pairs"


def test_a_new_scheduler_runs_everywhere_the_ssync_schedulers_run(pairs, capsys):
    assert check_scheduler(pairs).ok
    r = gatherlab.simulate(n=5, scheduler=pairs, movement="rigid", arithmetic="exact", seed=1)
    assert r.outcome in ("gathered", "cycle detected") and r.parameters["scheduler"] == pairs
    # luminous robots and crash faults run SSYNC instants on the event engine, which reads activate(t)
    lit = gatherlab.simulate(n=2, algorithm="viglietta-3", scheduler=pairs, colours="random", arithmetic="exact",
                             seed=1)
    assert lit.outcome == "gathered"
    crashed = gatherlab.simulate(n=5, scheduler=pairs, crash="3@0", arithmetic="exact", seed=1, max_instants=500)
    assert crashed.outcome in ("gathered", "not gathered within budget")
    with pytest.raises(SystemExit) as e:
        main(["run", "--n", "5", "--scheduler", pairs, "--seed", "1"])
    assert e.value.code == 0 and "test-pairs" in capsys.readouterr().out
    with pytest.raises(SystemExit) as e:
        main(["check-scheduler", pairs])
    assert e.value.code == 0 and capsys.readouterr().out.startswith("pass  non-empty sets of robots")


@pytest.mark.filterwarnings("ignore:n = 4 is even")
def test_only_the_scheduler_that_stands_for_any_fair_one_declares_a_bivalent_start_impossible(pairs):
    start = [(0, 0), (0, 0), (1, 0), (1, 0)]
    assert gatherlab.simulate(start, scheduler="random", seed=0).outcome == "bivalent: impossible"
    assert gatherlab.simulate(start, scheduler=pairs, seed=0, max_instants=50).outcome != "bivalent: impossible"
    assert SCHEDULERS["random"].any_fair and not SCHEDULERS[pairs].any_fair


class Split(_Base):
    """Random, and its activate disagrees with active."""
    deterministic = False

    def active(self, t):
        return np.array([int(self.rng.integers(self.n))]) if self.n > 1 else np.arange(1)

    def activate(self, t):
        return frozenset(range(self.n))


class Huge(_Base):
    """States a bound no draw reaches, and starves robot n - 1."""

    def __init__(self, n, rng):
        super().__init__(n, rng)
        self.bound = 10 ** 12

    def active(self, t):
        return np.array([t % max(self.n - 1, 1)])


class StarvesFour(_Base):
    def active(self, t):
        return np.array([0]) if self.n == 4 else np.arange(self.n)


def test_check_scheduler_is_not_fooled_by_what_it_cannot_see():
    for cls, check, status in ((Split, "active and activate agree", "fail"), (StarvesFour, "fairness bound kept", "fail"),
                               (Huge, "fairness bound kept", "skip")):
        cls.name = cls.__name__.lower()
        before = dict(vars(cls))
        got = {r.name: r for r in check_scheduler(cls).results}[check]
        assert got.status == status, (cls, got)
        assert dict(vars(cls)) == before  # the user's class is left as it is
    assert "beyond the" in {r.name: r for r in check_scheduler(Huge).results}["fairness bound kept"].detail


@pytest.fixture(scope="module")
def cycles():
    """A scheduler of both timings written to the contract in this file, with an
    option: SSYNC, one robot per instant in turn; ASYNC, each robot's whole cycle
    (Look, the end of its Compute in the split models, its whole Move) in turn."""
    if "test-cycles" not in SCHEDULERS:
        @scheduler("test-cycles")
        class Cycles:
            summary = "each robot's whole cycle in turn (a test scheduler of both timings)"
            timings = ("ssync", "async")
            options = ("fairness_bound",)
            event_options = ("fairness_bound",)
            examples = {"fairness_bound": (None, 20)}
            event_examples = {"fairness_bound": (None, 20)}
            deterministic = True

            @classmethod
            def create(cls, n, rng, fairness_bound=None, **options):
                return cls(n, fairness_bound or n)

            @classmethod
            def create_events(cls, n, rng, *, timing, palette, rigid, kernel, fairness_bound=None, **options):
                return CycleEvents(n, fairness_bound or 3 * n)

            def __init__(self, n, bound):
                if bound < n:
                    raise GatherlabError(f"fairness_bound {bound} is below n = {n}")
                self.n, self.bound, self.period = n, bound, n

            def active(self, t):
                return np.array([t % self.n])

        class CycleEvents:
            name = "test-cycles (events)"
            deterministic = True

            def __init__(self, n, bound):
                self.n, self.bound, self.turn, self.crashed = n, bound, 0, set()

            def next(self, state, sigma, kernel):
                if len(self.crashed) >= self.n:
                    return None
                while self.turn in self.crashed and not state.robots[self.turn].moving:
                    self.turn = (self.turn + 1) % self.n
                r, ph = self.turn, state.robots[self.turn]
                if r in self.crashed or not ph.moving:
                    if r in self.crashed:  # its cycle will never end: the next robot's turn
                        self.turn = (r + 1) % self.n
                        return self.next(state, sigma, kernel)
                    return ("look", r)
                if ph.computing:
                    return ("compute", r)
                self.turn = (r + 1) % self.n
                return ("move", r, kernel.num(1), True)
    return "test-cycles"


def test_a_scheduler_of_both_timings_runs_in_every_command(cycles, capsys, tmp_path):
    report = check_scheduler(cycles)
    assert report.ok, str(report)
    assert {r.status for r in report.results if r.name.startswith("ASYNC")} == {"pass"}
    r = gatherlab.simulate(n=5, scheduler=cycles, arithmetic="exact", seed=1, timing="async", fairness_bound=30)
    assert r.outcome == "gathered" and r.parameters["scheduler"] == "test-cycles (events)"
    assert r.fairness == {"bound": 30, "max_idle": r.fairness["max_idle"]} and r.fairness["max_idle"] <= 30
    split = gatherlab.simulate(n=5, scheduler=cycles, arithmetic="exact", seed=1, timing="async",
                               async_model="full")
    assert split.outcome == "gathered" and split.activations * 3 >= split.instants
    crashed = gatherlab.simulate(n=5, scheduler=cycles, arithmetic="exact", seed=1, timing="async", crash="2@3",
                                 max_instants=400)  # Algorithm 1 is not claimed to tolerate crashes
    # here robot 2 crashes inside the SEC off its centre before it ever looks: the others wait for it there for
    # ever, a fixed point (a whole epoch with no move) that the event loop reports as the SSYNC loop would
    assert crashed.outcome == "cycle detected" and crashed.cycle["kind"].startswith("fixed point")
    assert crashed.parameters["crash"] == [[2, 3]]
    with pytest.raises(GatherlabError, match="p does not apply to timing async"):
        gatherlab.simulate(n=5, scheduler=cycles, timing="async", p=0.5)
    # the CLI: run in both timings, and a trace replayed by the certifier's replay of traces
    for timing in ("ssync", "async"):
        with pytest.raises(SystemExit) as e:
            main(["run", "--n", "5", "--scheduler", cycles, "--timing", timing, "--arithmetic", "exact", "--seed",
                  "1", "--trace", str(tmp_path / f"{timing}.jsonl")])
        assert e.value.code == 0, capsys.readouterr()
        with pytest.raises(SystemExit) as e:
            main(["replay", str(tmp_path / f"{timing}.jsonl")])
        assert e.value.code == 0, capsys.readouterr()
    capsys.readouterr()
    # a sweep over both timings (one process: the scheduler is registered in this one)
    from gatherlab.experiments.sweep import Sweep, sweep
    import pyarrow.dataset as ds

    spec = Sweep({"seeds": 2, "fixed": {"scheduler": cycles, "n": 5, "arithmetic": "exact"},
                  "grid": {"timing": ["ssync", "async"], "fairness_bound": [15, 25]}})
    summary = sweep(spec, tmp_path / "sweep", jobs=1, quiet=True)
    rows = ds.dataset(tmp_path / "sweep" / "data").to_table().to_pylist()
    assert len(rows) == 8 and summary and all(row["error"] is None for row in rows)
    assert {(row["timing"], row["fairness_bound"]) for row in rows} == {(t, b) for t in ("ssync", "async")
                                                                         for b in (15, 25)}


def test_a_scheduler_of_one_timing_is_refused_in_the_other(cycles):
    if "test-events-only" not in SCHEDULERS:
        @scheduler("test-events-only")
        class EventsOnly:
            summary = "ASYNC events only (a test scheduler)"
            timings = ("async",)
            deterministic = True

            @classmethod
            def create_events(cls, n, rng, **parts):
                return SCHEDULERS[cycles].create_events(n, rng, **parts)
    with pytest.raises(GatherlabError, match="scheduler test-events-only schedules ASYNC events only"):
        gatherlab.simulate(n=3, scheduler="test-events-only")
    assert gatherlab.simulate(n=3, scheduler="test-events-only", timing="async", arithmetic="exact",
                              seed=0).outcome == "gathered"
    with pytest.raises(GatherlabError, match="timing async takes the scheduler .*got 'fsync'"):
        gatherlab.simulate(n=3, scheduler="fsync", timing="async")
    report = check_scheduler("test-events-only")
    assert report.ok and {r.status for r in report.results if not r.name.startswith("ASYNC")} == {"skip"}
    with pytest.raises(GatherlabError, match="must define create_events"):
        @scheduler("test-no-events")
        class NoEvents:
            summary, deterministic, timings = "no create_events", True, ("async",)
    with pytest.raises(GatherlabError, match="timings must be a tuple of ssync and async"):
        @scheduler("test-bad-timings")
        class BadTimings:
            summary, deterministic, timings = "bad", True, ("sometimes",)


class Rusher(_Base):
    """ASYNC: a robot moves before it looks (the engine refuses it)."""
    timings = ("async",)

    @classmethod
    def create_events(cls, n, rng, *, kernel, **parts):
        return RusherEvents(n, kernel)


class RusherEvents:
    name, deterministic = "rusher", True

    def __init__(self, n, kernel):
        self.n, self.bound, self.crashed, self.kernel = n, 2 * n, set(), kernel

    def next(self, state, sigma, kernel):
        return ("move", 0, kernel.num(1), True)


class Hog(Rusher):
    """ASYNC: robot 0 looks and moves for ever, the others starve; and it ignores crashes."""

    @classmethod
    def create_events(cls, n, rng, **parts):
        return HogEvents(n)


class HogEvents(RusherEvents):
    def __init__(self, n):
        self.n, self.bound, self.crashed = n, 2 * n, set()

    def next(self, state, sigma, kernel):
        return ("move", 0, kernel.num(1), True) if state.robots[0].moving else ("look", 0)


class Coin(Rusher):
    """ASYNC: declared deterministic, but draws a robot from its generator."""

    @classmethod
    def create_events(cls, n, rng, **parts):
        return CoinEvents(n, rng)


class CoinEvents(RusherEvents):
    def __init__(self, n, rng):
        self.n, self.bound, self.crashed, self.rng = n, 10 ** 6, set(), rng

    def next(self, state, sigma, kernel):
        idle = [r for r in range(self.n) if r not in self.crashed]
        moving = [r for r in idle if state.robots[r].moving]
        if moving:
            r = moving[0]
            return ("compute", r) if state.robots[r].computing else ("move", r, kernel.num(1), True)
        return ("look", idle[int(self.rng.integers(len(idle)))])


@pytest.mark.parametrize("cls, check", [
    (Rusher, "ASYNC: events the model allows"), (Hog, "ASYNC: fairness bound kept"),
    (Hog, "ASYNC: crashed robots left alone"), (Coin, "ASYNC: declared deterministic honest"),
])
def test_check_scheduler_finds_each_broken_promise_of_an_event_scheduler(cls, check):
    cls.name = cls.__name__.lower()
    failed = [r.name for r in check_scheduler(cls).results if r.status == "fail"]
    assert check in failed, failed


class Garbage(Rusher):
    """ASYNC: gives something that is no event."""

    @classmethod
    def create_events(cls, n, rng, **parts):
        return GarbageEvents(n)


class GarbageEvents(RusherEvents):
    def __init__(self, n):
        self.n, self.bound, self.crashed = n, 2 * n, set()

    def next(self, state, sigma, kernel):
        return ("teleport", 0)


class Raising(Garbage):
    @classmethod
    def create_events(cls, n, rng, **parts):
        return RaisingEvents(n)


class RaisingEvents(GarbageEvents):
    def next(self, state, sigma, kernel):
        raise KeyError("oops")


@pytest.mark.parametrize("cls, message", [(Garbage, "gave ..teleport., 0., not an event"),
                                          (Raising, "raised KeyError: 'oops'")])
def test_a_broken_event_scheduler_is_one_line_in_a_run_and_a_failure_of_the_check(cls, message):
    name = f"test-{cls.__name__.lower()}"
    if name not in SCHEDULERS:
        scheduler(name)(type(cls.__name__, (cls,), {}))
    with pytest.raises(GatherlabError, match="event 0: scheduler .*" + message):
        gatherlab.simulate(n=3, scheduler=name, timing="async", arithmetic="exact", seed=0)
    cls.name = cls.__name__.lower()
    failed = [r.name for r in check_scheduler(cls).results if r.status == "fail"]
    assert "ASYNC: events the model allows" in failed



@pytest.mark.parametrize("cls, message", [
    (Empty, r"instant 7: scheduler test-empty-run activates \[\], not a sorted, non-empty set of robots"),
    (Split, r"scheduler test-split-run left a robot idle \d+ instants \(stated bound 4\)")])
def test_a_broken_ssync_scheduler_is_one_line_in_a_run(cls, message, capsys):
    from gatherlab.engine import FairnessError

    name = f"test-{cls.__name__.lower()}-run"
    if name not in SCHEDULERS:
        scheduler(name)(type(cls.__name__, (cls,), {}))
    with pytest.raises((GatherlabError, FairnessError), match=message):
        gatherlab.simulate(n=3, scheduler=name, seed=0, max_instants=200)
    with pytest.raises(SystemExit) as e:
        main(["run", "--n", "3", "--scheduler", name, "--seed", "0", "--max-instants", "200"])
    err = capsys.readouterr().err
    assert e.value.code == 2 and len(err.strip().splitlines()) == 1 and "Traceback" not in err


def test_a_registered_scheduler_runs_in_the_hunt_and_its_certificates_are_checked_against_it(cycles, capsys,
                                                                                              tmp_path):
    """hunt --scheduler: the scheduler chooses every instant's robots, the
    adversary the frames and stops; certify replays the scheduler's own sets."""
    out = tmp_path / "h"
    with pytest.raises(SystemExit) as e:
        main(["hunt", "--algorithm", "dieudonne-petit", "--n", "3", "--scheduler", cycles, "--movement", "rigid",
              "--episodes", "40", "--seed", "1", "--jobs", "1", "--out", str(out), "--json"])
    assert e.value.code == 0
    rep = json.loads(capsys.readouterr().out)
    assert rep["model"]["scheduler"] == cycles
    cert = json.loads((out / "non-gathering-n3.json").read_text())
    assert cert["model"]["scheduler"] == cycles
    n = cert["n"]
    # the loop repeated with its relabelling is the scheduler's schedule: one robot at a time, in turn
    assert [s["active"] for s in cert["steps"]] == [[t % n] for t in range(len(cert["steps"]))]
    ok, words = certify_file(out / "non-gathering-n3.json")
    assert ok, words
    # a schedule the scheduler would not give is refused, though it is as fair
    bad = copy.deepcopy(cert)
    bad["steps"][0]["active"], bad["steps"][1]["active"] = bad["steps"][1]["active"], bad["steps"][0]["active"]
    for step in bad["steps"][:2]:
        step["stops"] = {str(r): "1" for r in step["active"]}
        step["frames"] = {}
    (tmp_path / "bad.json").write_text(json.dumps(bad))
    ok, words = certify_file(tmp_path / "bad.json")
    assert not ok and f"where the {cycles} scheduler activates [0]" in words, words
    # the hunts that do not take one say so, in one line
    for extra, said in ((["--timing", "async", "--k", "2", "--episodes", "1"],
                         f"--k is not an ASYNC option of scheduler {cycles}"),
                        (["--systematic"], "--scheduler is for the random episodes"),
                        (["--scheduler", "nosuch", "--episodes", "1"], "unknown scheduler")):
        args = ["hunt", "--n", "3", "--scheduler", cycles, "--out", str(tmp_path / "x")]
        with pytest.raises(SystemExit) as e:
            main(args + extra)
        err = capsys.readouterr().err
        assert e.value.code == 2 and said in err and len(err.strip().splitlines()) == 1, err


def _loop_certificate(name, n=3):
    """A non-gathering certificate of Algorithm 1 whose loop activates one robot per instant in turn
    (the right-isosceles loop, under rigid moves), with ``name`` as the model's scheduler."""
    cert = json.loads(open("docs/certificates/dieudonne-petit-right-isosceles-n3.json").read())
    cert["model"]["scheduler"] = name
    return cert


def test_the_certifier_holds_a_registered_deterministic_scheduler_to_its_sets_for_ever(tmp_path, capsys):
    """Checked whatever the stated fairness bound; a loop only if the scheduler
    states its period and the loop unrolled is a whole number of periods; a
    scheduler that raises is one line, exit 2."""
    base = _loop_certificate("round-robin")
    order = [s["active"] for s in base["steps"]]

    def register(label, *, period, active):
        if label in SCHEDULERS:
            return label

        @scheduler(label)
        class Made:
            summary = "a test scheduler"
            timings = ("ssync",)
            options = ()
            examples = {}
            deterministic = True

            @classmethod
            def create(cls, n, rng, **options):
                return cls(n)

            def __init__(self, n):
                self.n, self.bound, self.period = n, 3 * n, period

            def active(self, t):
                return np.array(active(t))
        return label

    right = register("test-rr-order", period=3, active=lambda t: order[t % 3])
    wrong = register("test-all", period=1, active=lambda t: [0, 1, 2])
    aperiodic = register("test-no-period", period=None, active=lambda t: order[t % 3])
    wider = register("test-period-6", period=6, active=lambda t: order[t % 3])  # honest, not the least period
    numpy_period = register("test-np-period", period=np.int64(3), active=lambda t: order[t % 3])
    boom = register("test-boom", period=3, active=lambda t: [][1])
    for bound in (None, 9):
        for name, verdict in ((right, "valid"), (wrong, "where the test-all scheduler activates [0, 1, 2]"),
                              (aperiodic, "states no period"), (wider, "valid"), (numpy_period, "valid")):
            cert = copy.deepcopy(base)
            cert["model"]["scheduler"], cert["model"]["fairness_bound"] = name, bound
            (tmp_path / "c.json").write_text(json.dumps(cert))
            ok, words = certify_file(tmp_path / "c.json")
            assert (ok and words.startswith("valid")) if verdict == "valid" else (not ok and verdict in words), \
                (name, bound, words)
    cert = copy.deepcopy(base)
    cert["model"]["scheduler"] = boom
    (tmp_path / "c.json").write_text(json.dumps(cert))
    with pytest.raises(SystemExit) as e:
        main(["certify", str(tmp_path / "c.json")])
    err = capsys.readouterr().err
    assert e.value.code == 2 and "test-boom raised IndexError" in err and len(err.strip().splitlines()) == 1


@pytest.fixture(scope="module")
def staggered():
    """An ASYNC scheduler of this file with a cycle_key and an option: every robot
    looks in turn, then every robot makes its whole move in the reverse order."""
    if "test-staggered" not in SCHEDULERS:
        @scheduler("test-staggered")
        class Staggered:
            summary = "every robot looks in turn, then moves in the reverse order (a test scheduler)"
            timings = ("async",)
            event_options = ("fairness_bound",)
            event_examples = {"fairness_bound": (None, 40)}
            deterministic = True

            @classmethod
            def create_events(cls, n, rng, *, timing, palette, rigid, kernel, fairness_bound=None, **options):
                return StaggeredEvents(n, fairness_bound or 4 * n)

        class StaggeredEvents:
            name = "test-staggered (events)"
            deterministic = True

            def __init__(self, n, bound):
                self.n, self.bound, self.at, self.crashed = n, bound, 0, set()

            def cycle_key(self):
                return self.at

            def next(self, state, sigma, kernel):
                for _ in range(2 * self.n):
                    i, self.at = self.at, (self.at + 1) % (2 * self.n)
                    r = i if i < self.n else 2 * self.n - 1 - i
                    if r in self.crashed:
                        continue
                    ph = state.robots[r]
                    if i < self.n and not ph.moving:
                        return ("look", r)
                    if i >= self.n and ph.moving:
                        return ("compute", r) if ph.computing else ("move", r, kernel.num(1), True)
                return None
    if "test-idle-mover" not in SCHEDULERS:
        @scheduler("test-idle-mover")
        class IdleMover:  # breaks the model: robot 0 moves before it ever looked
            summary = "moves an idle robot (a test scheduler that breaks the model)"
            timings = ("async",)
            event_options = ()
            deterministic = False

            @classmethod
            def create_events(cls, n, rng, **parts):
                class Events:
                    name, bound, crashed = "test-idle-mover", 2 * n, set()

                    def next(self, state, sigma, kernel):
                        return ("move", 0, kernel.num(1), True)
                return Events()
    return "test-staggered"


def test_a_registered_scheduler_chooses_the_events_of_the_async_hunt_and_the_certifier_replays_them(
        staggered, cycles, capsys, tmp_path):
    """hunt --timing async --scheduler: the scheduler chooses every event, the
    adversary the starts and frames; certify asks the deterministic scheduler's
    own next() for every event and needs its cycle_key() to repeat over a loop."""
    out = tmp_path / "h"
    with pytest.raises(SystemExit) as e:
        main(["hunt", "--algorithm", "dieudonne-petit", "--n", "4", "--timing", "async", "--scheduler", staggered,
              "--fairness-bound", "40", "--movement", "rigid", "--episodes", "20", "--seed", "1", "--out", str(out),
              "--json"])
    assert e.value.code == 0
    rep = json.loads(capsys.readouterr().out)
    assert rep["scheduler"] == staggered and rep["scheduler_options"] == {"fairness_bound": 40}
    assert rep["volume"][0]["found"] == ["non-gathering"]  # n = 4 is even: Algorithm 1 claims nothing there
    cert = json.loads((out / "async-non-gathering-n4.json").read_text())
    assert cert["model"]["scheduler"] == staggered and cert["model"]["scheduler_options"] == {"fairness_bound": 40}
    n, ev = cert["n"], cert["events"]
    # the scheduler's pattern: Looks 0..n-1, then the moves n-1..0
    assert [e.get("look", e.get("move")) for e in ev[:2 * n]] == [*range(n), *reversed(range(n))]
    ok, words = certify_file(out / "async-non-gathering-n4.json")
    assert ok and f"every event is the one the {staggered} scheduler's own next() gives" in words, words
    assert "the loop repeats its cycle_key()" in words
    # events the scheduler would not give, options it does not take, a relabelled loop: refused
    swapped = copy.deepcopy(cert)
    swapped["events"][n], swapped["events"][n + 1] = swapped["events"][n + 1], swapped["events"][n]
    other = copy.deepcopy(cert)
    other["model"]["scheduler_options"]["p"] = 1
    for bad, said in ((swapped, f"where the {staggered} scheduler gives ('move', {n - 1}"),
                      (other, f"scheduler_options.p is not an ASYNC option of scheduler {staggered}")):
        (tmp_path / "bad.json").write_text(json.dumps(bad))
        ok, words = certify_file(tmp_path / "bad.json")
        assert not ok and said in words, words
    # the same swapped events stand as an ASYNC execution when no scheduler is claimed for them
    del swapped["model"]["scheduler"], swapped["model"]["scheduler_options"]
    (tmp_path / "free.json").write_text(json.dumps(swapped))
    assert certify_file(tmp_path / "free.json")[0]
    # a deterministic scheduler without cycle_key(): safety breaks only, and the answer says so
    with pytest.raises(SystemExit) as e:
        main(["hunt", "--algorithm", "dieudonne-petit", "--n", "3", "--timing", "async", "--scheduler", cycles,
              "--episodes", "2", "--seed", "1", "--out", str(tmp_path / "c"), "--json"])
    rep = json.loads(capsys.readouterr().out)
    assert e.value.code == 0 and "non-gathering" not in rep["claims"]
    assert "no loops searched" in rep["words"][0]
    # refused in one line: a scheduler of SSYNC only, one that replays, an event the model forbids
    for name, said in (("fsync", "scheduler fsync has no ASYNC side"), ("replay", "scheduler replay replays given"),
                       ("test-idle-mover", "event 0: scheduler test-idle-mover gave ('move', 0")):
        with pytest.raises(SystemExit) as e:
            main(["hunt", "--algorithm", "dieudonne-petit", "--n", "3", "--timing", "async", "--scheduler", name,
                  "--episodes", "1", "--out", str(tmp_path / "x")])
        err = capsys.readouterr().err
        assert e.value.code == 2 and said in err and len(err.strip().splitlines()) == 1, err


def test_review_findings_of_the_async_hunt_with_a_scheduler(tmp_path, monkeypatch):
    """Three defects a review found, each failing before its fix."""
    from gatherlab.policies.faults import Crash
    from gatherlab.search.async_hunt import AsyncHunt, episode
    from gatherlab.algorithms import get_algorithm

    # 1. cm-atomic under a scheduler: no loop starts or ends inside the one step of a Compute's end and its Move
    #    (the hunt wrote a certificate the certifier refuses: a RuntimeError)
    rep = AsyncHunt("dp-halfway", [3], episodes=1, seed=9, async_model="cm-atomic", crash=1,
                    scheduler="round-robin").run()
    assert rep["found"], rep["words"]
    # 2. a cycle_key() of None says nothing: the certifier does not take it for a repeat
    if "test-none-key" not in SCHEDULERS:
        base_rr = SCHEDULERS["round-robin"]

        @scheduler("test-none-key")
        class NoneKey:
            summary = "round-robin events with a cycle_key of None (a test scheduler)"
            timings = ("async",)
            event_options = ()
            deterministic = True

            @classmethod
            def create_events(cls, n, rng, **parts):
                sched = base_rr.create_events(n, rng, **parts)
                sched.cycle_key = lambda: None
                return sched
    cert = copy.deepcopy(next(iter(rep["found"].values())))
    cert["model"]["scheduler"] = "test-none-key"
    (tmp_path / "none.json").write_text(json.dumps(cert))
    ok, words = certify_file(tmp_path / "none.json")
    assert not ok and "cycle_key() is None" in words, words
    # 3. a crash planned at the event after another's is due at once (each crash is an event)
    monkeypatch.setattr(Crash, "episode", lambda self, f, n, rng: {0: [1], 1: [2]})

    class Never:  # an invariant broken by the first move: the certificate shows the events up to it
        claim = "invariant-never"

        def holds(self, before, after):
            return False
    cert, _, _ = episode(get_algorithm("gather-r2"), 5, np.random.default_rng(0), crash=2, invariants=(Never(),))
    assert cert["events"][:2] == [{"crash": 1}, {"crash": 2}], cert["events"][:3]
    # 4. the options of a scheduler that is not replayed are still its own, and a bound it kept is the model's
    for options, said in (({"fairness_bound": 1}, "fairness_bound 1 is below n = 3"),
                          ({"k": 2}, "model.scheduler_options.k is 2 but model.k is None")):
        other = copy.deepcopy(next(iter(rep["found"].values())))
        other["model"]["scheduler"], other["model"]["scheduler_options"] = "random", options
        (tmp_path / "other.json").write_text(json.dumps(other))
        ok, words = certify_file(tmp_path / "other.json")
        assert not ok and said in words, words
