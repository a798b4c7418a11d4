"""Least-squares gradients of cell values, on a stencil chosen by name (`[cfd] gradient_stencil`).

STENCILS is the registry of stencil names; this module imports nothing, so that the
scenario loader can offer them.
- stencil.py        GradientStencil: the gradients and limiter bounds on the named stencil
- least_squares.py  the pieces shared with the remesh reconstruction: cells around each
                    node, the distinct vertex stencil, the weight, the 3x3 inverse
"""

STENCILS = ("vertex", "face")
