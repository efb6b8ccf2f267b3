"""Benchmark: trajectory optimisation (Hermite-Simpson + IPOPT vs SLSQP).

1. HORUS-2B maximum crossrange (Table 11, FQA trim line, smallest feasible relaxation) with
   100 intervals, IPOPT, one core: solve time, iterations, NLP size (target < 60 s).
2. IPOPT against SLSQP (the paper's SQP) in the same run on small grids: the brachistochrone
   (10 and 20 intervals) and the crossrange problem with 10 intervals.

Prints the figures and writes ``benchmarks/results/trajopt.json``.
"""

from __future__ import annotations

import json
import math
import os
import time

import numpy as np
from threadpoolctl import threadpool_limits


def _row(label, r, extra=None):
    d = {"case": label, "solver": r.solver, "success": r.success, "status": r.status, "iterations": r.iterations,
         "solve_time_s": r.solve_time, "objective": r.objective, **r.nlp_size}
    d.update(extra or {})
    return d


def main():
    from surromiss.environment import US76, Planet
    from surromiss.trajopt import solve
    from surromiss.trajopt.problems.brachistochrone import brachistochrone, closed_form
    from surromiss.trajopt.problems.crossrange import boundary_loads, max_crossrange_problem, table11
    from surromiss.trajopt.problems.entry import EntryModel
    from surromiss.verification.crossrange import horus_vehicle

    rows = []
    veh = horus_vehicle()
    model = EntryModel(veh, US76(), Planet())
    nf = boundary_loads(model, table11())["final"]["load_factor"]
    with threadpool_limits(1):
        for n in (100,):
            s = table11(n_intervals=n, max_load_factor=nf * (1 + 1e-4))
            t0 = time.perf_counter()
            prob = max_crossrange_problem(veh, US76(), Planet(), s, model=model)
            r = solve(prob, relaxed_start=True)
            wall = time.perf_counter() - t0
            rows.append(_row(f"crossrange {n} intervals", r, {
                "wall_time_s": wall, "final_latitude_deg": math.degrees(r.phase().final("phi")),
                "heat_flux_max_kW_m2": float(np.max(r.phase().path["heat_flux"])) / 1e3,
                "stages": [(st["stage"], st["iterations"], round(st["solve_time"], 3)) for st in r.stages]}))
        cf = closed_form()["time"]
        for n in (10, 20):
            for solver in ("ipopt", "slsqp"):
                r = solve(brachistochrone(n_intervals=n), solver=solver)
                rows.append(_row(f"brachistochrone {n} intervals", r, {"tf_rel_error": (r.phase().tf - cf) / cf}))
        s = table11(n_intervals=10, max_load_factor=nf * (1 + 1e-4))
        for solver in ("ipopt", "slsqp"):
            r = solve(max_crossrange_problem(veh, US76(), Planet(), s, model=model), solver=solver,
                      relaxed_start=True, max_iterations=500)
            rows.append(_row("crossrange 10 intervals", r, {"final_latitude_deg": math.degrees(r.phase().final("phi"))}))
    ratios = {}
    for case in ("brachistochrone 10 intervals", "brachistochrone 20 intervals", "crossrange 10 intervals"):
        a = next(x for x in rows if x["case"] == case and x["solver"] == "ipopt")
        b = next(x for x in rows if x["case"] == case and x["solver"] == "slsqp")
        ratios[case] = {"slsqp_over_ipopt_time": b["solve_time_s"] / a["solve_time_s"],
                        "ipopt_success": a["success"], "slsqp_success": b["success"]}
    for x in rows:
        print(f"{x['case']:32s} {x['solver']:6s} success={x['success']!s:5s} it={x['iterations']:4d} "
              f"t={x['solve_time_s']:7.2f} s  vars={x['variables']:5d} cons={x['constraints']:5d} "
              f"nnz={x['jacobian_nonzeros']:6d}  {x['status']}")
    for k, v in ratios.items():
        print(f"{k}: SLSQP/IPOPT time ratio {v['slsqp_over_ipopt_time']:.1f} "
              f"(IPOPT ok {v['ipopt_success']}, SLSQP ok {v['slsqp_success']})")
    out = os.path.join(os.path.dirname(__file__), "results", "trajopt.json")
    os.makedirs(os.path.dirname(out), exist_ok=True)
    with open(out, "w") as fh:
        json.dump({"rows": rows, "ratios": ratios, "target": "crossrange 100 intervals < 60 s on one core"}, fh,
                  indent=2, default=str)
    print("wrote", out)


if __name__ == "__main__":
    main()
