"""FE speed: a whole HORUS-2B footprint (11 profiles x 2 edges; target < 1 s on one core).

Ours: one batched fixed-step RK4 integration in energy (all 22 trajectories together).
Peer: scipy's ``solve_ivp`` (RK45, rtol 1e-8) on each trajectory in turn, with the same
equations, bank law and references; reports the time ratio and the end-point differences.
"""

import numpy as np
from scipy.integrate import solve_ivp
from threadpoolctl import threadpool_limits

from _common import best_time, write_results
from surromiss.disciplines.footprint import FootprintSettings, build_reference, drag_profiles, natural_descent
from surromiss.flight.tracking import DragReference, DragTracker
from surromiss.verification.footprint import horus_footprint


def peer_endpoints(corr, fp):
    """Re-fly every trajectory with solve_ivp from the same capture state."""
    from surromiss.environment import US76, Planet
    from surromiss.flight.tables import AtmosphereTable, FixedAlphaAero, TrimmedAero

    atm = AtmosphereTable(US76())
    aero = TrimmedAero.from_trim_line(FixedAlphaAero.from_table(40.0))
    planet = Planet()
    a, P = drag_profiles(corr, fp.a.size)
    e0, e1 = corr.levels[0], corr.levels[-1]
    y0 = np.array([100e3, 0.0, 0.0, 7500.0, np.radians(-1.2), np.radians(45.0)])
    nat = natural_descent(26029.0, 110.0, aero, atm, planet, y0, e0 - 0.25 * (e0 - e1), np.radians(1.0))
    rho_f, _, a_f = atm.evaluate(np.array([30e3]))
    _, cd_f, _ = aero.evaluate(600.0 / a_f)
    d_f = float(0.5 * rho_f[0] * 600.0**2 * 110.0 * cd_f[0] / 26029.0)
    ref = build_reference(corr.levels, P, (nat.energy, nat.drag), d_f)
    yc = np.concatenate([nat.states[-1], [nat.time[-1]]])
    ends = []
    for sign in (1.0, -1.0):
        for j in range(a.size):
            r1 = DragReference(ref.energy, ref.drag[:, j:j + 1], ref.d1[:, j:j + 1], ref.d2[:, j:j + 1])
            tr = DragTracker(26029.0, 110.0, aero, atm, planet, r1, np.array([sign]), FootprintSettings().gains(),
                             np.radians(1.0), np.radians(90.0))
            sol = solve_ivp(lambda e, y: tr.rates(e, y[None, :])[0], (nat.energy[-1], e1), yc, rtol=1e-8,
                            atol=1e-9)
            ends.append(sol.y[:, -1])
    return np.array(ends)


def main():
    res = {}
    with threadpool_limits(1):
        corr, fp = horus_footprint(n_steps=250)
        res["ours_footprint_22_trajectories_s"] = best_time(lambda: horus_footprint(n_steps=250), repeat=3)
        res["ours_footprint_n_steps_150_s"] = best_time(lambda: horus_footprint(n_steps=150), repeat=3)
        _, fp150 = horus_footprint(n_steps=150)
        res["peer_solve_ivp_loop_s"] = best_time(lambda: peer_endpoints(corr, fp), repeat=1)
        ends = peer_endpoints(corr, fp)
    lat = np.concatenate([fp.latitude[0], fp.latitude[1]])
    lon = np.concatenate([fp.longitude[0], fp.longitude[1]])
    R = 6371e3
    dist = R * np.hypot(ends[:, 2] - lat, (ends[:, 1] - lon) * np.cos(lat))
    res["speedup_vs_solve_ivp_loop"] = res["peer_solve_ivp_loop_s"] / res["ours_footprint_22_trajectories_s"]
    res["max_endpoint_difference_vs_solve_ivp_km"] = float(dist.max() / 1e3)
    res["area_km2"] = fp.area / 1e6
    res["area_n_steps_150_rel_diff"] = fp150.area / fp.area - 1.0
    res["max_crossrange_km"] = fp.max_crossrange / 1e3
    res["downrange_span_km"] = fp.downrange_span / 1e3
    res["target_s"] = 1.0
    res["meets_target"] = res["ours_footprint_22_trajectories_s"] < 1.0
    write_results("footprint", res)


if __name__ == "__main__":
    main()
