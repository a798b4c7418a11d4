"""Mesh motion for the CFD solver: rigid-body blending, quality watch, ALE (GCL) geometry."""
