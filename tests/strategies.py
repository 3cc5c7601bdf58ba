"""Hypothesis strategies: small rational configurations, shrinking to simple ones."""
from fractions import Fraction

from hypothesis import strategies as st

coord = st.integers(-8, 8).map(Fraction) | st.fractions(min_value=-8, max_value=8, max_denominator=16)
point = st.tuples(coord, coord)


@st.composite
def configurations(draw, min_size=1, max_size=9):
    """Robots on few distinct points, so multiplicities and degeneracies are common."""
    distinct = draw(st.lists(point, min_size=1, max_size=max_size, unique=True))
    n = draw(st.integers(max(min_size, len(distinct)), max(max_size, len(distinct))))
    extra = draw(st.lists(st.sampled_from(distinct), min_size=n - len(distinct), max_size=n - len(distinct)))
    return distinct + extra


@st.composite
def rational_frames(draw):
    from gatherlab.geometry.frames import Frame

    u = draw(st.integers(2, 30))
    v = draw(st.integers(1, u - 1))
    a, b, c = u * u - v * v, 2 * u * v, u * u + v * v
    if draw(st.booleans()):
        a, b = b, a
    sx, sy = draw(st.sampled_from([1, -1])), draw(st.sampled_from([1, -1]))
    scale = draw(st.fractions(min_value=Fraction(1, 16), max_value=16, max_denominator=32).filter(lambda s: s > 0))
    return Frame(draw(point), Fraction(sx * a, c), Fraction(sy * b, c), scale, draw(st.booleans()))
