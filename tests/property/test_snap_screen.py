"""The fast engine's screen before its snap table (``VectorBackend._apart``) never
says "apart" when a stop is within eps of a point or of another stop, with the
kernel's own test (squares against eps²), on the very boundary too."""
from __future__ import annotations

import numpy as np
from hypothesis import given, settings, strategies as st

from gatherlab.engine.backends import VectorBackend

EPS = 1e-9
# coordinates on a coarse grid, plus offsets of about eps (below, at and above it) that make near pairs;
# the stops on a smaller grid than the points, so that stops near each other but far from every point are common
OFFSET = st.sampled_from([0.0, EPS / 2, EPS * (1 - 2 ** -40), EPS, EPS * (1 + 2 ** -40), 2 * EPS, -EPS, 3e-7])


def _points(bases):
    coord = st.builds(lambda b, o: b + o, st.sampled_from(bases), OFFSET)
    return st.lists(st.tuples(coord, coord), min_size=1, max_size=12)


STOPS, POINTS = _points([0.0, 0.5]), _points([0.0, 0.5, 1.0, 1.5, 2.0])

def _near(S, Q, eps):
    """The snap table's own test, in the same float operations: (dx·dx + dy·dy) <= eps·eps."""
    e2 = eps * eps

    def close(a, b):
        dx, dy = a[0] - b[0], a[1] - b[1]
        return dx * dx + dy * dy <= e2

    return any(close(s, q) for s in S for q in Q) or any(close(s, t) for i, s in enumerate(S)
                                                             for j, t in enumerate(S) if j != i)


@settings(max_examples=400, deadline=None)
@given(STOPS, POINTS)
def test_the_screen_passes_every_near_pair_to_the_table(stops, points):
    S, Q = np.array(stops, dtype=float), np.array(points, dtype=float)
    if VectorBackend._apart(S, Q, EPS):
        assert not _near(S.tolist(), Q.tolist(), EPS)


def test_the_screen_says_apart_for_robots_far_from_each_other():
    """It is worth its cost: on a start of the Mesa benchmark's kind it skips the table."""
    rng = np.random.default_rng(1)
    P = rng.uniform(0, 100, size=(100, 2))
    centre = np.broadcast_to(P.mean(axis=0), P.shape)
    stops = P + 0.5 * (centre - P) / np.hypot(*(centre - P).T)[:, None]
    assert VectorBackend._apart(stops, np.concatenate([centre, P[:0]]), 1e-9 * 100)
    assert not VectorBackend._apart(stops, np.concatenate([centre, stops[3:4] + 1e-8]), 1e-9 * 100)


def test_the_screen_sees_a_stop_near_another_or_near_a_point_on_either_side():
    far = np.array([[5.0, 5.0]])
    for gap in (0.0, EPS / 2, EPS, -EPS):
        assert not VectorBackend._apart(np.array([[0.0, 0.0], [gap, EPS / 4]]), far, EPS)
        assert not VectorBackend._apart(np.array([[0.0, 0.0], [3.0, 0.0]]), np.array([[gap, 0.0], [5.0, 5.0]]), EPS)
    assert VectorBackend._apart(np.array([[0.0, 0.0], [3 * EPS, 0.0]]), far, EPS)


@settings(max_examples=600, deadline=None)
@given(st.sampled_from([2.0 ** -498, 1e-6, 1.0, 2.0 ** 20, 1e6, 1e150]),
       st.sampled_from([1e-18, 2.0 ** -53, 1e-15, 1e-12, 1e-9, 1e-6]), st.data())
def test_the_screen_is_sound_at_every_scale_and_for_an_eps_below_a_rounding(scale, rel, data):
    """Coordinates far from the origin against a tiny eps (below a unit in the last place, as on a start
    the precision guard has not judged yet), tiny configurations whose eps² is not a normal float, and
    the largest ones: never "apart" when the table's squares find a stop near something."""
    eps = rel * scale
    centre = data.draw(st.sampled_from([0.0, scale, 3 * scale, -scale]))
    step = st.sampled_from([0.0, eps / 2, eps, -eps, 2 * eps, scale / 8, -scale / 4])

    def points(k):
        one = st.builds(lambda a, b, c, d: (centre + a + c, b + d), step, step, st.sampled_from([0.0, scale / 2]),
                        st.sampled_from([0.0, -scale / 2]))
        return data.draw(st.lists(one, min_size=1, max_size=k))

    S, Q = np.array(points(8)), np.array(points(8))
    if VectorBackend._apart(S, Q, eps):
        assert not _near(S.tolist(), Q.tolist(), eps)


def test_the_screen_leaves_to_the_table_what_its_roundings_hide():
    """Found by a review: an eps below half a unit in the last place of the abscissa (the window
    [x - 2 eps, x + 2 eps] rounds to one point), a rounding tie at the window's end, and an eps whose
    square underflows (the table's squares then meet at many times eps): the table decides."""
    assert not VectorBackend._apart(np.array([[1e6, 1e-13]]), np.array([[1e6, 0.0]]), 1e-12)
    assert not VectorBackend._apart(np.array([[1 - 2 ** -53, 0.0]]), np.array([[1.0, 0.0]]), 2.0 ** -53)
    tiny = 2.0 ** -498
    assert not VectorBackend._apart(np.array([[0.0, 0.0]]), np.array([[tiny, tiny]]), 1e-14 * tiny)
    assert VectorBackend._apart(np.zeros((0, 2)), np.array([[0.0, 0.0]]), 1e-9)  # (no stop: nothing to snap)
