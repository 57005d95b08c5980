"""``emdopt evaluate``: Eigenmode Distortion of one or more washout sets."""

from __future__ import annotations

from ._common import (add_vehicle_arguments, eigenvalue_text, fmt, load_model, mode_dict, print_json,
                      resolve_mode, table, whole)

DEFAULT_SETS = ("emd-ch47", "emd-ah64", "desdemona")


def register(sub) -> None:
    p = sub.add_parser("evaluate", help="Eigenmode Distortion of washout sets",
                       description="Gain and phase distortion of the chosen vehicle eigenmode's q, fx and fz "
                                   "components by the washout: H(lambda) applied to the vehicle's perceived "
                                   "signals. Several --washout values are shown side by side.")
    add_vehicle_arguments(p)
    p.add_argument("--washout", action="append", metavar="NAME_OR_PATH",
                   help=f"washout set name or YAML file, repeatable (default: {', '.join(DEFAULT_SETS)})")
    p.add_argument("--task", metavar="NAME_OR_PATH",
                   help="task whose mode participation picks the mode with --mode mpf (default: accel-decel)")
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.set_defaults(func=run)


def evaluation(vehicle, model, mode, washout) -> dict:
    """The JSON record of one washout set (also used by ``tune`` and ``report``)."""
    from ..emd import distortion

    d = distortion(washout, mode)
    return {"vehicle": vehicle.name, "trim_kt": whole(model.trim_kt), "scas": model.scas, "washout": washout.name,
            "mode": mode_dict(mode), "distortion": d.as_dict()}


def run(args) -> int:
    from ..config import get_washout

    vehicle, model = load_model(args)
    mode = resolve_mode(args, model)
    washouts = [get_washout(w) for w in (args.washout or DEFAULT_SETS)]
    results = [evaluation(vehicle, model, mode, w) for w in washouts]
    if args.json:
        print_json(results[0] if len(results) == 1 else results)
        return 0
    scas = "with SCAS" if model.scas else "bare airframe"
    print(f"{vehicle.name} at {model.trim_kt:g} kt, {scas}; mode {mode.index}: lambda = "
          f"{eigenvalue_text(mode.eigenvalue)} rad/s, omega_n = {mode.omega_n:.3f} rad/s, "
          f"zeta = {mode.zeta:.3f} ({mode.describe()})")
    print("Eigenmode Distortion y_s/y_v per channel (gain 1 and phase 0 deg = undistorted)")
    rows = []
    for c, label in (("q", "q   gain [-]"), ("q", "q   phase [deg]"), ("fx", "fx  gain [-]"),
                     ("fx", "fx  phase [deg]"), ("fz", "fz  gain [-]"), ("fz", "fz  phase [deg]")):
        key = "gain" if "gain" in label else "phase_deg"
        spec = ".3f" if key == "gain" else ".1f"
        rows.append([label] + [fmt(r["distortion"][c][key], spec) for r in results])
    print(table(["channel"] + [w.name for w in washouts], rows))
    return 0
