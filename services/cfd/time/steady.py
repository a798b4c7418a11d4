"""Steady solves: local time stepping, implicit LU-SGS (default), block implicit or SSP-RK3.

Each iteration: R = R(U); local dt_i = CFL V_i / S_i with S_i = sum_f lambda_f A_f;
scheme = "lusgs": LU-SGS with D_i = S_i (1/CFL + omega/2) gives dU; U += a dU, with
a <= 1 per cell so that rho and p change by at most `max_change` (relative) and stay
positive. CFL ramps geometrically from cfl_start to cfl. Convergence is measured on
the RMS of the density residual R_rho / V (kg/(m³ s)); `residual_drop` is log10 of
its first over its current value.
Once the drop passes `freeze_limiter_drop`, or the residual has stalled (less than
0.1 order gained in `freeze_limiter_stall` iterations), the limiter values are frozen,
so that limiter chatter does not stall convergence at shocks. The first
`first_order_iterations` run at first order (a robust start for strong transients).

scheme = "block" (time/block.py) solves (S_i/(CFL c_i) I + dR1/dU) dU = -R with the
first-order flux Jacobian and a per-cell CFL factor c_i (halved where the update
oscillates). Its CFL grows by block_cfl_growth per iteration to block_cfl. It starts
at first order (whose Jacobian it has exactly: nearly Newton) until the residual has
dropped block_first_order_drop orders, then runs second order with the limiter live
for block_freeze_after iterations and frozen after that: with the live limiter the
block scheme stalls near 2 orders on the standard case (limiter chatter in the
core-booster gap), as LU-SGS would at its CFL without freezing at 3 orders.

Besides the residual drop and the cap, a solve given a LoadsMonitor (time/settled.py)
stops once the free bodies' loads have settled (`loads_tolerance` over `loads_window`
iterations), at second order and past `loads_min_drop` orders: a flow whose residual
stalls (the medium mesh's unsteady base wake) ends when what the dynamics uses is done.
SteadyResult.stopped_on says which ended it: "residual", "loads", "cap" or "diverged".
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..euler.residual import SpatialOperator
from ..settings import SteadySettings
from .block import BlockImplicitUpdate
from .explicit import ssp_rk3_step
from .implicit import ImplicitUpdate


@dataclass
class SteadyResult:
    iterations: int
    residual_drop: float
    history: list[float] = field(default_factory=list)
    stopped_on: str = "cap"
    loads_change: float | None = None  # the loads' relative change over the last window


def steady_record(result: SteadyResult) -> dict:
    """What a run records of its steady solve (the steady event, the cache, cfd steady)."""
    change = None if result.loads_change is None else float(f"{result.loads_change:.3g}")
    return {"iterations": result.iterations, "residual_drop": round(result.residual_drop, 3),
            "stopped_on": result.stopped_on, "loads_change": change}


def density_residual_norm(R: np.ndarray, volume: np.ndarray) -> float:
    """RMS over cells of R_rho / V, kg/(m³ s)."""
    return float(np.sqrt(np.mean((R[:, 0] / volume) ** 2)))


class SteadySolver:
    """Drives a SpatialOperator to a steady state. The solve's own modes (the order of
    the start-up iterations, the frozen limiter) live here and go with each residual
    call; the operator keeps none of them."""

    def __init__(self, op: SpatialOperator, settings: SteadySettings | None = None):
        settings = settings or SteadySettings()  # None: the declared defaults
        self.op = op
        self.settings = settings
        if settings.scheme == "block":
            self.block = BlockImplicitUpdate(op, settings.block_sweeps, settings.max_change,
                                             settings.sweep_blocks)
        else:
            self.update = ImplicitUpdate(op, settings.lusgs_omega, settings.max_change, settings.sweep_blocks)
        self.R = np.zeros((op.mesh.n_cells, 5))
        self.clipped = False
        self.limiter_frozen = False
        self.may_freeze = True
        self.norm_at_freeze = np.inf
        # block: first order until block_first_order_drop, then the iteration it ended
        self.first_order_phase = settings.scheme == "block" and settings.block_first_order_drop > 0.0
        self.second_order_from: int | None = None if self.first_order_phase else 0

    def _mode(self, iteration: int) -> dict:
        """How R(U) reconstructs at this iteration: first order during the start-up."""
        start_up = iteration < self.settings.first_order_iterations or self.first_order_phase
        return {"order": 1 if start_up else None, "freeze_limiter": self.limiter_frozen}

    def _residual(self, U: np.ndarray, iteration: int) -> None:
        self.op.residual(U, self.R, **self._mode(iteration))

    def iterate(self, U: np.ndarray, cfl: float, iteration: int = 0) -> float:
        """One pseudo-time iteration in place; returns the residual norm before the update."""
        op, s = self.op, self.settings
        if s.scheme == "explicit":
            mode = self._mode(iteration)
            ssp_rk3_step(lambda U_, R_: op.residual(U_, R_, **mode), U, min(cfl, 1.0) / op.spectral, self.R)
            self._residual(U, iteration)
            return density_residual_norm(self.R, op.mesh.cell_volume)
        self._residual(U, iteration)
        norm = density_residual_norm(self.R, op.mesh.cell_volume)
        if s.scheme == "block":
            self.clipped = self.block(U, self.R, op.spectral / cfl)
        else:
            self.clipped = self.update(U, self.R, op.spectral * (1.0 / cfl + 0.5 * s.lusgs_omega))
        return norm

    def _next_cfl(self, cfl: float) -> float:
        """The next iteration's CFL: grown geometrically to its cap, halved (down to
        cfl_start) where the update had to be clipped to stay physical."""
        s = self.settings
        growth, cap = (s.block_cfl_growth, s.block_cfl) if s.scheme == "block" else (s.cfl_growth, s.cfl)
        return max(s.cfl_start, 0.5 * cfl) if self.clipped else min(cfl * growth, cap)

    def solve(self, U: np.ndarray, progress=None, watch=None, loads=None) -> SteadyResult:
        """Iterate U in place to the drop, settled loads or the cap. progress(line): a
        residual line every report_every iterations (a log); watch(iteration, drop,
        loads_change): every iteration, for a caller that reports the solve as it goes
        (interface/progress.py; loads_change None while the loads stop has none measured);
        neither changes the solve. loads: a LoadsMonitor (time/settled.py) or None."""
        s = self.settings
        result = SteadyResult(0, 0.0)
        cfl = s.cfl_start
        if s.scheme == "explicit":
            self._residual(U, 0)
        norm0 = None
        for it in range(s.iterations + 1):
            norm = self.iterate(U, cfl, it) if it < s.iterations else self._norm(U, it)
            norm0 = norm0 or max(norm, 1e-300)
            drop = float(np.log10(norm0 / max(norm, 1e-300)))
            result.history.append(norm)
            result.iterations, result.residual_drop = it, drop
            if progress is not None and (it % s.report_every == 0 or drop >= s.residual_drop):
                progress(f"iter {it:5d}  cfl {cfl:9.2f}  res_rho {norm:.4e}  drop {drop:5.2f}")
            stop = self._stop(result, drop, norm, loads)
            if watch is not None:
                watch(it, drop, None if loads is None or np.isinf(loads.change) else loads.change)
            if stop:
                break
            if not self.first_order_phase:  # no limiter to freeze before second order
                self._update_limiter_freeze(result, s, norm)
            if s.scheme == "block":
                self._steer_block(it, drop, norm)
            cfl = self._next_cfl(cfl)
        return result

    def _stop(self, result: SteadyResult, drop: float, norm: float, loads) -> bool:
        """Whether the solve ends here, and why (result.stopped_on). A drop or settled loads
        in the block scheme's first-order start-up do not end it: the answer must be the
        configured order's."""
        if not np.isfinite(norm):
            result.stopped_on = "diverged"
            return True
        if self.first_order_phase:
            return False
        if drop >= self.settings.residual_drop:
            result.stopped_on = "residual"
            return True
        if loads is None:
            return False
        if drop < self.settings.loads_min_drop:
            loads.reset()  # a window starts once the solve may stop on it
            return False
        settled = loads.settled(result.iterations)
        result.loads_change = None if np.isinf(loads.change) else loads.change
        if settled:
            result.stopped_on = "loads"
        return settled

    def _steer_block(self, it: int, drop: float, norm: float) -> None:
        """block: end the first-order start-up at its drop; freeze the limiter
        block_freeze_after second-order iterations later."""
        s = self.settings
        if self.first_order_phase and drop >= s.block_first_order_drop:
            self.first_order_phase, self.second_order_from = False, it + 1
        elif (self.second_order_from is not None and s.block_freeze_after and self.may_freeze
              and not self.limiter_frozen and it + 1 - self.second_order_from >= s.block_freeze_after):
            self.limiter_frozen, self.norm_at_freeze = True, norm

    def _update_limiter_freeze(self, result: SteadyResult, s: SteadySettings, norm: float) -> None:
        """Freeze the limiter once it is done (below); thaw it for good if the residual
        then grows tenfold over its value at freezing (the frozen limiter let an
        oscillation grow)."""
        if self.limiter_frozen and norm > 10.0 * self.norm_at_freeze:
            self.limiter_frozen, self.may_freeze = False, False
        elif not self.limiter_frozen and self.may_freeze and self._limiter_done(result, s):
            self.limiter_frozen, self.norm_at_freeze = True, norm

    @staticmethod
    def _limiter_done(result: SteadyResult, s: SteadySettings) -> bool:
        """Freeze at `freeze_limiter_drop`, or past `freeze_limiter_stall_drop` when the
        last `freeze_limiter_stall` iterations gained less than 0.1 order (chatter)."""
        if result.residual_drop >= s.freeze_limiter_drop:
            return True
        n = s.freeze_limiter_stall
        h = result.history
        if n == 0 or len(h) <= n or result.residual_drop < s.freeze_limiter_stall_drop:
            return False
        return bool(np.log10(h[-n - 1] / max(h[-1], 1e-300)) < 0.1)

    def _norm(self, U: np.ndarray, iteration: int) -> float:
        self._residual(U, iteration)
        return density_residual_norm(self.R, self.op.mesh.cell_volume)
