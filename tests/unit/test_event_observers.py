"""The event loop (ASYNC, lights, limited visibility, crash faults) runs the run
loop's observers, claim monitors, trajectories and progress lines, as the SSYNC
loop does."""
import re
from fractions import Fraction as F

import pytest

import gatherlab
from gatherlab.claims.monitors import EVENT_SAFETY, ClaimMonitor
from gatherlab.engine.asynchrony import EventReport
from gatherlab.engine.loop import Progress
from gatherlab.errors import GatherlabError
from gatherlab.geometry.kernel import ExactKernel

CARELESS = [(0, 0), (0, 0), (0, 0), (1, 0), (1, 0), (2, 0)]  # |MaxP| = 1; (2,0) heads for (0,0) through (1,0)
STOP_ON_IT = [("look", 5), ("move", 5, "1/2", True)]


class Recorder:
    needs_steps = False

    def __init__(self):
        self.calls = []

    def start(self, state, backend):
        self.calls.append(("start", state))
        return []

    def step(self, t, before, after, report):
        self.calls.append(("step", t, before, after, report))
        return []

    def finish(self, outcome, t, cycle, cases_seen):
        self.calls.append(("finish", outcome, t, cycle, list(cases_seen)))
        return []


@pytest.mark.filterwarnings("ignore:n = 6 is even")
def test_check_claims_finds_cas1_on_one_asynchronous_move():
    r = gatherlab.simulate(CARELESS, algorithm="dp-careless-maxp1", timing="async", scheduler="replay",
                           events=STOP_ON_IT, arithmetic="exact", frames="global", seed=0, check_claims=True)
    assert [v["claim"] for v in r.violations] == ["cas1"]
    assert r.violations[0]["instant"] == 1 and "became 2 point(s)" in r.violations[0]["detail"]
    # the paper's algorithm, on the same events: the robot is blocked by (1,0) and the lemma holds
    ok = gatherlab.simulate(CARELESS, algorithm="dieudonne-petit", timing="async", scheduler="replay",
                            events=STOP_ON_IT[:1] + [("move", 5, "1", True)], arithmetic="exact",
                            frames="global", seed=0, check_claims=True)
    assert ok.violations == [] and ok.parameters["claims_watched"] == ["closure", "cas1", "sechull"]


def test_the_claims_of_an_event_are_those_with_a_meaning_for_one_event():
    k = ExactKernel()
    m = ClaimMonitor(k, "strong", 5, ("closure", "cas1", "cas2", "tam", "truc", "triv", "sechull"), events=True)
    assert m.watched == ("closure", *EVENT_SAFETY)
    faults = ClaimMonitor(k, "strong", 5, ("closure", "cas1", "sechull"), events=True, faults=True)
    assert faults.watched == ("closure", "sechull")  # Lemma cas1 is not claimed under crashes or limited sight
    plain = ClaimMonitor(k, "strong", 5, ("closure", "gathering"), events=True)
    assert plain.watched == ("closure",) and not plain.needs_analysis


def test_observers_see_every_event_of_an_asynchronous_run():
    rec = Recorder()
    r = gatherlab.simulate(n=5, seed=3, timing="async", arithmetic="exact", observers=[rec])
    steps = [c for c in rec.calls if c[0] == "step"]
    assert rec.calls[0][0] == "start" and rec.calls[-1][0] == "finish"
    # one step per event played: up to the gathering and through the epoch that confirms it
    assert [c[1] for c in steps] == list(range(len(steps))) and len(steps) > r.instants
    assert rec.calls[-1][1:3] == (r.outcome, len(steps))
    # the configurations chain: each event starts from the one the last ended at
    assert rec.calls[0][1] == steps[0][2]
    assert all(a[3] == b[2] for a, b in zip(steps, steps[1:]))
    assert all(isinstance(c[4], EventReport) and c[4].unit == "event" for c in steps)
    assert {c[4].kind for c in steps} == {"look", "move"}
    moved = [c for c in steps if c[4].moved]
    assert moved and all(c[2] != c[3] for c in moved) and all(c[2] == c[3] for c in steps if not c[4].moved)
    final = [tuple(F(x) for x in p) for p in r.final]
    assert list(steps[-1][3].positions) == final


def test_an_asynchronous_run_records_its_trajectory_mid_path_included():
    r = gatherlab.simulate([(0, 0), (10, 0), (0, 7)], timing="async", scheduler="replay", arithmetic="exact",
                           frames="global", seed=0, algorithm="sec-centre", record=True,
                           events=[("look", 0), ("move", 0, "1/2", False), ("move", 0, "1", True)])
    traj = [list(c.positions) for c in r.trajectory]
    assert traj[0][0] == (0, 0) and traj[-1][0] == (5, F(7, 2))
    assert (F(5, 2), F(7, 4)) in [c[0] for c in traj]  # half way there
    assert len(traj) == 3  # the start and one configuration per move


