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
    from gatherlab.model.frames import FrameSource
    src = FrameSource("random", K, 12345)
    frames = [src.frame(r, (0, 0), t) for t in range(4) for r in range(50)]
    assert all(f.cos ** 2 + f.sin ** 2 == 1 and f.scale > 0 for f in frames)
    assert any(f.mirror for f in frames) and not all(f.mirror for f in frames)
    assert len({(f.cos, f.sin) for f in frames}) > 50  # many different angles
    chiral = FrameSource("chirality", K, 12345)
    assert not any(chiral.frame(r, (0, 0), 3).mirror for r in range(50))
    fixed = FrameSource("fixed", K, 12345)
    assert fixed.frame(7, (0, 0), 1) == fixed.frame(7, (0, 0), 9) != fixed.frame(8, (0, 0), 1)
    # a pure function of (run, instant, robot): the vectorized draw agrees
    a, b, c, k, m = src.parameters(2, np.arange(50))
    f = src.frame(13, (0, 0), 2)
    from fractions import Fraction
    assert (f.cos, f.sin, f.scale, f.mirror) == (Fraction(int(a[13]), int(c[13])), Fraction(int(b[13]), int(c[13])),
                                                 Fraction(int(k[13]), 16), bool(m[13]))
