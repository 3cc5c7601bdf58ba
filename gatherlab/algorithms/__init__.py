"""Algorithms: the protocol, the registry, the paper's algorithm and baselines."""
from .base import Algorithm, Decision, register, get_algorithm, algorithm_names
from . import dieudonne_petit, baselines, variants  # noqa: F401  (registers them)
from .dieudonne_petit import DieudonnePetit

__all__ = ["Algorithm", "Decision", "register", "get_algorithm", "algorithm_names", "DieudonnePetit"]