def test_ssync_instants_on_the_event_loop_are_observed_between_instants():
    rec = Recorder()
    r = gatherlab.simulate([(0, 0), (1, 0)], algorithm="viglietta-2", movement="rigid", seed=1, observers=[rec],
                           record=True, max_instants=400)
    steps = [c for c in rec.calls if c[0] == "step"]
    # every observed configuration is one of the execution: after the instant's last move, never
    # after its joint Look or inside it; one observation per instant, each a move, chained
    assert steps and all(c[4].kind == "move" for c in steps)
    assert all(a[3] == b[2] for a, b in zip(steps, steps[1:]))
    assert len(r.trajectory) == 1 + len(steps)


def test_progress_lines_count_events():
    lines = []
    p = Progress(lines.append, every=0.0)
    gatherlab.simulate(n=3, seed=0, timing="async", arithmetic="exact", observers=[p])
    assert lines and all(re.search(r"\] event \d+, case ", x) for x in lines)


def test_check_claims_runs_on_the_faithful_events():
    r = gatherlab.simulate(n=7, seed=0, timing="async", check_claims=True)
    assert r.engine == "async"  # auto: the claims read exact configurations of the faithful events
    with pytest.raises(GatherlabError, match="claims are checked on the faithful events"):
        gatherlab.simulate(n=7, seed=0, timing="async", check_claims=True, engine="fast")


def test_cli_run_async_with_claims_and_a_plot(tmp_path, capsys):
    from gatherlab.cli import main

    png = tmp_path / "run.png"
    with pytest.raises(SystemExit) as e:
        main(["run", "--n", "5", "--seed", "2", "--timing", "async", "--arithmetic", "exact", "--check-claims",
              "--plot", str(png)])
    out = capsys.readouterr().out
    assert e.value.code == 0, out
    assert "claims: every monitored claim held on this execution (closure, cas1, sechull after every event" in out
    assert png.stat().st_size > 1000


def test_the_run_monitor_and_the_certifier_name_the_same_event():
    import json

    cert = json.load(open("docs/certificates/async/dieudonne-petit-cas1-n3.json"))
    r = gatherlab.simulate(cert["initial"], timing="async", scheduler="replay", events=cert["events"],
                           arithmetic="exact", sigma="1/64", seed=1, check_claims=True)
    assert [(v["claim"], v["instant"]) for v in r.violations] == [(cert["claim"], cert["instant"])]


class _Stay:
    """Every robot stays where it is (a plugin declaring frame-invariant decisions)."""

    name = "test-stay"
    requires = "none"
    frame_invariant = True

    def compute(self, view, kernel):
        from gatherlab.algorithms.base import Decision
        return Decision(view.me, "stay", "stay")


class _StayAnyFrame(_Stay):
    frame_invariant = False


def test_the_event_loop_finds_a_fixed_point_as_the_ssync_loop_does():
    """A whole epoch in which no robot moved and no tie was taken: every later
    Look sees the same configuration and stays, under any schedule."""
    for timing in ("ssync", "async"):
        r = gatherlab.simulate(n=4, seed=1, algorithm=_Stay(), timing=timing, arithmetic="exact")
        assert r.outcome == "cycle detected" and r.cycle["kind"].startswith("fixed point"), (timing, r.outcome)
    core = gatherlab.simulate(n=4, seed=1, algorithm=_Stay(), engine="events", arithmetic="exact")
    ssync = gatherlab.simulate(n=4, seed=1, algorithm=_Stay(), engine="faithful", arithmetic="exact")
    assert core.outcome == ssync.outcome == "cycle detected" and core.cycle["kind"] == ssync.cycle["kind"]
    # decisions that may depend on the frame: no fixed point is claimed, the budget runs out
    r = gatherlab.simulate(n=4, seed=1, algorithm=_StayAnyFrame(), timing="async", max_instants=300)
    assert r.outcome == "not gathered within budget"
    # a crash still to come: not judged before it
    r = gatherlab.simulate(n=4, seed=1, algorithm=_Stay(), timing="async", crash="1@40", arithmetic="exact")
    assert r.outcome == "cycle detected" and r.cycle["start"] > 40


class _Steps:
    """Records the per-robot Step of every instant an observer is handed."""

    needs_steps = True

    def __init__(self):
        self.steps = []

    def start(self, state, backend):
        return []

    def step(self, t, before, after, report):
        s = report.step
        if s is not None:
            self.steps.append((s.before.positions, s.after.positions,
                               tuple((r.robot, r.destination, r.stop, r.case, r.tie) for r in s.steps)))
        return []

    def finish(self, outcome, t, cycle, cases_seen):
        return []


