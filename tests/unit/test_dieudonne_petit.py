"""Every case and subcase of Algorithm 1 on hand-built configurations.

Each expected destination below was computed by hand from the paper's rules; the
decisions are taken by every robot in its own random local frame (exact mode)
and mapped back, over several seeds.
"""
from fractions import Fraction as Fr

import pytest

from gatherlab.api import decide_all

SEEDS = range(6)


def decisions(config, seed, **kw):
    out = decide_all(config, seed=seed, arithmetic="exact", **kw)
    return [(r["case"], r["action"], tuple(Fr(v) for v in r["destination"])) for r in out["robots"]]


def check(config, expected):
    """expected[i] = (case, action, destination) for robot i."""
    for seed in SEEDS:
        got = decisions(config, seed)
        assert got == [(c, a, tuple(map(Fr, d))) for c, a, d in expected], f"seed {seed}"


def test_maxp1_move_and_stay():
    # p_max = (0,0) with 3 robots; the others go straight there.
    check([(0, 0)] * 3 + [(2, 0), (-1, 5)], [
        ("maxp1", "at-pmax", (0, 0))] * 3 + [
        ("maxp1", "move-carefully", (0, 0)), ("maxp1", "move-carefully", (0, 0))])


def test_maxp1_blocked_careful_move():
    # (1,0) lies on [(2,0), (0,0)]: the robot at (2,0) is blocked, (1,0) is not.
    check([(0, 0)] * 3 + [(2, 0), (1, 0)], [
        ("maxp1", "at-pmax", (0, 0))] * 3 + [
        ("maxp1", "blocked", (2, 0)), ("maxp1", "move-carefully", (0, 0))])


def test_maxp1_blocked_by_co_located_group_in_the_way():
    # a group of two at (1,1) (less than |p_max| = 3) blocks the robot behind it
    check([(0, 0)] * 3 + [(1, 1), (1, 1), (3, 3)], [
        ("maxp1", "at-pmax", (0, 0))] * 3 + [
        ("maxp1", "move-carefully", (0, 0))] * 2 + [("maxp1", "blocked", (3, 3))])


def test_maxp2_closest_and_blocked():
    # MaxP = {(0,0), (10,0)}, two robots each. (3,0) is closest to (0,0) but (2,0)
    # is in its way; (2,0) goes; (9,5) is closer to (10,0).
    cfg = [(0, 0), (0, 0), (10, 0), (10, 0), (3, 0), (2, 0), (9, 5)]
    check(cfg, [("maxp2", "at-pmax", (0, 0))] * 2 + [("maxp2", "at-pmax", (10, 0))] * 2 + [
        ("maxp2", "blocked", (3, 0)), ("maxp2", "move-carefully", (0, 0)),
        ("maxp2", "move-carefully", (10, 0))])


def test_maxp2_tie_is_frame_dependent_but_flagged():
    # (5,3) is at the same distance from both maximal points: "first" is the
    # first in the robot's own frame, so different frames may choose differently.
    cfg = [(0, 0), (0, 0), (10, 0), (10, 0), (5, 3)]
    chosen = set()
    for seed in range(30):
        r = decide_all(cfg, seed=seed, arithmetic="exact")["robots"][4]
        assert r["tie"] and r["case"] == "maxp2" and r["action"] == "move-carefully"
        chosen.add(tuple(r["destination"]))
    assert chosen == {("0", "0"), ("10", "0")}
    # In the global frame "first" is the lexicographically smaller point.
    r = decide_all(cfg, seed=0, arithmetic="exact", frames="global")["robots"][4]
    assert r["destination"] == ["0", "0"]


def test_sec_no_inside_all_move_to_centre():
    # right triangle: SEC centre is the hypotenuse's midpoint, all three on it
    check([(0, 0), (4, 0), (0, 4)], [("sec-no-inside", "move-to-centre", (2, 2))] * 3)


def test_sec_no_inside_with_multiplicities():
    # square with two robots at every corner: |MaxP| = 4, nobody inside
    cfg = [(0, 0), (2, 0), (2, 2), (0, 2)] * 2
    check(cfg, [("sec-no-inside", "move-to-centre", (1, 1))] * 8)


