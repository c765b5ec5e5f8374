"""The mounted set: a validated machine turned into the reduced linear model (no I/O)."""
