"""The pure transition and the Simulation shell around it."""
from .transition import transition, decide, Step, RobotStep
from .simulation import Simulation, RunResult, OUTCOMES

__all__ = ["transition", "decide", "Step", "RobotStep", "Simulation", "RunResult", "OUTCOMES"]
