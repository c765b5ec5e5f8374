"""Analyses over the mounted set: the design check, run-up, selection, decomposition, calibration."""
