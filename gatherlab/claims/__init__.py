"""The paper's claims as monitors, and the independent certificate checker."""
from .monitors import CLAIMS, PROGRESS, SAFETY, Analysis, Failure, check_configuration, check_transition

__all__ = ["CLAIMS", "PROGRESS", "SAFETY", "Analysis", "Failure", "check_configuration", "check_transition"]
