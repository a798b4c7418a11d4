"""Meshing: gmsh generation from scenario shapes, and the raw mesh the solver reads.

Entry point: `generate.generate_mesh(scenario, preset, poses) -> raw.RawMesh`.
Modules, one job each:
- raw.py          the contract with the solver (RawMesh, Patch)
- generate.py     orchestration
- presets.py      the PRESETS table of mesh sizes, by name (light)
- bodies.py       scenario bodies placed at poses (quaternions w, x, y, z)
- farfield.py     the far-field box and its [cfd] keys
- symmetry.py     symmetry planes: kept bodies, mirror pairs, refusals
- occ_geometry.py gmsh OCC solids (revolution, STEP, STL), boolean cut, face kinds
- sizing.py       the size field (Numba), fine at walls and in gaps between bodies
- extract.py      gmsh mesh -> numpy arrays
- topology.py     tet and boundary orientation from coordinates, conformity check
- quality.py      tet volume and mean-ratio kernels (Numba)
- checks.py       boundary identities (area vectors, enclosed volume, faceting bound)
- stl.py          STL reading
This package imports nothing heavy itself, so `raw` stays cheap to import.
"""
