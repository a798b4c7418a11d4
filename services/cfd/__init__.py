"""Our own 3D Euler finite-volume solver on unstructured tetrahedra (Numba).

Each room, and what it is (see docs/numerics.md for the equations):
- participant.py   the service: the CFD as a lockstep participant on the bus
- settings.py      the [cfd] table: every key declared once, as frozen settings objects
- errors.py        the CFD's input errors
- mesh/            gmsh generation of the scenario geometry -> RawMesh (raw.py), the
                   RawMesh -> FVMesh step (finite_volume.py), presets, and structured
                   box meshes for verification cases (boxmesh.py)
- euler/           the discrete equations: gas.py (state, free stream), boundary.py,
                   residual.py (R(U), SpatialOperator), loads.py (wall pressure -> loads)
- flux/            upwind fluxes by name: hllc.py, roe.py (euler.py: the exact flux)
- limiters/        slope limiters by name: venkatakrishnan.py, barth_jespersen.py
- gradients/       least-squares gradients on a stencil by name (stencil.py) and the
                   pieces they share with remesh/ (least_squares.py)
- time/            steady.py (local dt, implicit.py: LU-SGS in lusgs.py; block.py; the
                   sweeps shared by threads, sweep_blocks.py, shared_sweeps.py), explicit.py
                   (SSP-RK3), dual.py (BDF2 dual time), ale_dual.py (moving mesh),
                   predictors.py (start of the sub-iterations, by name)
- threads/         what threads that wait on each other need: atomics, the gate
- motion/          the mesh following the bodies (deformation, GCL grid speeds, watch)
- remesh/          regeneration and the conservative transfer of the flow
- coupled/         one run's flow, one coupling step at a time (no bus code)
- steady_case/     the t0 steady flow on its own (`jettison cfd steady`) and its cache
"""
