"""gatherlab: oblivious mobile robots in the Look-Compute-Move model.

>>> import gatherlab
>>> gatherlab.simulate(n=5, init="disk", seed=1, scheduler="fsync", movement="rigid").outcome
'gathered'
"""
from .errors import GatherlabError
from .model.configuration import Configuration
from .api import simulate
from .engine import Simulation, RunResult, transition
from .algorithms import get_algorithm, algorithm_names

__version__ = "0.1.0"
__all__ = ["simulate", "Configuration", "Simulation", "RunResult", "transition",
           "get_algorithm", "algorithm_names", "GatherlabError", "__version__"]
