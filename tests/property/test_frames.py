"""Similarity frames: exact round trips and what they preserve."""
from hypothesis import given, settings

from gatherlab.geometry.kernel import ExactKernel
from tests.strategies import point, rational_frames

K = ExactKernel()


@settings(max_examples=200, deadline=None)
@given(rational_frames(), point)
def test_exact_round_trip(frame, p):
    assert frame.to_global(frame.to_local(p)) == p
    assert frame.to_local(frame.to_global(p)) == p


@settings(max_examples=200, deadline=None)
@given(rational_frames(), point, point, point)
def test_similarity_preserves_ratios_and_flips_orientation_iff_mirrored(frame, a, b, c):
    la, lb, lc = map(frame.to_local, (a, b, c))
    assert frame.to_local(frame.origin) == (0, 0)
    assert K.sq_dist(la, lb) == frame.scale ** 2 * K.sq_dist(a, b)
    o, lo = K.orientation(a, b, c), K.orientation(la, lb, lc)
    assert lo == (-o if frame.mirror else o)


def test_random_frames_are_rational_rotations():
    import numpy as np
    from gatherlab.geometry.frames import random_rational_frame
    rng = np.random.default_rng(0)
    frames = [random_rational_frame(rng, (0, 0)) for _ in range(200)]
    assert all(f.cos ** 2 + f.sin ** 2 == 1 and f.scale > 0 for f in frames)
    assert any(f.mirror for f in frames) and not all(f.mirror for f in frames)
    assert len({(f.cos, f.sin) for f in frames}) > 50  # many different angles
    assert not any(random_rational_frame(rng, (0, 0), mirror_allowed=False).mirror for _ in range(50))
