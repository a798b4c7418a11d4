"""Remeshing support: conservative transfer of the solution from an old mesh to a new one."""
