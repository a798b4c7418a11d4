"""The steady (pseudo-time) schemes by name: `[cfd] scheme = "block"` means time/block.py.

  lusgs     matrix-free LU-SGS, scalar diagonal (time/lusgs.py, time/implicit.py)
  explicit  SSP-RK3 with local time steps (time/explicit.py), for comparison
  block     first-order flux Jacobian in 5x5 blocks, symmetric block Gauss–Seidel,
            CFL ramped to block_cfl and halved per cell where updates reverse (time/block.py)
time/steady.py maps each name to its update. Imports nothing, so that the scenario
loader may offer the names.
"""

STEADY_SCHEMES = ("lusgs", "explicit", "block")