def test_sec_inside_at_centre_boundary_max_moves():
    # SEC centre (2,0), radius 2; robots at the centre; boundary points (0,0),
    # (4,0), (2,2) have 2 robots (maximal), (2,-2) has 1; centre has 1.
    cfg = [(0, 0)] * 2 + [(4, 0)] * 2 + [(2, 2)] * 2 + [(2, -2), (2, 0)]
    check(cfg, [("sec-inside-at-centre", "move-to-centre", (2, 0))] * 6 + [
        ("sec-inside-at-centre", "stay", (2, -2)), ("sec-inside-at-centre", "stay", (2, 0))])


def test_sec_inside_at_centre_when_the_centre_is_maximal_too():
    # |MaxP| = 4 including the centre: the centre's robots are Inside and stay
    cfg = [(0, 0), (4, 0), (2, 2), (2, 0)] * 2
    check(cfg, [("sec-inside-at-centre", "move-to-centre", (2, 0))] * 3 + [
        ("sec-inside-at-centre", "stay", (2, 0))] + [
        ("sec-inside-at-centre", "move-to-centre", (2, 0))] * 3 + [
        ("sec-inside-at-centre", "stay", (2, 0))])


def test_sec_inside_off_centre_inside_robots_move():
    # square corners and an inside robot at (1,2), not at the centre (2,2)
    cfg = [(0, 0), (4, 0), (4, 4), (0, 4), (1, 2)]
    check(cfg, [("sec-inside-off-centre", "stay", p) for p in cfg[:4]] + [
        ("sec-inside-off-centre", "move-to-centre", (2, 2))])


def test_sec_inside_off_centre_with_one_inside_at_centre():
    # two inside points, one at the centre (2,2), one not: both are Inside and move
    cfg = [(0, 0), (4, 0), (4, 4), (0, 4), (2, 2), (3, 2)]
    check(cfg, [("sec-inside-off-centre", "stay", p) for p in cfg[:4]] + [
        ("sec-inside-off-centre", "move-to-centre", (2, 2))] * 2)


def test_collinear_robots():
    # on a line: SEC on the extreme pair, centre (2,0); the inside ones move
    cfg = [(0, 0), (1, 0), (3, 0), (4, 0)] + [(0, 0), (1, 0), (3, 0), (4, 0)]
    check(cfg, [("sec-inside-off-centre", a, d) for a, d in [
        ("stay", (0, 0)), ("move-to-centre", (2, 0)), ("move-to-centre", (2, 0)), ("stay", (4, 0))]] * 2)


def test_point_exactly_on_the_circle_with_rational_irregular_coordinates():
    # (3/5, 4/5) and (-4/5, 3/5) are exactly on the unit circle around (0,0)
    # with (1,0) and (-1,0): no one inside
    cfg = [(1, 0), (-1, 0), (Fr(3, 5), Fr(4, 5)), (Fr(-4, 5), Fr(-3, 5))]
    check(cfg, [("sec-no-inside", "move-to-centre", (0, 0))] * 4)
    # moving one of them inside by 1/10^12 makes it Inside
    cfg[2] = (Fr(3, 5), Fr(4, 5) - Fr(1, 10**12))
    got = decisions(cfg, 0)
    assert got[2] == ("sec-inside-off-centre", "move-to-centre", (0, 0))
    assert got[0][1] == "stay"


def test_gathered_robots_stay():
    check([(Fr(1, 3), 7)] * 5, [("maxp1", "at-pmax", (Fr(1, 3), 7))] * 5)


def test_two_robots_two_points_is_maxp2_and_nobody_moves():
    check([(0, 0), (1, 0)], [("maxp2", "at-pmax", (0, 0)), ("maxp2", "at-pmax", (1, 0))])


def test_weak_detection_changes_what_the_algorithm_sees():
    # under strong detection (0,0) with 3 robots is the unique maximum; weak reads
    # both groups as "more than one": |MaxP| = 2
    cfg = [(0, 0)] * 3 + [(4, 0)] * 2 + [(1, 0)]
    strong = decisions(cfg, 0)
    weak = decisions(cfg, 0, multiplicity="weak", force=True)
    none = decisions(cfg, 0, multiplicity="none", force=True)
    assert strong[5][0] == "maxp1"
    assert weak[5][0] == "maxp2"
    assert none[5][0] == "sec-inside-off-centre"


@pytest.mark.parametrize("arithmetic", ["exact", "float"])
def test_float_decisions_match_exact(arithmetic):
    cfg = [(0, 0), (4, 0), (4, 4), (0, 4), (1, 2)]
    out = decide_all(cfg, seed=1, arithmetic=arithmetic)["robots"]
    assert [float(v) for v in out[4]["destination"]] == pytest.approx([2.0, 2.0], abs=1e-12)
