"""Tetrahedron volume and mean-ratio kernels against hand-computed values."""

from __future__ import annotations

import numpy as np
import pytest

from jettison.services.cfd.mesh.quality import quality_summary, tet_health, tet_mean_ratio, tet_volumes
from jettison.services.cfd.mesh.topology import orient_tets

REGULAR = np.array([[1.0, 1.0, 1.0], [1.0, -1.0, -1.0], [-1.0, 1.0, -1.0], [-1.0, -1.0, 1.0]])
CORNER = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])


def test_volume_of_the_unit_corner_tet_and_its_mirror():
    """Reference: the corner tet (0, e_x, e_y, e_z) has volume 1/6, positive for this
    order (e_x x e_y = e_z points toward the fourth node); swapping two nodes flips the
    sign. Exact in floating point."""
    tets = np.array([[0, 1, 2, 3], [0, 2, 1, 3]])
    assert tet_volumes(CORNER, tets).tolist() == [1.0 / 6.0, -1.0 / 6.0]


def test_orientation_fix_makes_every_volume_positive():
    """Reference: swapping the last two nodes of a negative tet negates its volume;
    orient_tets must leave |V| unchanged and every V > 0."""
    tets = np.array([[0, 1, 2, 3], [0, 2, 1, 3], [1, 0, 2, 3], [3, 2, 1, 0]])
    fixed = orient_tets(CORNER, tets)
    assert np.allclose(tet_volumes(CORNER, fixed), 1.0 / 6.0, rtol=0, atol=1e-15)


def test_mean_ratio_is_one_for_regular_and_scale_invariant():
    """Reference: q = 12 (3V)^(2/3) / sum l² is 1 for a regular tet (edge a: V =
    a³/(6 sqrt 2), sum l² = 6 a²) at any scale; the corner tet gives
    12 (1/2)^(2/3) / 9 = 0.8399 (V = 1/6, edges 1, 1, 1, sqrt2 x3). Round-off 1e-12."""
    tet = np.array([[0, 1, 2, 3]])
    assert tet_mean_ratio(REGULAR, tet)[0] == pytest.approx(1.0, abs=1e-12)
    assert tet_mean_ratio(1e-3 * REGULAR + 5.0, tet)[0] == pytest.approx(1.0, abs=1e-12)
    assert tet_mean_ratio(CORNER, tet)[0] == pytest.approx(12 * 0.5 ** (2 / 3) / 9, abs=1e-12)


def test_mean_ratio_vanishes_for_a_flat_tet():
    """Reference: four coplanar nodes have V = 0, hence q = 0 exactly."""
    flat = CORNER.copy()
    flat[3] = [0.3, 0.3, 0.0]
    assert tet_mean_ratio(flat, np.array([[0, 1, 2, 3]]))[0] == 0.0


def test_summary_reports_count_and_extremes():
    """Reference: the two tets above: count 2, quality min = corner, max = regular."""
    nodes = np.vstack([REGULAR, CORNER + 3.0])
    summary = quality_summary(nodes, np.array([[0, 1, 2, 3], [4, 5, 6, 7]]))
    assert summary["cells"] == 2
    assert summary["quality_max"] == pytest.approx(1.0, abs=1e-12)
    assert summary["quality_min"] == pytest.approx(12 * 0.5 ** (2 / 3) / 9, abs=1e-12)


def test_the_watch_summary_is_the_minima_of_the_per_tet_kernels():
    """tet_health (the mesh-motion watch's one pass) against the per-tet kernels: the
    least quality and volume and the count of tets with V <= 0, exactly (minima round
    nothing), on a jittered box mesh kept valid and one jittered until tets invert."""
    from jettison.services.cfd.mesh.boxmesh import box_mesh

    raw = box_mesh((6, 5, 4), (1.0, 0.8, 0.6))
    rng = np.random.default_rng(7)
    for scale, inverts in ((0.005, False), (0.08, True)):
        nodes = raw.nodes + scale * rng.normal(size=raw.nodes.shape)
        volumes, quality = tet_volumes(nodes, raw.tets), tet_mean_ratio(nodes, raw.tets)
        inverted = int(np.count_nonzero(volumes <= 0.0))
        assert (inverted > 0) == inverts
        assert tet_health(nodes, raw.tets) == (quality.min(), volumes.min(), inverted)
