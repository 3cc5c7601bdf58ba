"""check_algorithm: every registered algorithm conforms, and the checker finds
what it must in small deliberately broken algorithms.

Each broken algorithm below breaks one promise; the test asserts that exactly
the check for that promise fails (the others pass or are skipped), so the
checks neither miss a fault nor fire on another one's.
"""
import random
import re
from fractions import Fraction

import pytest

from gatherlab.algorithms.base import Decision, algorithm_names
from gatherlab.algorithms.check import (
    CHECKS,
    DECLARED_CASES,
    DETERMINISTIC,
    EQUIVARIANT,
    FAMILIES,
    MULTIPLICITY,
    NUMBER_TYPE,
    PURE,
    CheckReport,
    check_algorithm,
    sample_configurations,
)
from gatherlab.errors import GatherlabError
from gatherlab.model.view import View

SMALL = 18  # two configurations of every family: enough to catch each broken rule below


def failing(report: CheckReport) -> set[str]:
    return {r.name for r in report.results if r.status == "fail"}


def statuses(report: CheckReport) -> dict[str, str]:
    return {r.name: r.status for r in report.results}


# -- every registered algorithm conforms ----------------------------------------


@pytest.mark.parametrize("name", algorithm_names())
def test_registered_algorithms_pass(name):
    report = check_algorithm(name)
    assert report.ok, "\n".join(report.lines())
    assert report.first_failure is None
    assert [r.name for r in report.results] == list(CHECKS)
    assert len(report.lines()) == len(CHECKS)
    assert all(r.status in ("pass", "skip", "note") for r in report.results)
    assert report.views > 100


def test_a_name_or_an_object():
    by_name = check_algorithm("dieudonne-petit", configurations=9)
    assert by_name.algorithm.startswith("dieudonne-petit")
    assert by_name.ok
    with pytest.raises(GatherlabError):
        check_algorithm("no-such-algorithm")
    with pytest.raises(GatherlabError):
        check_algorithm(Stay(), configurations=0)


def test_configurations_cover_every_family_and_the_maxp2_tie():
    samples = sample_configurations(0, 60)
    assert len(samples) == 60
    assert {family for family, _ in samples} == set(FAMILIES)
    # Two maximal points with a robot on their perpendicular bisector: the
    # frame-dependent tie of Algorithm 1's maxp2 case.
    ties = 0
    for _, config in samples:
        if len(config.max_points) != 2:
            continue
        p, q = config.max_points
        for r in config.points:
            if r not in (p, q) and (r[0] - p[0]) ** 2 + (r[1] - p[1]) ** 2 == (r[0] - q[0]) ** 2 + (r[1] - q[1]) ** 2:
                ties += 1
    assert ties >= 5
    for _, config in samples:
        assert all(isinstance(x, Fraction) for p in config.positions for x in p)
        assert 1 <= max(config.counts.values()) <= 5


def test_ties_are_notes_not_failures():
    report = check_algorithm("dieudonne-petit")
    result = report.result(EQUIVARIANT)
    assert result.status == "note", result.detail
    assert re.search(r"\d+ frame-dependent ties? seen, not failed", result.detail)
    assert report.ok


def test_report_format_and_reproducibility():
    report = check_algorithm("centroid", configurations=9)
    lines = report.lines()
    assert re.fullmatch(r"pass  deterministic: \d{1,3}(,\d{3})* views", lines[0])
    for line, name in zip(lines, CHECKS):
        assert re.match(rf"(pass|FAIL|skip|note)  {re.escape(name)}: ", line)
    assert str(report).splitlines()[1:] == lines
    assert check_algorithm("centroid", configurations=9).lines() == lines
    assert check_algorithm("centroid", configurations=9, seed=1).lines() != lines


# -- broken algorithms -------------------------------------------------------------


class Stay:
    """A well-behaved algorithm: every robot stays. Frame-invariant, needs no counts."""

    name = "test-stay"
    requires = "none"
    summary = "stays"
    cases = ("stay",)
    frame_invariant = True

    def compute(self, view, kernel):
        return Decision(view.me, "stay", "stay")


