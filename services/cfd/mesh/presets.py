"""The mesh presets by name: `[cfd] preset = "coarse"` means PRESETS["coarse"] (light: no gmsh)."""

# Size parameters (m) of each preset, see sizing.py for the formula:
#   h_wall      edge length on the body surfaces
#   h_gap       edge length in narrow channels between bodies (the 0.05 m gap)
#   gap_factor  edge length / local channel width, above h_gap
#   growth      increase of edge length per metre of distance from the nearest body
#   h_far       largest edge length (far field)
#
# Measured on the standard case, half domain, 2-core CPU (benchmarks/mesh.py; wall time
# on a quiet machine, CPU time in brackets): draft 32k tets in 1.3 s, coarse 131k in
# 4.4 s (4.3), medium 302k in 9.5 s (11.9), fine 725k in 28 s (34). Min mean-ratio
# quality 0.20 / 0.25 / 0.30; median edge in the 0.05 m gap 42 / 31 / 26 mm.
# `draft` is for tests and quick looks only: about one cell across the 0.05 m gap.
PRESETS = {
    "draft": {"h_wall": 0.25, "h_gap": 0.06, "gap_factor": 0.6, "growth": 0.35, "h_far": 4.0},
    "coarse": {"h_wall": 0.12, "h_gap": 0.04, "gap_factor": 0.5, "growth": 0.2, "h_far": 2.5},
    "medium": {"h_wall": 0.085, "h_gap": 0.028, "gap_factor": 0.45, "growth": 0.15,
               "h_far": 2.0},
    "fine": {"h_wall": 0.06, "h_gap": 0.02, "gap_factor": 0.4, "growth": 0.11, "h_far": 1.6},
}
