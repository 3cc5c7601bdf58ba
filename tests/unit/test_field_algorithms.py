"""The algorithms of the field, rule by rule, on hand-built configurations.

Every expected destination was computed by hand from the source's rules
(Pactole's ``gatherR2_pgm``, Cohen and Peleg's centre of gravity, Pactole's
``Peleg.v``, the SEC centre); each robot decides in its own random local frame
(exact mode, several seeds) and its destination is mapped back.
"""
import math
from fractions import Fraction as Fr
from itertools import permutations

import pytest

from gatherlab.algorithms.gather_r2 import classify_triangle, opposite_of_max_side, target_triangle
from gatherlab.api import decide_all
from gatherlab.geometry.kernel import ExactKernel, FloatKernel

EXACT = ExactKernel()
SEEDS = range(5)


def decisions(config, algorithm, seed):
    out = decide_all(config, algorithm=algorithm, seed=seed, arithmetic="exact")
    return [(r["case"], r["action"], tuple(Fr(v) for v in r["destination"])) for r in out["robots"]]


def check(config, algorithm, expected):
    """expected[i] = (case, action, destination) for robot i."""
    want = [(c, a, tuple(map(Fr, d))) for c, a, d in expected]
    for seed in SEEDS:
        assert decisions(config, algorithm, seed) == want, f"seed {seed}"


def P(*xy):
    return tuple((Fr(x), Fr(y)) for x, y in xy)


# -- the triangle target, exactly, in every order of the vertices ----------------
@pytest.mark.parametrize("tri, kind, target", [
    (P((0, 0), (4, 0), (2, 5)), "isosceles", (2, 5)),            # apex: the two equal sides meet there
    (P((1, 1), (0, 1), (0, 2)), "isosceles", (0, 1)),            # the right isosceles: its right angle
    (P((0, 0), (4, 0), (1, 2)), "scalene", (1, 2)),              # longest side (0,0)-(4,0)
    (P((0, 0), (6, 0), (1, 3)), "scalene", (1, 3)),              # sides 6, √10, √34
    (P((0, 0), (3, 0), (0, 4)), "scalene", (0, 0)),              # 3-4-5: opposite the hypotenuse
])
def test_the_triangle_target(tri, kind, target):
    for a, b, c in permutations(tri):  # Pactole proves target_triangle independent of the order
        assert classify_triangle(a, b, c, EXACT)[0] == kind
        assert target_triangle(a, b, c, EXACT) == P(target)[0]
        if kind == "scalene":
            assert opposite_of_max_side(a, b, c, EXACT) == P(target)[0]


def test_an_equilateral_triangle_goes_to_its_barycentre():
    # no rational equilateral triangle exists: floats, within the kernel's tolerance
    h = math.sqrt(3) / 2
    tri = [(0.0, 0.0), (1.0, 0.0), (0.5, h)]
    k = FloatKernel(1e-9).scaled(tri)
    for a, b, c in permutations(tri):
        assert classify_triangle(a, b, c, k) == ("equilateral", None)
        x, y = target_triangle(a, b, c, k)
        assert abs(x - 0.5) < 1e-12 and abs(y - h / 3) < 1e-12


# -- gather-r2, every case ----------------------------------------------------------
def test_gather_r2_majority():
    # (0,0) holds 2 robots, more than any other point: everyone goes there, directly
    # (no careful move: (1,0) lies on the way of (2,0) and does not block it)
    check(P((0, 0), (0, 0), (2, 0), (1, 0), (0, 3)), "gather-r2", [
        ("majority", "at-tower", (0, 0))] * 2 + [("majority", "move-to-tower", (0, 0))] * 3)


def test_gather_r2_clean_triangle_goes_to_the_apex():
    # the right isosceles triangle that defeats Dieudonné–Petit: every point on the
    # SEC, so clean; the target is the right angle (0,1), where its robot stays
    check(P((1, 1), (0, 1), (0, 2)), "gather-r2", [
        ("clean-triangle", "move-to-target", (0, 1)), ("clean-triangle", "at-target", (0, 1)),
        ("clean-triangle", "move-to-target", (0, 1))])


