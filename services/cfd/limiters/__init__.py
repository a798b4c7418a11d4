"""Slope limiters, chosen by name: `limiter = "venkatakrishnan"` means limiters/venkatakrishnan.py.

LIMITERS is the registry: name -> the integer id that kernels take ("none": phi = 1);
cell.py holds the kernel that applies the named limiter per cell. This module
imports nothing, so that the scenario loader can offer the names.
"""

NONE_ID = -1
LIMITERS = {"venkatakrishnan": 0, "barth_jespersen": 1, "none": NONE_ID}
