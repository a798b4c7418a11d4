"""Meshing: gmsh generation from scenario shapes, and the raw mesh the solver reads."""
