"""`jettison export-foxglove RUN.mcap OUT.mcap`: the run as a 3D scene for Foxglove."""

from __future__ import annotations

import sys


def cmd_export(args) -> int:
    try:
        import foxglove  # noqa: F401  (the optional extra `foxglove`)
    except ImportError:
        print("jettison export-foxglove needs the foxglove SDK: pip install 'jettison[foxglove]'",
              file=sys.stderr)
        return 2
    from .export import ExportOptions, export

    options = ExportOptions(scene_period_s=args.scene_period, arrow_max_m=args.arrow_max,
                            show_progress=not args.quiet)
    counts = export(args.mcap, args.out, options)
    print(f"wrote {args.out}: " + ", ".join(f"{t} {n}" for t, n in counts.items()))
    return 0


def add_cli(subparsers) -> None:
    p = subparsers.add_parser("export-foxglove", help="write the run for Foxglove (its SDK's schemas: "
                                                      "transforms, bodies, loads, Cp surfaces, events)")
    p.add_argument("mcap", help="the run's MCAP file")
    p.add_argument("out", help="the MCAP file to write for Foxglove")
    p.add_argument("--scene-period", type=float, default=0.1,
                   help="s of simulated time between repeats of the body meshes (default 0.1)")
    p.add_argument("--arrow-max", type=float, default=5.0,
                   help="m, drawn length of the run's largest force and moment (default 5)")
    p.add_argument("--quiet", action="store_true", help="no progress line")
    p.set_defaults(func=cmd_export)

