"""Our own 3D Euler finite-volume solver on unstructured tetrahedra (Numba)."""
