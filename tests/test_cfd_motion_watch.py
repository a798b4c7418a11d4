"""Quality watch (motion/watch.py): remesh one step before the mesh goes bad.

Reference: with node motion linear in time the one-step extrapolation is exact, so
the watch must say REMESH_AFTER exactly at the last step whose mesh is still good,
judged by measuring every step's mesh independently (volumes, mean-ratio quality).
"""

import numpy as np
import pytest

from jettison.services.cfd.mesh.boxmesh import box_mesh
from jettison.services.cfd.motion.watch import Decision, QualityWatch, WatchSettings, mesh_health


@pytest.fixture(scope="module")
def raw():
    return box_mesh((5, 5, 5), jitter=0.15, seed=2)


def squeezed(nodes, n, rate=0.09):
    """Step n of a flattening in z, linear in time: z' = z (1 - rate n)."""
    x = nodes.copy()
    x[:, 2] *= 1.0 - rate * n
    return x


def test_remesh_flagged_one_step_ahead(raw):
    settings = WatchSettings(min_quality_ratio=0.3)
    watch = QualityWatch(raw.nodes, raw.tets, settings)
    limit = watch.quality_limit
    assert limit == pytest.approx(0.3 * mesh_health(raw.nodes, raw.tets).min_quality)
    decisions, good = [], []
    for n in range(1, 12):
        x = squeezed(raw.nodes, n)
        decisions.append(watch.check(x).decision)
        good.append(mesh_health(x, raw.tets).good(limit))
    first_bad = good.index(False)
    assert first_bad >= 2  # the case does degrade gradually
    assert decisions[:first_bad - 1] == [Decision.KEEP] * (first_bad - 1)
    assert decisions[first_bad - 1] is Decision.REMESH_AFTER


def test_sudden_jump_means_remesh_before(raw):
    """A mesh that is already bad (no warning possible) is refused for the step."""
    watch = QualityWatch(raw.nodes, raw.tets)
    x = raw.nodes.copy()
    x[:, 2] *= -1.0  # every tet inverted
    report = watch.check(x)
    assert report.decision is Decision.REMESH_BEFORE
    assert report.now.inverted == raw.tets.shape[0]
    assert report.now.min_quality == 0.0
    # The bad positions are not remembered as "previous": the next check extrapolates from good ones.
    assert np.array_equal(watch.previous, raw.nodes)


def test_unmoved_mesh_is_kept(raw):
    report = QualityWatch(raw.nodes, raw.tets).check(raw.nodes)
    assert report.decision is Decision.KEEP and report.now.inverted == 0
