"""The services that take part in a run, by the name a scenario gives them.

Each name maps to `module:Class` of a Participant subclass, imported only when
that service starts, so that naming one does not import the others' libraries.
Their numba kernels are cached per version of this package's source (kernel_cache.py).
"""

from .kernel_cache import select_kernel_cache

select_kernel_cache()

BUILTIN = {
    "recorder": "jettison.services.recorder.recorder:Recorder",
    "dynamics": "jettison.services.dynamics.participant:DynamicsParticipant",
    "cfd": "jettison.services.cfd.participant:CfdParticipant",
    "closed_form_point_mass": "jettison.services.pointmass.participant:ClosedFormPointMass",
    "aero_table": "jettison.services.aero_table.provider:AeroTableProvider",
    "clearance_monitor": "jettison.services.clearance_monitor.monitor:ClearanceMonitor",
    "live": "jettison.services.live.participant:LiveView",  # jettison run --live: Foxglove, as it goes
}
