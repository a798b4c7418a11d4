"""The grid convergence index against its published worked example and a manufactured one.

Celik et al. (J. Fluids Eng. 130, 2008), Table 1, first column: N = 18000, 8000, 4500
cells (2D), f = 6.063, 5.972, 5.863 gives r21 = 1.5, r32 = 1.333, p = 1.53,
f_ext = 6.1685, e_a = 1.5 %, GCI_fine = 2.2 %. Our module is 3D (h = N^-1/3), so the
example's 2D counts are given as the 3D counts with the same ratios.
"""

from __future__ import annotations

import pytest

from jettison.verification.gci import three_mesh


def cells_3d(counts_2d):
    """3D cell counts whose cube-root ratios equal the 2D counts' square-root ratios."""
    return tuple(round(1e3 * (n / counts_2d[-1]) ** 1.5 * 1000) for n in counts_2d)


def test_celik_table_1():
    study = three_mesh((6.063, 5.972, 5.863), cells_3d((18000, 8000, 4500)))
    r21, r32 = study.ratios
    assert r21 == pytest.approx(1.5, abs=1e-4) and r32 == pytest.approx(1.333, abs=1e-3)
    assert study.order == pytest.approx(1.53, abs=0.005)
    assert study.extrapolated == pytest.approx(6.1685, abs=5e-4)
    assert study.gci_fine == pytest.approx(0.022, abs=0.0005)
    assert not study.oscillatory


@pytest.mark.parametrize("p", [1.0, 2.0, 2.7])
def test_a_manufactured_series_gives_its_order_and_limit(p):
    """f(h) = 3 + 0.4 h^p on unequal ratios: the observed order and the limit are exact."""
    cells = (302_000, 131_000, 31_900)
    h = [n ** (-1 / 3) for n in cells]
    values = tuple(3.0 + 0.4 * (x / h[0]) ** p for x in h)
    study = three_mesh(values, cells)
    assert study.order == pytest.approx(p, rel=1e-9)
    assert study.extrapolated == pytest.approx(3.0, rel=1e-9)
    # The band about the fine value covers the exact limit, with the safety factor to spare.
    assert abs(values[0] - 3.0) / values[0] < study.gci_fine


def test_equal_values_observe_no_order():
    assert three_mesh((1.0, 1.0, 1.2), (8, 4, 2)) is None


def test_the_scatter_range_bounds_every_perturbation_inside_it():
    """A manufactured p = 2 series: with no scatter the range is the order itself; with
    0.2 % scatter, every one of 2000 random perturbations inside the box (a second,
    brute-force evaluation) gives an order and GCI within the corners' range."""
    import numpy as np

    from jettison.verification.gci import scatter_range

    cells = (302_000, 131_000, 31_900)
    h = [n ** (-1 / 3) for n in cells]
    values = tuple(3.0 + 0.4 * (x / h[0]) ** 2 for x in h)
    exact = scatter_range(values, cells, 0.0)
    assert exact["order"] == pytest.approx([2.0, 2.0], rel=1e-9)
    bounds = scatter_range(values, cells, 2e-3)
    rng = np.random.default_rng(3)
    for _ in range(2000):
        moved = tuple(v * (1.0 + 2e-3 * u) for v, u in zip(values, rng.uniform(-1, 1, 3), strict=True))
        study = three_mesh(moved, cells)
        assert bounds["order"][0] - 1e-9 <= study.order <= bounds["order"][1] + 1e-9
        assert bounds["gci_fine"][0] - 1e-12 <= study.gci_fine <= bounds["gci_fine"][1] + 1e-12
    assert bounds["order"][0] < 2.0 < bounds["order"][1]
