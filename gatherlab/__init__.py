"""gatherlab: oblivious mobile robots in the Look-Compute-Move model.

>>> import gatherlab
>>> gatherlab.simulate(n=5, init="disk", seed=1, scheduler="fsync", movement="rigid").outcome
'gathered'
"""
from .errors import GatherlabError, ModelWarning
from .model.configuration import Configuration
from .algorithms import get_algorithm, algorithm_names
from .algorithms.check import check_algorithm
from .engine.schedule_check import check_scheduler
from .engine import Outcome, RunResult, Simulation, transition
from .experiments import RunSpec
from .claims.certificate import Certificate
from .api import simulate, simulate_many, decide_all, hunt, read_sweep
from .viz.notebook import install as _install_displays, player

_install_displays()

__version__ = "0.1.0"
__all__ = ["simulate", "simulate_many", "decide_all", "hunt", "read_sweep", "player",
           "RunSpec", "Outcome", "Configuration", "Simulation", "RunResult",
           "transition", "get_algorithm", "algorithm_names", "check_algorithm", "check_scheduler", "Certificate",
           "GatherlabError", "ModelWarning", "__version__"]
