"""Adversarial search for counterexamples (drives engine.transition)."""
from .hunt import Hunt, format_report

__all__ = ["Hunt", "format_report"]
