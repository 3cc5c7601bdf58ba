from fractions import Fraction

import pytest

from gatherlab.geometry.kernel import ExactKernel, FloatKernel


@pytest.fixture(params=["exact", "float"])
def kernel(request):
    """Every geometry test runs under both kernels."""
    return ExactKernel() if request.param == "exact" else FloatKernel(1e-9)


def F(*xs):
    return tuple(Fraction(x) for x in xs)
