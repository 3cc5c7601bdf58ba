"""Figures (matplotlib is imported here only, never by the core)."""
