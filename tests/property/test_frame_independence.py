"""A decision taken in any similarity frame equals the global one mapped back.

The only exception the paper allows is the documented tie of
``choose_closest_position``: then the robot picks one of the two maximal points.
"""
from hypothesis import given, settings
from hypothesis import strategies as st

from gatherlab.algorithms import get_algorithm
from gatherlab.engine.transition import decide
from gatherlab.geometry.frames import identity_frame
from gatherlab.geometry.kernel import ExactKernel, FloatKernel
from gatherlab.model.configuration import Configuration
from tests.strategies import configurations, rational_frames

EXACT = ExactKernel()


@settings(max_examples=300, deadline=None)
@given(configurations(max_size=9), rational_frames(), st.data())
def test_exact_decision_is_frame_independent(raw, frame, data):
    alg = get_algorithm("dieudonne-petit")
    config = Configuration(tuple(raw))
    r = data.draw(st.integers(0, config.n - 1))
    q = config.positions[r]
    g_dec, g_dest = decide(config, r, identity_frame(q, EXACT), alg, EXACT, "strong")
    l_dec, l_dest = decide(config, r, frame.at(q), alg, EXACT, "strong")
    assert l_dec.case == g_dec.case
    assert l_dec.tie == g_dec.tie
    if g_dec.tie:
        assert l_dest in config.max_points and l_dec.action == g_dec.action
    else:
        assert l_dest == g_dest and l_dec.action == g_dec.action


@settings(max_examples=200, deadline=None)
@given(configurations(max_size=9), rational_frames(), st.data())
def test_float_decision_follows_exact_one(raw, frame, data):
    alg = get_algorithm("dieudonne-petit")
    fk = FloatKernel(1e-9)
    exact = Configuration(tuple(raw))
    flt = Configuration(tuple((float(x), float(y)) for x, y in raw))
    r = data.draw(st.integers(0, exact.n - 1))
    e_dec, e_dest = decide(exact, r, frame.at(exact.positions[r]), alg, EXACT, "strong")
    f_dec, f_dest = decide(flt, r, frame.converted(fk).at(flt.positions[r]), alg, fk, "strong")
    assert (f_dec.case, f_dec.action, f_dec.tie) == (e_dec.case, e_dec.action, e_dec.tie)
    scale = max(1.0, max(abs(float(c)) for p in raw for c in p))
    assert abs(f_dest[0] - float(e_dest[0])) <= 1e-7 * scale
    assert abs(f_dest[1] - float(e_dest[1])) <= 1e-7 * scale
