"""Figures from standards: ISO 8528-9 vibration limits, ISO 21940-11 balance grades (pure, no I/O)."""
