"""The discrete Euler equations on an FVMesh, and what they give on the walls.

- gas.py       primitive/conservative conversions, the free stream of [flow]
- boundary.py  slip wall (moving), symmetry, characteristic far field: ghost states
               and the wall pressure
- residual.py  R(U): the finite-volume operator (SpatialOperator); flux/ and limiters/
               are its variants by name, gradients/ its reconstruction
- loads.py     wall pressure -> force and moment per body (symmetry mirrors)
"""
