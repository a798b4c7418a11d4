"""Aerodynamic loads from a table over the boosters' poses: the seed paper's "method 1"."""
