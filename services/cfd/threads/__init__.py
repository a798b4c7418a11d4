"""What the CFD kernels need to share work between threads beyond numba's prange."""
