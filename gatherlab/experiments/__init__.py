"""Runs as values (RunSpec), start generators and configuration files."""
from .generators import generate, GENERATORS
from .files import read_configuration
from .runspec import DEFAULTS, RunSpec
from .run import build, run

__all__ = ["generate", "GENERATORS", "read_configuration", "DEFAULTS", "RunSpec", "build", "run"]
