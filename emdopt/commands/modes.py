"""``emdopt modes``: eigenvalues, natural frequencies, damping and dominant states of a vehicle."""

from __future__ import annotations

from ._common import add_vehicle_arguments, eigenvalue_text, fmt, load_model, mode_dict, print_json, whole, table


def register(sub) -> None:
    p = sub.add_parser("modes", help="eigenmodes of the vehicle (mode table)",
                       description="Eigenvalues of the vehicle (with its SCAS where it has one) with natural "
                                   "frequency, damping, time constant and dominant states.")
    add_vehicle_arguments(p, mode=False)
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.set_defaults(func=run)


def run(args) -> int:
    from ..emd import eigenmodes

    vehicle, model = load_model(args)
    modes = eigenmodes(model)
    if args.json:
        doc = {"vehicle": vehicle.name, "trim_kt": whole(model.trim_kt), "scas": model.scas,
               "modes": [mode_dict(m) for m in modes]}
        if model.note:
            doc["note"] = model.note
        print_json(doc)
        return 0
    scas = "with SCAS" if model.scas else "bare airframe"
    print(f"{vehicle.name} at {model.trim_kt:g} kt, {scas}: {len(modes)} modes (fastest first)")
    rows = [[m.index, eigenvalue_text(m.eigenvalue), fmt(m.omega_n, ".4f"),
             fmt(m.zeta, ".3f") if m.oscillatory else "-", fmt(m.time_constant, ".3f"),
             ", ".join(m.dominant)] for m in modes]
    print(table(["#", "eigenvalue [rad/s]", "omega_n [rad/s]", "zeta [-]", "tau [s]", "dominant states"], rows))
    unstable = [m for m in modes if m.eigenvalue.real > 0]
    if unstable:
        print(f"unstable: mode {', '.join(str(m.index) for m in unstable)} (positive real part)")
    return 0