def test_gather_r2_dirty_triangle():
    # scalene (0,0), (4,0), (1,2), squared sides 16, 5, 13: acute (5 + 13 > 16), so all
    # three are on the SEC (centre (2, 1/4)); the target is (1,2), opposite the longest
    # side. (2,1) is strictly inside and not the target: dirty. The robots on the SEC
    # stay, (2,1) goes to (1,2).
    check(P((0, 0), (4, 0), (1, 2), (2, 1)), "gather-r2", [
        ("dirty-triangle", "stay-on-sec", (0, 0)), ("dirty-triangle", "stay-on-sec", (4, 0)),
        ("dirty-triangle", "at-target", (1, 2)), ("dirty-triangle", "move-to-target", (1, 2))])


def test_gather_r2_clean_triangle_with_a_robot_at_the_target():
    # two robots on each vertex of an acute isosceles triangle (squared sides 16, 29,
    # 29): no majority, every point on the SEC, so clean; all go to the apex (2,5)
    cfg = P((0, 0), (0, 0), (4, 0), (4, 0), (2, 5), (2, 5))
    check(cfg, "gather-r2", [("clean-triangle", "move-to-target", (2, 5))] * 4
          + [("clean-triangle", "at-target", (2, 5))] * 2)


def test_gather_r2_diameter():
    # two points hold 2 robots each, (0,0) and (4,0): the SEC is their diameter,
    # its centre (2,0) the target. (2,0) empty: clean, both go to (2,0).
    check(P((0, 0), (0, 0), (4, 0), (4, 0)), "gather-r2",
          [("clean-diameter", "move-to-target", (2, 0))] * 4)
    # a robot at (1,1), strictly inside and not at the target: dirty; it alone moves
    check(P((0, 0), (0, 0), (4, 0), (4, 0), (1, 1)), "gather-r2",
          [("dirty-diameter", "stay-on-sec", (0, 0))] * 2 + [("dirty-diameter", "stay-on-sec", (4, 0))] * 2
          + [("dirty-diameter", "move-to-target", (2, 0))])
    # a robot at the centre: clean (it is at the target), so the others come in
    check(P((0, 0), (0, 0), (4, 0), (4, 0), (2, 0)), "gather-r2",
          [("clean-diameter", "move-to-target", (2, 0))] * 4 + [("clean-diameter", "at-target", (2, 0))])


def test_gather_r2_generic():
    # four points of a square on its SEC (centre (1,1)), no robot inside: clean
    sq = P((0, 0), (2, 0), (2, 2), (0, 2))
    check(sq, "gather-r2", [("clean-generic", "move-to-target", (1, 1))] * 4)
    # and one inside robot off the centre: dirty
    check(sq + P((Fr(1, 2), 1)), "gather-r2",
          [("dirty-generic", "stay-on-sec", p) for p in sq] + [("dirty-generic", "move-to-target", (1, 1))])


def test_gather_r2_gathered_stays():
    check(P((3, 3), (3, 3), (3, 3)), "gather-r2", [("majority", "at-tower", (3, 3))] * 3)


# -- the centres of gravity and the SEC centre ----------------------------------------
def test_centre_of_gravity_counts_points_the_weighted_one_counts_robots():
    cfg = P((0, 0), (0, 0), (0, 0), (4, 0), (0, 4))
    # occupied points (0,0), (4,0), (0,4): their centre (4/3, 4/3)
    check(cfg, "centre-of-gravity", [("centre-of-gravity", "move-to-centre", (Fr(4, 3), Fr(4, 3)))] * 5)
    # every robot counted: (4/5, 4/5)
    check(cfg, "weighted-centre-of-gravity",
          [("weighted-centre-of-gravity", "move-to-centre", (Fr(4, 5), Fr(4, 5)))] * 5)
    check(P((1, 2), (1, 2)), "centre-of-gravity", [("centre-of-gravity", "at-centre", (1, 2))] * 2)


def test_sec_centre():
    # obtuse triangle: the SEC is the circle on its longest side, centre (2,0)
    check(P((0, 0), (4, 0), (1, 1)), "sec-centre", [("sec-centre", "move-to-centre", (2, 0))] * 3)
    # acute: the circumcentre of (0,0), (4,0), (1,2) is (2, 1/4)
    check(P((0, 0), (4, 0), (1, 2)), "sec-centre", [("sec-centre", "move-to-centre", (2, Fr(1, 4)))] * 3)