class Nondeterministic(Stay):
    requires = "strong"  # else the multiplicity check, comparing two calls, fails too
    frame_invariant = False

    def compute(self, view, kernel):
        return Decision((kernel.num(random.random()), kernel.num(0)), "stay", "wander")


class ChangesKernel(Stay):
    def compute(self, view, kernel):
        kernel.eps = 0.5
        return Decision(view.me, "stay", "stay")


class ChangesView(Stay):
    def compute(self, view, kernel):
        object.__setattr__(view, "counts", tuple(9 for _ in view.counts))
        return Decision(view.me, "stay", "stay")


class IntPair(Stay):
    def compute(self, view, kernel):
        return Decision((0, 0), "stay", "stay")


class FloatPair(Stay):
    def compute(self, view, kernel):
        return Decision((0.0, 0.0), "stay", "stay")


class OutOfRange(Stay):
    def compute(self, view, kernel):
        return Decision(len(view.points), "stay", "stay")


class OneLocalUnitEast(Stay):
    """Declares frame invariance, but moves along its own x axis."""

    def compute(self, view, kernel):
        return Decision((kernel.num(1), kernel.num(0)), "stay", "step")


class UndeclaredCase(Stay):
    def compute(self, view, kernel):
        return Decision(view.me, "bogus" if len(view.points) > 2 else "stay", "stay")


class NoCases:
    name, requires, summary, frame_invariant = "test-no-cases", "none", "", True

    def compute(self, view, kernel):
        return Decision(view.me, "anything", "stay")


class HeaviestPoint(Stay):
    """Declares it needs no multiplicity detection, but goes to the heaviest point."""

    frame_invariant = False  # a tie between heaviest points is broken in the frame

    def compute(self, view, kernel):
        return Decision(max(range(len(view.points)), key=view.counts.__getitem__), "stay", "go")


class HeaviestPointWeak(HeaviestPoint):
    requires = "weak"


class HeaviestPointStrong(HeaviestPoint):
    requires = "strong"


class Raises(Stay):
    def compute(self, view, kernel):
        raise ValueError("boom")


class RaisesSometimes(Stay):
    def compute(self, view, kernel):
        if len(view.points) == 3:
            raise ZeroDivisionError("three points")
        return Decision(view.me, "stay", "stay")


def test_a_well_behaved_algorithm_passes_everything():
    report = check_algorithm(Stay(), configurations=SMALL)
    assert statuses(report) == dict.fromkeys(CHECKS, "pass"), report.lines()
    assert report.algorithm == "test-stay"


def test_nondeterminism_is_found():
    report = check_algorithm(Nondeterministic(), configurations=SMALL)
    assert failing(report) == {DETERMINISTIC}
    result = report.result(DETERMINISTIC)
    assert "two calls on one view returned" in result.detail
    assert isinstance(result.view, View)


@pytest.mark.parametrize("alg, what", [(ChangesKernel(), "eps"), (ChangesView(), "view.counts")])
def test_impurity_is_found(alg, what):
    report = check_algorithm(alg, configurations=SMALL)
    assert failing(report) == {PURE}, report.lines()
    result = report.result(PURE)
    assert what in result.detail
    assert isinstance(result.view, View)
    assert 9 not in result.view.counts  # the view as given, not as left


@pytest.mark.parametrize("alg, what", [(IntPair(), "int"), (FloatPair(), "float")])
def test_wrong_number_type_is_found(alg, what):
    report = check_algorithm(alg, configurations=SMALL)
    assert failing(report) == {NUMBER_TYPE}, report.lines()
    assert what in report.result(NUMBER_TYPE).detail
    assert "Fraction" in report.result(NUMBER_TYPE).detail  # both fail under the exact kernel


def test_an_index_out_of_range_is_found():
    # Such a target has no global destination either: the checks that map
    # destinations back fail on it too.
    report = check_algorithm(OutOfRange(), configurations=SMALL)
    assert failing(report) == {NUMBER_TYPE, EQUIVARIANT, MULTIPLICITY}, report.lines()
    assert all("outside range" in report.result(name).detail for name in failing(report))


