"""``surromiss trajopt FILE [--json] [--export DIR]``: the mission's trajectory-optimisation problem.

Runs the upstream disciplines of the mission (vehicle or GEOM/AEDB, FQA, EC ...) for the trim
line, then the TO discipline with ``configuration.trajectory``; prints the solve's status, the
optimum and any relaxation. ``--export DIR`` writes the GNC reference profiles (JSON) and the
trajectory (CSV) into DIR.
"""

from __future__ import annotations

import math

import numpy as np

from surromiss.commands._common import print_json, print_table


def register(sub):
    p = sub.add_parser("trajopt", help="solve the mission's trajectory-optimisation problem (TO)")
    p.add_argument("file", help="mission file (TOML)")
    p.add_argument("--n-intervals", type=int, default=None, help="Hermite-Simpson intervals (overrides the file)")
    p.add_argument("--solver", choices=("ipopt", "slsqp"), default=None, help="NLP solver (overrides the file)")
    p.add_argument("--export", metavar="DIR", default=None, help="write GNC profiles and the trajectory into DIR")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=run)


def summary(out: dict) -> dict:
    r = out["trajectory"]
    ph = r.phase()
    ok = r.success
    deg = lambda v: math.degrees(v) if ok else math.nan  # noqa: E731
    return {"status": r.status, "success": r.success, "relaxed": out["to_relaxed"],
            "relaxations": out["to_relaxations"], "reason_as_stated": out["to_reason"],
            "final_latitude_deg": deg(ph.final("phi")), "final_longitude_deg": deg(ph.final("theta")),
            "crossrange_km": out["to_crossrange"] / 1e3, "flight_time_s": ph.tf if ok else math.nan,
            "heat_flux_max_kW_m2": float(np.max(ph.path["heat_flux"])) / 1e3 if ok and "heat_flux" in ph.path else math.nan,
            "load_factor_max": float(np.max(ph.path["load_factor"])) if ok and "load_factor" in ph.path else math.nan,
            "iterations": r.iterations, "solve_time_s": r.solve_time, "nlp_size": r.nlp_size,
            "profiles": {k: {"degree": v.degree, "rms_error": v.rms_error, "unit": v.unit}
                         for k, v in out["to_profiles"].items()}}


def export(out: dict, folder) -> list:
    import os

    from surromiss.trajopt.gnc import export_profiles

    os.makedirs(folder, exist_ok=True)
    paths = export_profiles(out["to_profiles"], folder)
    ph = out["trajectory"].phase()
    cols = ["time"] + list(ph.states) + list(ph.controls) + list(ph.path)
    data = np.column_stack([ph.time] + [ph.states[c] for c in ph.states] + [ph.controls[c] for c in ph.controls]
                           + [ph.path[c] for c in ph.path])
    path = os.path.join(folder, "trajectory.csv")
    np.savetxt(path, data, delimiter=",", header=",".join(cols), comments="")
    return paths + [path]


def solve_mission(file, n_intervals=None, solver=None) -> dict:
    """Run the mission's MDA up to the trim line, then TO; the TO outputs."""
    from surromiss.disciplines.trajectory import TrajectoryOptimisation
    from surromiss.mda import build_mda
    from surromiss.mission import load_mission

    spec = load_mission(file)
    mda = build_mda(spec)
    values = dict(mda.run(mda.concrete()).values)
    if n_intervals is not None:
        values["configuration.trajectory.n_intervals"] = int(n_intervals)
    if solver is not None:
        values["configuration.trajectory.solver"] = solver
    if "trajectory" in values and n_intervals is None and solver is None:
        return {k: values[k] for k in TrajectoryOptimisation.output_names()}
    return TrajectoryOptimisation()(values)


def run(args):
    from surromiss.errors import ConfigError

    if args.n_intervals is not None and args.n_intervals < 2:
        raise ConfigError(f"--n-intervals must be an int >= 2, got {args.n_intervals}")
    if args.export:
        from surromiss.commands._common import output_dir

        output_dir(args.export, "--export")  # before the solve: a result that cannot be written is lost
    out = solve_mission(args.file, args.n_intervals, args.solver)
    s = summary(out)
    if args.export:
        s["exported"] = export(out, args.export)
    if args.json:
        print_json(s)
    else:
        rows = [{"quantity": k, "value": v if not isinstance(v, (dict, list)) else str(v)} for k, v in s.items()]
        print_table(rows, ["quantity", "value"])
    return 0 if out["trajectory"].success else 1