def test_what_each_needs_of_multiplicity_detection():
    from gatherlab.algorithms import get_algorithm

    assert get_algorithm("gather-r2").requires == "strong"
    assert get_algorithm("weighted-centre-of-gravity").requires == "strong"
    assert get_algorithm("centre-of-gravity").requires == "none"
    with pytest.raises(Exception, match="strong"):
        decide_all(P((0, 0), (1, 0), (0, 1)), algorithm="gather-r2", multiplicity="weak")


# -- the repaired Dieudonné–Petit ------------------------------------------------------
def test_repaired_goes_to_the_right_angle():
    # the loop's start: every point on the SEC, a right angle at (0,1): everyone goes there
    check(P((1, 1), (0, 1), (0, 2)), "dieudonne-petit-repaired", [
        ("sec-no-inside-right", "move-to-right-angle", (0, 1)), ("sec-no-inside-right", "at-right-angle", (0, 1)),
        ("sec-no-inside-right", "move-to-right-angle", (0, 1))])
    # not isosceles, still right (3-4-5): the right angle (0,0)
    check(P((0, 0), (3, 0), (0, 4)), "dieudonne-petit-repaired", [
        ("sec-no-inside-right", "at-right-angle", (0, 0)), ("sec-no-inside-right", "move-to-right-angle", (0, 0)),
        ("sec-no-inside-right", "move-to-right-angle", (0, 0))])


def test_repaired_is_the_paper_s_algorithm_elsewhere():
    # an acute triangle, nobody inside: the paper's rule, every robot to the SEC centre (2, 1/4)
    acute = P((0, 0), (4, 0), (1, 2))
    check(acute, "dieudonne-petit-repaired", [("sec-no-inside", "move-to-centre", (2, Fr(1, 4)))] * 3)
    check(acute, "dieudonne-petit", [("sec-no-inside", "move-to-centre", (2, Fr(1, 4)))] * 3)
    # a square (four points, two diameters): the paper's rule too
    sq = P((0, 0), (2, 0), (2, 2), (0, 2))
    check(sq, "dieudonne-petit-repaired", [("sec-no-inside", "move-to-centre", (1, 1))] * 4)
    # the right triangle with two robots on each vertex: |MaxP| = 3, the repaired case
    check(P((1, 1), (1, 1), (0, 1), (0, 1), (0, 2), (0, 2)), "dieudonne-petit-repaired",
          [("sec-no-inside-right", "move-to-right-angle", (0, 1))] * 2
          + [("sec-no-inside-right", "at-right-angle", (0, 1))] * 2
          + [("sec-no-inside-right", "move-to-right-angle", (0, 1))] * 2)
    # |MaxP| = 1 on a right triangle: the paper's careful move
    check(P((0, 1), (0, 1), (1, 1), (0, 2)), "dieudonne-petit-repaired",
          [("maxp1", "at-pmax", (0, 1))] * 2 + [("maxp1", "move-carefully", (0, 1))] * 2)


def test_a_float_triangle_is_classified_the_same_in_every_order():
    # sides 1, 1 + 0.9 eps, 1 + 1.8 eps: equal within eps pairwise, but not all three;
    # Pactole's order of tests would give three answers, one per order of the vertices
    from gatherlab.algorithms.gather_r2 import classify_by_sides

    eps = 1e-3
    k = FloatKernel(eps, eps)
    s12, s23, s13 = 1.0, 1 + 0.9 * eps, 1 + 1.8 * eps
    # p1 = (0,0), p2 = (s12, 0), p3 from the two other sides
    x = (s12 ** 2 + s13 ** 2 - s23 ** 2) / (2 * s12)
    tri = [(0.0, 0.0), (s12, 0.0), (x, math.sqrt(s13 ** 2 - x ** 2))]
    answers = {(classify_by_sides(a, b, c, k)[0], classify_by_sides(a, b, c, k)[1]) for a, b, c in permutations(tri)}
    targets = {target_triangle(a, b, c, k) for a, b, c in permutations(tri)}
    assert len(answers) == 1 and len(targets) == 1
    # and with exact numbers it is Pactole's classification
    for tri in [P((0, 0), (4, 0), (2, 5)), P((0, 0), (4, 0), (1, 2)), P((1, 1), (0, 1), (0, 2))]:
        for a, b, c in permutations(tri):
            assert classify_by_sides(a, b, c, EXACT) == classify_triangle(a, b, c, EXACT)
