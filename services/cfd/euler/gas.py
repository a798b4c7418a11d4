"""Ideal gas: primitive/conservative conversions and the free-stream state.

Primitive W = (rho, u, v, w, p), conservative U = (rho, rho u, rho v, rho w, E) with
E = p / (gamma - 1) + rho |u|^2 / 2. Velocities are in the world frame, SI units.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit, prange

from ..errors import CfdInputError


@njit(cache=True, parallel=True)
def primitive_to_conservative(W, gamma, U):
    """U = (rho, rho u, rho v, rho w, p/(gamma-1) + rho |u|^2/2) per cell."""
    for c in prange(W.shape[0]):
        rho = W[c, 0]
        U[c, 0] = rho
        U[c, 1] = rho * W[c, 1]
        U[c, 2] = rho * W[c, 2]
        U[c, 3] = rho * W[c, 3]
        kinetic = 0.5 * rho * (W[c, 1] ** 2 + W[c, 2] ** 2 + W[c, 3] ** 2)
        U[c, 4] = W[c, 4] / (gamma - 1.0) + kinetic


@njit(cache=True, parallel=True)
def conservative_to_primitive(U, gamma, W):
    """W = (rho, u, v, w, p) with p = (gamma - 1)(E - |m|^2 / (2 rho)) per cell."""
    for c in prange(U.shape[0]):
        rho = U[c, 0]
        u = U[c, 1] / rho
        v = U[c, 2] / rho
        w = U[c, 3] / rho
        W[c, 0] = rho
        W[c, 1] = u
        W[c, 2] = v
        W[c, 3] = w
        W[c, 4] = (gamma - 1.0) * (U[c, 4] - 0.5 * rho * (u * u + v * v + w * w))


@dataclass(frozen=True)
class FreeStream:
    """The undisturbed flow: density kg/m³, velocity m/s (world), pressure Pa."""

    density: float
    velocity_world: np.ndarray
    pressure: float
    gamma: float
    gas_constant: float

    @property
    def sound_speed(self) -> float:
        return float(np.sqrt(self.gamma * self.pressure / self.density))

    @property
    def speed(self) -> float:
        return float(np.linalg.norm(self.velocity_world))

    @property
    def mach(self) -> float:
        return self.speed / self.sound_speed

    @property
    def dynamic_pressure(self) -> float:
        return 0.5 * self.density * self.speed**2

    def primitive(self) -> np.ndarray:
        """W_inf = (rho, u, v, w, p) as a (5,) float64 array."""
        return np.array([self.density, *self.velocity_world, self.pressure], dtype=np.float64)

    def conservative(self) -> np.ndarray:
        out = np.empty((1, 5))
        primitive_to_conservative(self.primitive()[None, :], self.gamma, out)
        return out[0]


def free_stream_from_flow(flow: dict) -> FreeStream:
    """The free stream of a scenario's [flow] table (mach, pressure, temperature, ...).

    rho = p / (R T), a = sqrt(gamma R T), velocity = mach a d / |d|.
    """
    values = {}
    for key in ("mach", "pressure", "temperature", "gamma", "gas_constant"):
        if key not in flow:
            raise CfdInputError(f"[flow] needs key {key!r}; have {sorted(flow)}")
        values[key] = float(flow[key])
    for key in ("pressure", "temperature", "gas_constant"):
        if not values[key] > 0.0:
            raise CfdInputError(f"[flow] {key} must be > 0, got {values[key]!r}")
    if not values["gamma"] > 1.0 or values["mach"] < 0.0:
        raise CfdInputError(f"[flow] needs gamma > 1 and mach >= 0, got {flow!r}")
    direction = np.asarray(flow.get("direction_world", [1.0, 0.0, 0.0]), dtype=np.float64)
    norm = np.linalg.norm(direction)
    if direction.shape != (3,) or norm == 0.0:
        raise CfdInputError(f"[flow] direction_world must be a nonzero 3-vector, got {direction}")
    rt = values["gas_constant"] * values["temperature"]
    speed = values["mach"] * np.sqrt(values["gamma"] * rt)
    return FreeStream(
        density=values["pressure"] / rt,
        velocity_world=speed * direction / norm,
        pressure=values["pressure"],
        gamma=values["gamma"],
        gas_constant=values["gas_constant"],
    )