def test_float_pair_is_fine_under_the_float_kernel_only():
    # Every exact view fails, every float view passes: 3 views of 4 per robot fail.
    result = check_algorithm(FloatPair(), configurations=9).result(NUMBER_TYPE)
    counted = re.match(r"([\d,]+) of ([\d,]+) views failed", result.detail).groups()
    failed, total = (int(n.replace(",", "")) for n in counted)
    assert failed == total * 3 // 4


def test_frame_dependence_is_found_with_a_counter_example():
    report = check_algorithm(OneLocalUnitEast(), configurations=SMALL)
    assert failing(report) == {EQUIVARIANT}, report.lines()
    result = report.first_failure
    assert result.name == EQUIVARIANT
    assert isinstance(result.view, View)
    assert "global destinations differ" in result.detail
    line = result.line()
    assert line.startswith("FAIL  frame-equivariant: ")
    assert re.search(r"counter-example view: points=\(.*\), counts=\(.*\), me=\d+$", line)


def test_frame_equivariance_is_skipped_when_not_declared():
    class Undeclared(OneLocalUnitEast):
        frame_invariant = False

    report = check_algorithm(Undeclared(), configurations=9)
    assert report.ok
    assert report.result(EQUIVARIANT).status == "skip"


def test_undeclared_case_is_found():
    report = check_algorithm(UndeclaredCase(), configurations=SMALL)
    assert failing(report) == {DECLARED_CASES}, report.lines()
    assert "'bogus'" in report.result(DECLARED_CASES).detail
    assert len(report.result(DECLARED_CASES).view.points) > 2


def test_no_declared_cases_is_skipped():
    report = check_algorithm(NoCases(), configurations=9)
    assert report.ok
    assert report.result(DECLARED_CASES).status == "skip"


@pytest.mark.parametrize("alg, weaker", [(HeaviestPoint(), "none"), (HeaviestPointWeak(), "weak")])
def test_a_dishonest_multiplicity_requirement_is_found(alg, weaker):
    report = check_algorithm(alg, configurations=SMALL)
    assert failing(report) == {MULTIPLICITY}, report.lines()
    result = report.result(MULTIPLICITY)
    assert f"with detection {weaker!r}" in result.detail
    assert len(set(result.view.counts)) > 1  # the view with strong counts


def test_requiring_strong_detection_may_read_the_counts():
    report = check_algorithm(HeaviestPointStrong(), configurations=SMALL)
    assert report.ok
    assert "may use every count" in report.result(MULTIPLICITY).detail


def test_an_exception_is_a_failure_not_a_crash():
    report = check_algorithm(Raises(), configurations=9)
    assert not report.ok
    assert failing(report) == {DETERMINISTIC, PURE, NUMBER_TYPE, EQUIVARIANT, DECLARED_CASES, MULTIPLICITY}
    first = report.first_failure
    assert first.name == DETERMINISTIC
    assert "raised ValueError: boom" in first.detail
    assert isinstance(first.view, View)

    sometimes = check_algorithm(RaisesSometimes(), configurations=SMALL)
    assert DETERMINISTIC in failing(sometimes)
    assert "raised ZeroDivisionError: three points" in sometimes.result(DETERMINISTIC).detail
    assert len(sometimes.result(DETERMINISTIC).view.points) == 3


@pytest.mark.parametrize("out", [None, "north", Decision("x", "stay", "?"), Decision((1, 2, 3), "stay", "?"),
                                 Decision((float("nan"), 0.0), "stay", "?"), Decision(True, "stay", "?")])
def test_garbage_results_never_crash_the_checker(out):
    class Garbage(Stay):
        def compute(self, view, kernel):
            return out

    report = check_algorithm(Garbage(), configurations=9)
    assert NUMBER_TYPE in failing(report)
    assert all(line.split()[0] in ("pass", "FAIL", "skip", "note") for line in report.lines())


def test_an_object_that_is_not_an_algorithm_is_a_failure():
    class NoCompute:
        name = "test-broken"
        compute = None  # has the attribute, cannot be called

    report = check_algorithm(NoCompute(), configurations=9)
    assert "raised TypeError" in report.first_failure.detail
    assert report.result(MULTIPLICITY).status == "fail"  # declares no requires
