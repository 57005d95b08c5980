"""Helpers shared by the command modules: JSON output, number formatting, tables."""

from __future__ import annotations

import json
import math
import sys
from typing import Any, Iterable, Sequence


def _clean(obj: Any) -> Any:
    """Make an object JSON-serialisable (numpy scalars and arrays, NaN -> None)."""
    try:
        import numpy as np
    except ImportError:  # pragma: no cover
        np = None
    if isinstance(obj, dict):
        return {str(k): _clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_clean(v) for v in obj]
    if np is not None and isinstance(obj, np.ndarray):
        return _clean(obj.tolist())
    if np is not None and isinstance(obj, np.generic):
        return _clean(obj.item())
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def print_json(obj: Any) -> None:
    sys.stdout.write(json.dumps(_clean(obj), indent=2) + "\n")


def json_ready(obj: Any) -> Any:
    return _clean(obj)


def table(headers: Sequence[str], rows: Iterable[Sequence[Any]]) -> str:
    """Plain-text table with right-aligned columns."""
    rows = [["" if c is None else str(c) for c in r] for r in rows]
    widths = [len(h) for h in headers]
    for r in rows:
        widths = [max(w, len(c)) for w, c in zip(widths, r)]

    def just(cells: Sequence[str]) -> str:
        return "  ".join(c.ljust(w) if i == 0 else c.rjust(w) for i, (c, w) in enumerate(zip(cells, widths)))

    out = [just(headers), "  ".join("-" * w for w in widths)] + [just(r) for r in rows]
    return "\n".join(out)


# ----------------------------------------------------------------------------------------------
# arguments and objects shared by the vehicle commands


def add_vehicle_arguments(p, mode: bool = True) -> None:
    p.add_argument("--vehicle", default="ch47", metavar="NAME_OR_PATH",
                   help="vehicle name or YAML file (default: ch47)")
    p.add_argument("--trim", type=float, default=20.0, metavar="KT",
                   help="trim airspeed [kt] (default: 20)")
    p.add_argument("--no-scas", action="store_true", help="bare airframe, without the stability augmentation")
    if mode:
        p.add_argument("--mode", default="fastest", metavar="fastest|mpf|INDEX",
                       help="eigenmode to judge: 'fastest' (default), 'mpf' (highest participation along the "
                            "task) or an index of `emdopt modes`")


def load_model(args):
    """(vehicle, model) from --vehicle, --trim and --no-scas; a note goes to stderr."""
    from ..config import get_vehicle
    from ..vehicle import build_model

    vehicle = get_vehicle(args.vehicle)
    model = build_model(vehicle, args.trim, scas=False if args.no_scas else None)
    if model.note:
        print(f"emdopt: note: {model.note}", file=sys.stderr)
    return vehicle, model


def whole(v: float) -> float | int:
    """A number for JSON: an int when it is whole (20 kt rather than 20.0 kt)."""
    return int(v) if float(v).is_integer() else float(v)


def mode_dict(mode) -> dict:
    return {
        "index": mode.index,
        "eigenvalue": [mode.eigenvalue.real, mode.eigenvalue.imag],
        "omega_n": mode.omega_n,
        "zeta": mode.zeta,
        "time_constant_s": mode.time_constant,
        "dominant": list(mode.dominant),
    }


def fmt(v: Any, spec: str = ".4g") -> str:
    if v is None:
        return "-"
    if isinstance(v, float) and not math.isfinite(v):
        return "inf" if v > 0 else "-inf"
    return format(v, spec)


def eigenvalue_text(lam: complex) -> str:
    if abs(lam.imag) < 1e-12:
        return f"{lam.real:.4f}"
    return f"{lam.real:.4f} {'+' if lam.imag >= 0 else '-'} {abs(lam.imag):.4f}j"


def resolve_mode(args, model):
    """The eigenmode selected by ``args.mode``.

    ``"mpf"``: the mode with the highest mode participation factor over the task ``args.task``
    (when the command has that option and it is given; else ``accel-decel``), of a conjugate pair
    the one with positive imaginary part. Anything else: :func:`emdopt.emd.select_mode`
    (``"fastest"`` or an index).
    """
    from ..emd import eigenmodes, select_mode

    modes = eigenmodes(model)
    spec = getattr(args, "mode", "fastest")
    if not (isinstance(spec, str) and spec.strip().lower() == "mpf"):
        return select_mode(modes, spec)
    from ..errors import ConfigError

    try:
        from ..config import get_task
        from ..tasks import run_task
    except ImportError as exc:
        if exc.name not in ("emdopt.tasks", "emdopt.config"):
            raise
        raise ConfigError("mode 'mpf' needs the task simulator (emdopt.tasks), which this build does not have; "
                          "use --mode fastest or an index") from None
    from ..participation import mode_participation

    task = get_task(getattr(args, "task", None) or "accel-decel")
    return mode_participation(model, run_task(task, model), modes).dominant()
