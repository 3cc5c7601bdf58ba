"""Kernels, predicates and constructions, the SEC, the convex hull, similarity frames."""
from .kernel import ExactKernel, FloatKernel, make_kernel, parse_number
from .sec import Circle, smallest_enclosing_circle, is_enclosing, is_minimal
from .hull import convex_hull, point_in_hull
from .frames import Frame

__all__ = [
    "ExactKernel", "FloatKernel", "make_kernel", "parse_number", "Circle",
    "smallest_enclosing_circle", "is_enclosing", "is_minimal", "convex_hull",
    "point_in_hull", "Frame",
]
