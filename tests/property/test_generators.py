"""The start generators' float arrays are the floats of their exact rationals, from the same draws."""
import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from gatherlab.experiments.generators import generate, generate_array


@settings(max_examples=300, deadline=None)
@given(st.sampled_from(["disk", "collinear"]), st.integers(1, 60), st.integers(0, 2**64 - 1))
def test_an_array_start_is_the_rational_start_in_floats(name, n, seed):
    exact_rng, array_rng = np.random.default_rng(seed), np.random.default_rng(seed)
    want = np.array([[float(x), float(y)] for x, y in generate(name, n, exact_rng)])
    got = generate_array(name, n, array_rng)
    assert got is not None and got.shape == (n, 2)
    assert (got == want).all() and (np.signbit(got) == np.signbit(want)).all()
    # the stream is left where the rational generator leaves it
    assert exact_rng.integers(2**62) == array_rng.integers(2**62)


def test_generators_without_an_array_form_say_so():
    assert generate_array("clusters", 5, np.random.default_rng(0)) is None
    assert generate_array("polygon", 5, np.random.default_rng(0)) is None
