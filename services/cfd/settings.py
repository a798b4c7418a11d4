"""The [cfd] table: every key the CFD reads, declared once (type, unit, default, names, doc).

The table is six groups side by side; each group is the frozen settings object of
the code that uses it, and the scenario loader validates [cfd] against their fields:
  MeshSettings      mesh/: preset, symmetry planes, the far-field box, the y mirror
  OperatorSettings  euler/residual.py: flux, limiter, order, gradients (the discrete R(U))
  SteadySettings    time/steady.py: the pseudo-time solve of the t0 flow
  DualTimeSettings  time/dual.py: the sub-iterations of each physical step
  CoupledSettings   coupled/ and participant.py: how the flow follows the bodies
  LoadsSettings     euler/base_pressure.py: how the wall pressure becomes the loads
`CfdSettings.from_scenario(scenario)` gives all six from a loaded scenario.
Allowed names come from the registries of the variants (flux/, limiters/, ...).
Light: imports no numerics, so that the scenario loader may import it.

Why config/standard.toml says scheme = "block" (the code's default stays "lusgs"): on
the standard case it reaches 6 orders in 136 iterations on draft (LU-SGS: 1319) and 189
on coarse (LU-SGS: 5.9 orders at 2500), 5-7 times faster in wall time, with axial
forces within 0.05 % of LU-SGS's (benchmarks/steady.py; docs/numerics.md). As the
default for every scenario it fails tests/test_aero_table_cfd.py's midpoint check
(booster Mz 732 N m off against 598 allowed), and so does LU-SGS converged to 6 orders
(730 against 592): that check holds for the 100 unconverged LU-SGS iterations it runs,
so the code default waits until it is revisited. block_cfl = 100: 300
was 15-20 % faster on both meshes, but 1000 diverged on coarse (a slowly growing
base-wake mode with the limiter frozen), so 100 keeps a margin for finer meshes.

Why 5 dual-time sub-iterations with the gradients of the step's start: on the standard
case (draft mesh, steps 0-300 against 40 sub-iterations) the booster side force errs
by 2.2 % on average (10 sub-iterations with fresh gradients: 0.5 %, 3: 4.1 %), at 40 %
of the cost of 10; over the whole 1.1 s (draft, 4 sub-iterations) the end figures moved
by 0.2-1.3 % against 10 sub-iterations, while the draft and coarse meshes differ by
23 % in the booster's lateral velocity gain. A larger pseudo-time CFL leaves the fixed
point alone and converges a little faster (the physical-time term keeps the diagonal
dominant).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from jettison.settings import from_table, section_keys, setting
from jettison.settings.keys import at_least, non_negative, positive

from .flux import FLUXES
from .gradients import STENCILS
from .limiters import LIMITERS
from .mesh.presets import PRESETS
from .mesh.raw import SYMMETRY_AXES
from .time.predictors import PREDICTORS
from .time.schemes import STEADY_SCHEMES

# The ways the flow follows the bodies in one coupling step (coupled/flow.py, advance).
COUPLINGS = ("dual_time", "quasi_steady")
# The pressure of the bases in the loads (euler/base_pressure.py).
BASE_PRESSURE_MODELS = ("computed", "correlation")


def _distinct_planes(planes) -> str | None:
    """each of y, z, at most once"""
    unknown = [p for p in planes if p not in SYMMETRY_AXES]
    if unknown:
        return f"{unknown[0]!r} is not one of {', '.join(sorted(SYMMETRY_AXES))}"
    return "names a plane twice" if len(set(planes)) != len(planes) else None


@dataclass(frozen=True)
class MeshSettings:
    preset: str = setting("coarse", choices=tuple(PRESETS), doc="mesh sizes (mesh/presets.py)")
    symmetry: tuple[str, ...] = setting(
        (), _distinct_planes, doc="symmetry planes of a reduced domain, e.g. [\"z\"]; the whole scenario "
                                  "must be its own mirror image about each (jettison/scenario/mirror.py)")
    farfield_upstream: float | None = setting(
        None, positive, unit="m", doc="far field ahead of the foremost nose (none: from L and M)")
    farfield_downstream: float | None = setting(
        None, positive, unit="m", doc="far field behind the rearmost base (none: from L and M)")
    farfield_lateral: float | None = setting(
        None, positive, unit="m", doc="half-width of the box (none: the Mach cone's, with margin)")
    mirror_y: bool = setting(
        True, doc="bodies symmetric about y = 0: mesh the half y >= 0 and mirror it, so that "
                  "mirror-image bodies see mirror-image meshes (mesh/mirror.py)")

    @classmethod
    def from_scenario(cls, scenario: dict) -> MeshSettings:
        """From the [cfd] table of a loaded scenario (the mesh's part of it)."""
        return from_table(cls, scenario["cfd"])


@dataclass(frozen=True)
class OperatorSettings:
    flux: str = setting("hllc", choices=tuple(FLUXES), doc="upwind flux (flux/<name>.py)")
    limiter: str = setting("venkatakrishnan", choices=tuple(LIMITERS),
                           doc="slope limiter (limiters/<name>.py)")
    order: int = setting(2, choices=(1, 2), doc="spatial order: 1 (cell values) or 2 (limited linear)")
    venkat_k: float = setting(0.05, non_negative, doc="Venkatakrishnan K: eps² = (K h / L_ref)³ scale²")
    limiter_length: float = setting(1.0, positive, unit="m", doc="L_ref of Venkatakrishnan's eps")
    gradient_stencil: str = setting("vertex", choices=STENCILS,
                                    doc="least-squares neighbours (face: for comparison only)")


@dataclass(frozen=True)
class SteadySettings:
    scheme: str = setting("lusgs", choices=STEADY_SCHEMES,
                          doc="pseudo-time scheme: LU-SGS, block implicit or SSP-RK3 (time/schemes.py)")
    cfl: float = setting(20.0, positive, doc="lusgs, explicit: pseudo-time CFL after the ramp")
    cfl_start: float = setting(2.0, positive, doc="first pseudo-time CFL")
    cfl_growth: float = setting(1.1, at_least(1.0), doc="lusgs, explicit: CFL factor per iteration")
    iterations: int = setting(1000, non_negative, doc="steady iterations at most")
    residual_drop: float = setting(6.0, non_negative, unit="orders", doc="density residual drop to stop at")
    lusgs_omega: float = setting(1.0, at_least(1.0), doc="LU-SGS spectral radius factor ω")
    max_change: float = setting(0.5, positive, doc="largest relative change of ρ and p per update")
    freeze_limiter_drop: float = setting(3.0, non_negative, unit="orders",
                                         doc="drop after which the limiter is frozen")
    freeze_limiter_stall: int = setting(
        0, non_negative, doc="also freeze after N iterations gaining < 0.1 order (0: never)")
    freeze_limiter_stall_drop: float = setting(1.5, non_negative, unit="orders",
                                               doc="... but only past this drop")
    first_order_iterations: int = setting(0, non_negative, doc="start-up iterations at first order")
    report_every: int = setting(10, at_least(1), doc="a residual line every N iterations")
    block_cfl: float = setting(100.0, positive, doc="block: pseudo-time CFL after the ramp")
    block_cfl_growth: float = setting(1.1, at_least(1.0), doc="block: CFL factor per iteration")
    block_sweeps: int = setting(2, at_least(1), doc="block: symmetric Gauss–Seidel passes per iteration")
    block_first_order_drop: float = setting(
        2.0, non_negative, unit="orders", doc="block: first order until the residual dropped this much")
    block_freeze_after: int = setting(
        25, non_negative, doc="block: freeze the limiter after N second-order iterations (0: never)")
    sweep_blocks: int = setting(
        1, at_least(1), doc="blocks of cells the implicit sweeps share among threads "
                            "(time/sweep_blocks.py; 1: sequential sweeps)")
    loads_tolerance: float = setting(
        1.0e-3, non_negative, doc="also stop once the free bodies' loads changed by at most this "
                                  "(relative) over loads_window (time/settled.py; 0: residual only)")
    loads_window: int = setting(50, at_least(1), doc="iterations the loads must have settled over")
    loads_every: int = setting(5, at_least(1), doc="iterations between samples of the loads")
    loads_min_drop: float = setting(2.0, non_negative, unit="orders",
                                    doc="no loads stop before the residual dropped this much")


@dataclass(frozen=True)
class DualTimeSettings:
    dual_cfl: float = setting(1000.0, positive, doc="pseudo-time CFL of the sub-iterations")
    dual_subiterations: int = setting(5, at_least(1), doc="sub-iterations per physical step at most")
    dual_drop: float = setting(2.0, non_negative, unit="orders",
                               doc="residual drop that ends a step's sub-iterations")
    dual_gradient_every: int = setting(
        5, at_least(1), doc="sub-iterations per recomputation of gradients and limiter")
    dual_predictor: str = setting("previous", choices=tuple(PREDICTORS),
                                  doc="start of the sub-iterations (time/predictors.py)")
    dual_scheme: str = setting("lusgs", choices=("lusgs", "block"),
                               doc="sub-iteration update: LU-SGS or block implicit (time/block.py)")
    dual_loads_tolerance: float = setting(
        0.0, non_negative, doc="also end a step's sub-iterations once the free bodies' loads moved "
                               "by at most this (relative, time/settled.py) in one sub-iteration (0: off)")
    dual_min_subiterations: int = setting(2, at_least(1),
                                          doc="updates of a step before that stop may end it")


@dataclass(frozen=True)
class CoupledSettings:
    coupling: str = setting("dual_time", choices=COUPLINGS,
                            doc="flow per coupling step: ALE dual time or quasi-steady iterations")
    quasi_steady_iterations: int = setting(5, at_least(1), doc="iterations per step (quasi_steady)")
    field_every: int = setting(50, non_negative, doc="field/cfd/* every N steps (0: t0 only)")
    volume_every: int = setting(
        0, non_negative, doc="volume snapshots every N steps and at t0 (cfd_volume.pvd in the run "
                             "directory, coupled/volume.py; 0: none)")
    steady_cache: bool = setting(True, doc="reuse a converged t0 flow (steady_case/cache.py)")


@dataclass(frozen=True)
class LoadsSettings:
    base_pressure: str = setting(
        "computed", choices=BASE_PRESSURE_MODELS,
        doc="pressure of the bodies' flat bases in the loads: the flow's, or Cp_b(M) of "
            "Fleeman's correlation (euler/base_pressure.py; docs/numerics.md, which to use when)")


GROUPS = (MeshSettings, OperatorSettings, SteadySettings, DualTimeSettings, CoupledSettings,
          LoadsSettings)
KEYS = section_keys(*GROUPS)  # the [cfd] table's declarations, for jettison/scenario/schema.py


@dataclass(frozen=True)
class CfdSettings:
    mesh: MeshSettings
    operator: OperatorSettings
    steady: SteadySettings
    dual: DualTimeSettings
    coupled: CoupledSettings
    loads: LoadsSettings

    @classmethod
    def from_table(cls, cfd: dict) -> CfdSettings:
        """From the [cfd] table of a loaded scenario (validated, defaults filled in)."""
        return cls(*(from_table(group, cfd) for group in GROUPS))

    @classmethod
    def from_scenario(cls, scenario: dict) -> CfdSettings:
        return cls.from_table(scenario["cfd"])

    def replace(self, **keys) -> CfdSettings:
        """A copy with some [cfd] keys changed (by their scenario names), for code that
        varies a setting it built itself; a name no group declares is a TypeError."""
        groups = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        for name, group in groups.items():
            mine = {k: keys.pop(k) for k in list(keys) if hasattr(group, k)}
            groups[name] = dataclasses.replace(group, **mine)
        if keys:
            raise TypeError(f"no [cfd] key {sorted(keys)}")
        return CfdSettings(**groups)
