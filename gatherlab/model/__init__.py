"""Configurations, views and multiplicity detection."""
from .configuration import Configuration
from .view import View, sense, DETECTION

__all__ = ["Configuration", "View", "sense", "DETECTION"]
