"""The pure transition, the backends and the run loop around them."""
from .transition import transition, decide, decide_step, apply_moves, Step, RobotStep
from .outcome import Outcome, OUTCOMES, RunResult, FairnessError
from .backends import Backend, InstantReport, ENGINES, choose_engine, make_backend
from .loop import Observer, Progress, Simulation

__all__ = ["transition", "decide", "decide_step", "apply_moves", "Step", "RobotStep", "Outcome", "OUTCOMES",
           "RunResult", "FairnessError", "Backend", "InstantReport", "ENGINES", "choose_engine",
           "make_backend", "Observer", "Progress", "Simulation"]
