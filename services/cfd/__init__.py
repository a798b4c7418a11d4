"""Our own 3D Euler finite-volume solver on unstructured tetrahedra (Numba).

Where each idea lives (see docs/numerics.md for the equations):
- mesh/            gmsh generation of the scenario geometry -> RawMesh (mesh/raw.py)
- preprocess.py    RawMesh -> FVMesh: faces, owner/neighbour, normals, volumes, patches
- gas.py           primitive/conservative conversions, the free stream of [flow]
- flux/            upwind fluxes by name: hllc.py, roe.py (euler.py: the exact flux)
- gradients.py     least-squares gradients
- least_squares.py vertex stencils and the least-squares pieces gradients.py and remesh/ share
- limiters/        venkatakrishnan.py, barth_jespersen.py
- boundary.py      slip wall (moving), symmetry, characteristic far field
- residual.py      R(U): the finite-volume operator (SpatialOperator)
- time/            steady.py (local dt, LU-SGS in lusgs.py), explicit.py (SSP-RK3),
                   dual.py (BDF2 dual time stepping)
- loads.py         wall pressure -> force and moment per body (symmetry mirrors)
- settings.py      the [cfd] keys and their defaults
- steady_case.py   `jettison cfd steady SCENARIO`
- boxmesh.py       structured tet meshes of mapped boxes, for verification cases
"""
