"""Roache's grid convergence index on three meshes, as Celik et al. set it out.

Celik, Ghia, Roache, Freitas, Coleman, Raad, "Procedure for estimation and reporting of
uncertainty due to discretization in CFD applications", J. Fluids Eng. 130 (2008) 078001.
Meshes 1 (finest), 2, 3 (coarsest) of N1 > N2 > N3 cells in 3D have the representative
sizes h = N^(-1/3), ratios r21 = h2/h1 and r32 = h3/h2 (need not be equal). With
e21 = f2 - f1, e32 = f3 - f2 and s = sign(e32/e21), the observed order p solves

    p = |ln|e32/e21| + q(p)| / ln r21,   q(p) = ln((r21^p - s) / (r32^p - s))

(fixed-point iteration from q = 0), the extrapolated value is
f_ext = (r21^p f1 - f2) / (r21^p - 1), and with the safety factor 1.25 of a
three-mesh study

    GCI_fine   = 1.25 |e21 / f1| / (r21^p - 1)          (the band about f1)
    GCI_medium = 1.25 |e21 / f2| r21^p / (r21^p - 1)    (the band about f2)

Oscillatory convergence (s < 0) is flagged: the GCI then is only indicative.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

SAFETY = 1.25


@dataclass(frozen=True)
class ThreeMeshStudy:
    values: tuple[float, float, float]  # f1 (finest), f2, f3
    cells: tuple[int, int, int]
    order: float  # observed p
    extrapolated: float  # f_ext from meshes 1 and 2
    gci_fine: float  # relative, about f1
    gci_medium: float  # relative, about f2
    oscillatory: bool  # e32 / e21 < 0

    @property
    def ratios(self) -> tuple[float, float]:
        n1, n2, n3 = self.cells
        return (n1 / n2) ** (1 / 3), (n2 / n3) ** (1 / 3)


def three_mesh(values: tuple[float, float, float], cells: tuple[int, int, int],
               iterations: int = 200, tolerance: float = 1e-12) -> ThreeMeshStudy | None:
    """The study of one figure on meshes fine, medium, coarse; None when two meshes give
    the same value (no order can be observed: the figure has converged to round-off)."""
    f1, f2, f3 = values
    n1, n2, n3 = cells
    r21, r32 = (n1 / n2) ** (1 / 3), (n2 / n3) ** (1 / 3)
    e21, e32 = f2 - f1, f3 - f2
    if e21 == 0.0 or e32 == 0.0:
        return None
    s = math.copysign(1.0, e32 / e21)
    p, q = 0.0, 0.0
    for _ in range(iterations):
        p_new = abs(math.log(abs(e32 / e21)) + q) / math.log(r21)
        q = math.log((r21 ** p_new - s) / (r32 ** p_new - s))
        if abs(p_new - p) < tolerance:
            p = p_new
            break
        p = p_new
    growth = r21 ** p
    extrapolated = (growth * f1 - f2) / (growth - 1.0)
    return ThreeMeshStudy(values, cells, p, extrapolated,
                          SAFETY * abs(e21 / f1) / (growth - 1.0),
                          SAFETY * abs(e21 / f2) * growth / (growth - 1.0), s < 0)


def scatter_range(values: tuple[float, float, float], cells: tuple[int, int, int],
                  scatter: float) -> dict | None:
    """How far the study moves when each value moves by its run-to-run scatter (a
    relative amount, e.g. the remesh scatter of docs/verification.md): the least and
    largest observed order and GCIs over the 8 corners f_i (1 ± scatter). The order
    follows |e32/e21|, which is monotone in each value while neither difference changes
    sign, so then the corners bound it; None when a corner has two equal values. A range
    that spans the formal order and far beyond says that the three runs do not
    determine the order."""
    studies = []
    for signs in ((a, b, c) for a in (-1, 1) for b in (-1, 1) for c in (-1, 1)):
        moved = tuple(v * (1.0 + s * scatter) for v, s in zip(values, signs, strict=True))
        result = three_mesh(moved, cells)
        if result is None:
            return None
        studies.append(result)
    return {"scatter": scatter,
            "order": [min(s.order for s in studies), max(s.order for s in studies)],
            "gci_fine": [min(s.gci_fine for s in studies), max(s.gci_fine for s in studies)],
            "gci_medium": [min(s.gci_medium for s in studies), max(s.gci_medium for s in studies)]}
