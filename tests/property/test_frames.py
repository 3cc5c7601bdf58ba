"""Similarity frames: exact round trips and what they preserve."""
from hypothesis import given, settings
from hypothesis import strategies as st

from gatherlab._random import Slot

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


@settings(max_examples=300, deadline=None)
@given(st.integers(0, 2**64 - 1), st.one_of(st.just(-1), st.integers(0, 2**63 - 1)), st.integers(0, 10**9),
       st.sampled_from(list(Slot)), st.booleans())
def test_one_robot_draws_are_the_vectorized_draws(key, t, robot, slot, mirror):
    """The single-robot path (Python integers) hands out the very words and frames of the numpy one."""
    import numpy as np
    from gatherlab._random import draw, draws, uniform_int, uniform_int_one
    from gatherlab.model.frames import frame_parameters, frame_parameters_one
    assert draw(key, t, robot, slot) == int(draws(key, t, np.array([robot]), slot)[0])
    assert uniform_int_one(key, t, robot, slot, 0, 1 << 16) == int(uniform_int(key, t, [robot], slot, 0, 1 << 16)[0])
    many = frame_parameters(key, t, [robot], mirror_allowed=mirror)
    assert frame_parameters_one(key, t, robot, mirror_allowed=mirror) == tuple(
        bool(x[0]) if x.dtype == bool else int(x[0]) for x in many)
