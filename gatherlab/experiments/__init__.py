"""Initial configurations (generators and files)."""
from .generators import generate, GENERATORS
from .files import read_configuration

__all__ = ["generate", "GENERATORS", "read_configuration"]
