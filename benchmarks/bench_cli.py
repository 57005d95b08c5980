"""End-to-end time of ``emdopt tune --vehicle ch47`` (a fresh process each run, median of several)
and the import time of ``emdopt.cli`` and of the parser with every command registered, each in a
fresh process (``python -X importtime`` for the module import).

    python benchmarks/bench_cli.py [--runs N] [--json]

The tune's own ``timing`` (IPOPT solve, NLP build) is read from its JSON, so the rest of the wall
time -- interpreter start, imports, model, tasks, verification, output -- shows beside it; and the
import time of the heavy modules one tune process loads (``-X importtime``: scipy.signal, which
imports scipy.stats, costs about half a second and is not needed by the tuner's numerics).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time

TUNE = ["-m", "emdopt", "tune", "--vehicle", "ch47", "--quiet", "--json"]


def _env() -> dict:
    return dict(os.environ, MPLBACKEND="Agg")


def tune_once() -> tuple[float, dict]:
    """Wall time [s] of one ``emdopt tune`` process and its JSON ``timing`` [s]."""
    t0 = time.perf_counter()
    out = subprocess.run([sys.executable, *TUNE], capture_output=True, text=True, env=_env())
    wall = time.perf_counter() - t0
    if out.returncode not in (0, 4):
        raise SystemExit(f"emdopt tune exited {out.returncode}: {out.stderr.strip()[-300:]}")
    return wall, json.loads(out.stdout)["timing"]


def top_level_import_us(statement: str) -> int:
    """Cumulative import time [us] of the statement's own top-level imports (``-X importtime``)."""
    out = subprocess.run([sys.executable, "-X", "importtime", "-c", statement], capture_output=True, text=True,
                         env=_env())
    total = 0
    lines = [line for line in out.stderr.splitlines() if line.startswith("import time:") and "cumulative" not in line]
    start = max((i + 1 for i, line in enumerate(lines) if line.split("|")[2].strip() == "site"), default=0)
    for line in lines[start:]:  # after the interpreter's own start-up (site)
        _, cumulative, name = line.split("|")
        if not name[1:].startswith(" "):  # a top-level import (not nested under another)
            total += int(cumulative)
    return total


HEAVY = ("scipy.signal", "scipy.stats", "scipy.linalg", "casadi", "numpy", "matplotlib", "control")


def tune_imports_us() -> dict[str, int]:
    """Import time [us] of each package of :data:`HEAVY` one tune process loads: the largest
    cumulative entry of the package or its submodules (scipy's lazy loading lists scipy.signal
    under its submodules)."""
    out = subprocess.run([sys.executable, "-X", "importtime", *TUNE], capture_output=True, text=True, env=_env())
    found = {}
    for line in out.stderr.splitlines():
        if line.startswith("import time:") and "cumulative" not in line:
            _, cumulative, name = line.split("|")
            name = name.strip()
            for pkg in HEAVY:
                if name == pkg or name.startswith(pkg + "."):
                    found[pkg] = max(found.get(pkg, 0), int(cumulative))
    return found


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=5, help="tune processes (default 5)")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    cli_us = top_level_import_us("import emdopt.cli")
    parser_us = top_level_import_us("import emdopt.cli; emdopt.cli.build_parser()")
    lib_us = top_level_import_us("import emdopt")
    runs = [tune_once() for _ in range(args.runs)]
    heavy = tune_imports_us()
    walls = [w for w, _ in runs]
    solve = [t["solve_s"] for _, t in runs]
    build = [t["build_s"] for _, t in runs]
    doc = {"python": sys.version.split()[0], "runs": args.runs,
           "import_emdopt_s": lib_us / 1e6, "import_emdopt_cli_s": cli_us / 1e6,
           "build_parser_s": parser_us / 1e6,
           "tune_wall_median_s": statistics.median(walls), "tune_wall_s": walls,
           "tune_solve_median_s": statistics.median(solve), "tune_build_median_s": statistics.median(build),
           "tune_imports_s": {k: v / 1e6 for k, v in heavy.items()}}
    if args.json:
        print(json.dumps(doc, indent=2))
        return
    print(f"python {doc['python']}; imports measured with -X importtime in fresh processes")
    print(f"  import emdopt                       {doc['import_emdopt_s'] * 1000:8.1f} ms")
    print(f"  import emdopt.cli                   {doc['import_emdopt_cli_s'] * 1000:8.1f} ms")
    print(f"  import emdopt.cli + build_parser()  {doc['build_parser_s'] * 1000:8.1f} ms")
    print(f"emdopt tune --vehicle ch47, {args.runs} processes: median wall {doc['tune_wall_median_s']:.2f} s "
          f"(min {min(walls):.2f}, max {max(walls):.2f}); IPOPT solving {doc['tune_solve_median_s']:.2f} s, "
          f"NLP building {doc['tune_build_median_s']:.2f} s (medians)")
    print("  modules one tune process imports (cumulative, -X importtime): "
          + (", ".join(f"{k} {1000 * v:.0f} ms" for k, v in sorted(doc["tune_imports_s"].items(), key=lambda kv: -kv[1]))
             or "none of " + ", ".join(HEAVY)))


if __name__ == "__main__":
    main()
