"""Simulation: reference, wind and noise signals, and (later) the compiled engine."""
