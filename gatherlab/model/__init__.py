"""Configurations, views, multiplicity detection and the frames robots get."""
from .configuration import Configuration
from .view import View, sense, DETECTION
from .frames import FrameSource, FRAME_POLICIES

__all__ = ["Configuration", "View", "sense", "DETECTION", "FrameSource", "FRAME_POLICIES"]
