"""The summary a run prints at its end."""

from __future__ import annotations

from pathlib import Path


def column(value: float | None, width: int, decimals: int) -> str:
    """A right-aligned cell that always leaves a space before it: fixed point while that
    fits in width - 1 characters (so up to 1e4 with 5 decimals), else scientific."""
    if value is None:  # a figure that was not finite (summary.json holds null)
        return f"{'-':>{width}}"
    text = f"{value:.{decimals}f}"
    if len(text) > width - 1:
        text = f"{value:.{max(width - 8, 1)}e}"
    return f"{text:>{width}}"


def print_summary(summary: dict, run_dir: Path) -> None:
    print(f"\n{summary['scenario']}: {summary['status']}"
          + (f" ({summary['error']})" if summary["error"] else ""))
    if summary["t_end"] is not None:
        print(f"  t_end {summary['t_end']:.4f} s, {summary['steps']} steps, "
              f"{summary['wall_time_s']:.1f} s wall")
    for event in summary["events"]:
        print(f"  {event['t']:10.6f} s  {event['kind']:<16} {event['name']}")
    if summary["bodies"]:
        print(f"  {'body':<16}{'ΔX m':>12}{'ΔY m':>12}{'ΔZ m':>12}{'ΔVx m/s':>12}"
              f"{'ΔVy m/s':>12}{'r rad/s':>12}{'yaw °':>10}")
    for name, b in summary["bodies"].items():
        x, y, z = b["position"]
        vx, vy, _ = b["velocity"]
        cells = [column(v, 12, 5) for v in (x, y, z, vx, vy, b["angular_velocity"][2])]
        print(f"  {name:<16}{''.join(cells)}{column(b['yaw_deg'], 10, 4)}")
    for pair, c in summary.get("min_clearance", {}).items():
        print(f"  min clearance {pair}: {c['value']:.4f} m at t = {c['t']:.4f} s")
    print(f"  run directory: {run_dir}")
