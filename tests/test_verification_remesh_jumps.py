"""The remesh-jump reading: on loads linear in time with a known step at a remesh, the
jump it reports is that step exactly (the extrapolation is exact for a line)."""

import numpy as np

from jettison.verification.remesh_jumps import jumps


def test_a_known_jump_on_linear_loads_is_read_exactly():
    t = np.arange(0.0, 0.1, 1e-3)
    history = np.zeros((len(t), 7))
    history[:, 0] = t
    history[:, 2] = 1000.0 + 2.0e4 * t  # F_y, N
    history[:, 6] = -3000.0 - 1.0e4 * t  # M_z, N m
    at = 40  # the remesh's step: loads from step 41 on carry the jump
    history[at + 1:, 2] *= 1.15
    history[at + 1:, 6] *= 0.95
    got = jumps(history, [float(t[at])])
    assert got.shape == (1, 3)
    assert np.isclose(got[0, 1], 0.15, rtol=0, atol=1e-12)
    assert np.isclose(got[0, 2], -0.05, rtol=0, atol=1e-12)
