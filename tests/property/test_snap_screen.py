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
    e2 = eps * eps
    for i, s in enumerate(S):
        if any((s[0] - q[0]) ** 2 + (s[1] - q[1]) ** 2 <= e2 for q in Q):
            return True
        if any((s[0] - t[0]) ** 2 + (s[1] - t[1]) ** 2 <= e2 for j, t in enumerate(S) if j != i):
            return True
    return False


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
