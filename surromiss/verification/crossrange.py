"""The paper's maximum-crossrange problem for HORUS-2B (Section IV.F.1, Table 11, Fig. 11).

HORUS-2B tables (``builtin:horus2b``, body flap), FQA's trim line as the given angle of
attack, US76, Table 11's boundary conditions and limits, 80 Hermite-Simpson intervals, IPOPT.

Finding: the problem as stated is infeasible because its final condition alone breaks the
load limit: at h_f = 30 km and V_f = 0.6 km/s (Mach 1.99) the trim line flies alpha = 45 deg
with CL 1.25, CD 1.30, so n = q S sqrt(CL^2 + CD^2) / (m g0) = 2.574 g > 2.5 g whatever the
control. The smallest relaxation is the load limit raised to that final-point value; the
heat-flux limit (530 kW/m^2) is then feasible and active. The rows report the relaxed problem
and say so in their note.
"""

import math

import numpy as np

from surromiss.disciplines.trajectory import TrajectorySettings
from surromiss.verification import Row

CASE = "crossrange"
DESCRIPTION = "HORUS-2B maximum crossrange (Table 11) by trajectory optimisation vs the paper's 8.79 deg"

PAPER_LATITUDE_DEG = 8.79
PAPER_CROSSRANGE_KM = 977.46
PAPER_HEAT_FLUX = 530.0  # kW/m^2, active
_PROFILE = TrajectorySettings.default("alpha_profile")


def horus_trim_line(alpha_profile: str = _PROFILE,
                    alpha_constant: float = TrajectorySettings.default("alpha_constant")):
    """FQA's trim line for HORUS-2B (Table 8 grid), or a constant-alpha profile [rad] from the tables."""
    from surromiss.disciplines.aero.database import AeroDatabase
    from surromiss.disciplines.fqa import FQA

    if alpha_profile == "constant":
        from surromiss.flight.tables import FixedAlphaAero

        return FixedAlphaAero.from_table(math.degrees(alpha_constant))
    from surromiss.verification.fqa import table8_inputs

    db = AeroDatabase.from_csv("builtin:horus2b", reference_area=110.0, reference_length=23.0, moment_reference_x=13.0)
    inputs = {"aero_database": db, "system.cog.x": 13.0, "system.cog.z": 0.0, **table8_inputs()}
    return FQA()(inputs)["trim_line"]


def horus_vehicle(alpha_profile: str = _PROFILE):
    from surromiss.trajopt.problems.entry import EntryVehicle

    return EntryVehicle(26029.0, 110.0, 0.8, horus_trim_line(alpha_profile), "HORUS-2B")


def solve_case(alpha_profile: str = _PROFILE, **settings):
    """The Table 11 solve (``settings`` override :func:`~surromiss.trajopt.problems.crossrange.table11`)."""
    from surromiss.environment import US76, Planet
    from surromiss.trajopt.problems.crossrange import solve_max_crossrange, table11

    return solve_max_crossrange(horus_vehicle(alpha_profile), US76(), Planet(), table11(**settings))


def run():
    out = solve_case()
    r = out.result
    ph = r.phase()
    ok = r.success
    lat = math.degrees(ph.final("phi")) if ok else math.nan
    radius = 6371.0
    heat = float(np.max(ph.path["heat_flux"])) / 1e3 if ok else math.nan
    ends = out.evidence["boundary_loads"]["final"]
    first = out.attempts[0]
    relax = "; ".join(out.relaxations) if out.relaxations else "none (the paper's problem as stated)"
    note = (f"{r.status}, {r.iterations} iterations, {r.solve_time:.1f} s; as stated: {first['status']} "
            f"(worst {first['worst_constraint']}, violation {first['max_violation']:.3g}); "
            f"final-point load {ends['load_factor']:.4g} g; relaxation: {relax}")
    src = "paper Section IV.F.1 / Fig. 11"
    return [
        Row(CASE, "final_latitude", PAPER_LATITUDE_DEG, lat, "deg", src, note),
        Row(CASE, "crossrange", PAPER_CROSSRANGE_KM, radius * math.radians(lat), "km", src,
            "R_p * final latitude (entry along the Equator)"),
        Row(CASE, "heat_flux_max", PAPER_HEAT_FLUX, heat, "kW/m^2", src, "paper: heat-flux constraint active"),
        # the feasibility study, visible in --json: the limit used against the paper's limit
        Row(CASE, "load_limit_used (relaxation)", 2.5, out.settings.max_load_factor, "-", "Table 11 / Section IV.F",
            relax),
        Row(CASE, "final_point_load_factor (forced by h_f, V_f)", 2.5, ends["load_factor"], "-",
            "Table 11 limit", "n at h 30 km, V 0.6 km/s on the trim line; above the limit: infeasible as stated"),
    ]
