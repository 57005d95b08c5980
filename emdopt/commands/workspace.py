"""``emdopt workspace``: does a washout set fit the simulator along a task?"""

from __future__ import annotations

import math
import sys

from ._common import add_vehicle_arguments, fmt, load_model, print_json, table


def register(sub) -> None:
    p = sub.add_parser("workspace", help="workspace a washout set uses on a platform along a task",
                       description="Fly a task on the vehicle model, run the washout with its tilt-rate limit, "
                                   "and check the platform's limits (hexapod leg lengths by exact inverse "
                                   "kinematics, or axis excursions).")
    add_vehicle_arguments(p)
    p.add_argument("--washout", required=True, metavar="NAME_OR_PATH", help="washout set name or YAML file")
    p.add_argument("--platform", default="srs", metavar="NAME_OR_PATH", help="platform name or YAML file (default: srs)")
    p.add_argument("--task", default="accel-decel", metavar="NAME_OR_PATH", help="task name or YAML file (default: accel-decel)")
    p.add_argument("--margin", type=float, default=0.0, metavar="M", help="safety margin on every length limit [m]")
    p.add_argument("--plot", metavar="FILE.png", help="write a figure of leg lengths/excursions and cues")
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.set_defaults(func=run)


def simulate(model, washout, platform, task, margin_m: float = 0.0, mode=None):
    """Task history, motion history and workspace usage of one washout set."""
    from ..motion import simulate_washout
    from ..platform import workspace_usage
    from ..tasks import run_task

    history = run_task(task, model, mode=mode)
    motion = simulate_washout(washout, history)
    usage = workspace_usage(platform, motion.pose, margin_m=margin_m)
    return history, motion, usage


def record(platform, task, washout, history, motion, usage) -> dict:
    from ..platform import excursions

    return {
        "platform": platform.name, "task": task.name, "washout": washout.name,
        "feasible": usage.feasible, "max_stroke_fraction": usage.max_stroke_fraction,
        "min_margin_m": usage.min_margin_m if math.isfinite(usage.min_margin_m) else None,
        "first_violation_s": usage.first_violation_s, "first_violation": usage.first_violation,
        "excursions": excursions(motion.pose), "tilt_rate_limited": motion.tilt_rate_limited,
        "peak_jack_velocity_m_s": usage.peak_velocity, "peak_jack_acceleration_m_s2": usage.peak_acceleration,
        "task_summary": history.stray(),
    }


def workspace_record(vehicle, model, washout, platform, task, margin_m: float = 0.0) -> dict:
    """The JSON record of ``emdopt workspace`` (also used by ``report``)."""
    history, motion, usage = simulate(model, washout, platform, task, margin_m)
    return record(platform, task, washout, history, motion, usage)


def run(args) -> int:
    from .._io import save_figure
    from ..config import get_platform, get_task, get_washout
    from ..emd import eigenmodes, select_mode

    if not 0 <= args.margin < 0.5:
        from ..errors import ConfigError

        raise ConfigError(f"--margin: expected a margin in [0, 0.5) m, found {args.margin:g}")
    _, model = load_model(args)
    washout = get_washout(args.washout)
    platform = get_platform(args.platform)
    task = get_task(args.task)
    mode = select_mode(eigenmodes(model), args.mode) if task.kind == "mode-excitation" and args.mode != "fastest" else None
    history, motion, usage = simulate(model, washout, platform, task, args.margin, mode)
    rec = record(platform, task, washout, history, motion, usage)
    if args.plot:
        from ..workspace_plot import plot_workspace

        save_figure(plot_workspace(motion, usage, platform.name), args.plot)
    if args.json:
        print_json(rec)
        return 0
    ex = rec["excursions"]
    print(f"{washout.name} on {platform.name} along {task.name} ({task.duration_s:g} s at {task.step_s:g} s): "
          f"{'within limits' if usage.feasible else 'LIMIT CROSSED'}")
    rows = [["peak stroke used", f"{100 * usage.max_stroke_fraction:.1f} %"],
            ["smallest margin", f"{fmt(rec['min_margin_m'], '.3f')} m"],
            ["first limit crossed", "-" if usage.first_violation_s is None else
             f"{usage.first_violation_s:.2f} s ({usage.first_violation})"],
            ["surge x", f"{ex['x_m'][0]:.3f} .. {ex['x_m'][1]:.3f} m"],
            ["heave z (down)", f"{ex['z_m'][0]:.3f} .. {ex['z_m'][1]:.3f} m"],
            ["pitch theta", f"{ex['theta_deg'][0]:.2f} .. {ex['theta_deg'][1]:.2f} deg"],
            ["tilt-rate limit active", "yes" if motion.tilt_rate_limited else "no"]]
    if usage.peak_velocity is not None:
        rows += [["peak jack velocity", f"{usage.peak_velocity:.3f} m/s"],
                 ["peak jack acceleration", f"{usage.peak_acceleration:.3f} m/s^2"]]
    print(table(["quantity", "value"], rows))
    s = rec["task_summary"]
    print(f"task: {history.note or task.description}; ground speed {s['ground_speed_kt'][0]:.1f} .. "
          f"{s['ground_speed_kt'][1]:.1f} kt, peak |delta u| {s['max_delta_u_m_s']:.2f} m/s, "
          f"|delta theta| {s['max_delta_theta_deg']:.2f} deg from the {s['trim_kt']:g} kt trim")
    if args.plot:
        print(f"figure: {args.plot}", file=sys.stderr)
    return 0