def test_ssync_as_instants_hands_observers_each_instant_s_step_and_the_ssync_claims_are_checked():
    """With SSYNC as instants (engine events, luminous robots) each instant's end
    carries the same per-robot Step as the SSYNC loop's: the decisions,
    destinations and stops the SSYNC claims (cas2, tam, truc, triv) read; so
    --check-claims checks those claims there too."""
    for seed in range(4):
        kw = dict(n=5, seed=seed, arithmetic="exact", init="clusters", scheduler="random", movement="random",
                  max_instants=30)
        a, b = _Steps(), _Steps()
        gatherlab.simulate(engine="faithful", observers=[a], **kw)
        gatherlab.simulate(engine="events", observers=[b], **kw)
        assert a.steps and a.steps == b.steps[:len(a.steps)], seed
    r = gatherlab.simulate(n=5, seed=0, engine="events", check_claims=True, arithmetic="exact")
    assert {"cas2", "tam", "truc", "triv"} <= set(r.parameters["claims_watched"])
    ssync = gatherlab.simulate(n=3, seed=1, algorithm="dp-restless", engine="faithful", check_claims=True,
                               arithmetic="exact", init="polygon", scheduler="round-robin", movement="rigid",
                               frames="global")
    core = gatherlab.simulate(n=3, seed=1, algorithm="dp-restless", engine="events", check_claims=True,
                              arithmetic="exact", init="polygon", scheduler="round-robin", movement="rigid",
                              frames="global")
    assert [v["claim"] for v in ssync.violations] == [v["claim"] for v in core.violations]
    # ASYNC events have no instant: their claims are the event claims
    r = gatherlab.simulate(n=5, seed=0, timing="async", check_claims=True, arithmetic="exact")
    assert "cas2" not in r.parameters["claims_watched"]


def test_a_loop_under_crash_faults_refutes_no_progress_claim():
    """Algorithm 1 claims nothing under crash faults: the fixed point a crash
    leaves (the others waiting for ever for the crashed robot) breaks no claim of
    it, where the same loop without faults would refute its theorem."""
    r = gatherlab.simulate(n=3, seed=5, timing="async", crash=1, check_claims=True)
    assert r.outcome == "cycle detected" and r.cycle["kind"].startswith("fixed point")
    assert r.violations == []


def test_float_stops_at_the_sigma_floor_play_on_the_event_core():
    """In floats a stop at the σ floor (λ = σ/|d - q|) travels σ up to one
    rounding: the event core takes it as the SSYNC engine does, and the runs
    are the same execution."""
    kw = dict(n=60, scheduler="fsync", movement="sigma", sigma="0.01", seed=0, max_instants=40)
    a = gatherlab.simulate(engine="faithful", **kw)
    b = gatherlab.simulate(engine="events", **kw)
    assert a.outcome == b.outcome and a.final == b.final


def test_the_float_guard_judges_ssync_instants_between_instants():
    """With SSYNC as instants the precision guard, as everything else, judges the
    configurations between instants: the core stops where the SSYNC engine does,
    with the same robots' positions (mid-instant it used to stop earlier, or call
    a gathering that the SSYNC engine reaches precision exhausted)."""
    cases = [dict(algorithm="centroid", movement="sigma", n=5, init="clusters", seed=13),
             dict(algorithm="weighted-centre-of-gravity", movement="random", n=5, init="disk", seed=9),
             dict(algorithm="sec-centre", movement="sigma", n=8, init="disk", seed=12)]
    for kw in cases:
        a = gatherlab.simulate(engine="faithful", scheduler="random", max_instants=80, **kw)
        b = gatherlab.simulate(engine="events", scheduler="random", max_instants=80, **kw)
        assert (a.outcome, a.final) == (b.outcome, b.final), kw


class _Far:
    """Each robot heads to x = ±1e308 (its side of the centroid): finite, and overflowing any sum of two."""

    requires = "none"
    frame_invariant = False

    def compute(self, view, kernel):
        from gatherlab.algorithms.base import Decision
        cx = sum(float(p[0]) for p in view.points) / len(view.points)
        mx, my = float(view.points[view.me][0]), float(view.points[view.me][1])
        return Decision((1e308 if mx >= cx else -1e308, my), "far", "away")


def test_a_position_out_of_float_range_stops_an_instant_at_once():
    """The float guard waits for an instant's end except for the range: a robot
    out of float range ends the run before any later move computes with it."""
    for seed in range(6):
        r = gatherlab.simulate(n=10, seed=seed, algorithm=_Far(), frames="global", scheduler="fsync",
                               movement="random", engine="events", max_instants=5)
        assert r.outcome == "float range exceeded", (seed, r.outcome)


def test_crash_0_is_no_crash_fault_for_the_claims():
    """--crash 0 plans no crash: the claims are those of a fault-free run."""
    kw = dict(n=4, seed=1, algorithm=_Stay(), timing="async", arithmetic="exact", check_claims=True)
    free, zero = gatherlab.simulate(**kw), gatherlab.simulate(crash=0, **kw)
    assert [v["claim"] for v in free.violations] == [v["claim"] for v in zero.violations] == ["gathering"]
    assert free.parameters["claims_watched"] == zero.parameters["claims_watched"]
