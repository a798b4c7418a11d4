"""How long the run has left, from the stepping rate (pure logic, tested on a recorded trace).

The initial stage (step -1: the t = 0 outputs, e.g. a CFD's steady flow) can take minutes
and is nothing like a coupling step, so the rate is that of the steps since step 0:
  eta = (wall time since step 0 began) / (steps done) * (steps left).
On a recorded coupled run (draft mesh, 700 steps, 12 remeshes, tests/data/) the predicted
end stays within 20 % of the true one from 10 % of the steps on; a rate over a recent
window does worse (a remesh is a spike in it).
"""

from __future__ import annotations


def stepping_eta_s(stepping_s: float, steps_done: int, steps_total: int) -> float:
    """Seconds left, or -1 while no step is done (no rate yet)."""
    if steps_done <= 0:
        return -1.0
    return stepping_s / steps_done * (steps_total - steps_done)
