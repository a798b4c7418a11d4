"""Studies of many runs: parametric sweeps and Monte Carlo dispersions (docs/studies.md).

grid.py (sweep grids, study files), dispersions.py (distributions, samplers),
keys.py (the dotted key names a study sets), cases.py (each case's scenario file),
execute.py (local slots or Dask), results.py (the table), stats.py (stats.json),
study.py (from start to end), cli.py (the two commands).
"""
