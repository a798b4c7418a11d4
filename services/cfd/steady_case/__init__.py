"""The steady flow of a scenario at its t = 0 poses, and its cache across runs.

- run.py             `jettison cfd steady SCENARIO`: mesh, converge, loads
- cache.py           converged t0 flows on disk, keyed by mesh, [flow], [cfd] and solver source
- source_closure.py  the project's source files a module depends on (for the cache key)
"""

from .run import add_cli, run_steady, solve_steady_on_mesh

__all__ = ["add_cli", "run_steady", "solve_steady_on_mesh"]
