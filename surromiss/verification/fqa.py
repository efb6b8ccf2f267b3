"""HORUS-2B flying qualities with the M-692 tables and the paper's Table 8 settings.

Alpha 0-45 deg x Mach 2-25 on a 51 x 51 grid, body flap in [-20, 30] deg, centre of gravity at
the tables' moment reference point (13 m aft of the nose), trim line at maximum CL.

Along the trim line at Mach 2, 3, 5, 10, 15 and 20 the trim deflection and the static margin
are checked against independent computations on the same tables: the deflection by a
bracketing root search (scipy ``brentq``) of Cm, the static margin by Eq. (5) with the exact
alpha-derivatives of the linearly interpolated tables (cell slopes and the analytic
derivative of the body-axis rotation; the FQA uses central differences of 1e-4 rad). The sign of
the static margin must also agree with ``-dCm/dalpha`` at trim (reported as a row with
reference 1: agreement fraction). The paper's Fig. 7 reports the whole alpha-Mach domain
trimmed and stable (reference 1.0 for the stable fraction); the M-692 tables do not give that.
"""

import numpy as np

from surromiss.verification import Row

CASE = "fqa"
DESCRIPTION = "HORUS-2B trim deflection and static margin along the trim line (tables, Table 8 settings)"
MACHS = (2.0, 3.0, 5.0, 10.0, 15.0, 20.0)
TABLE8 = {"alpha_min": 0.0, "alpha_max": np.radians(45.0), "n_alpha": 51, "mach_min": 2.0, "mach_max": 25.0,
          "n_mach": 51, "deflection_min": np.radians(-20.0), "deflection_max": np.radians(30.0)}


def table8_inputs() -> dict:
    """FQA's inputs for Table 8: the flap range, the grid (``configuration.fqa.*``), no centre-of-gravity shift."""
    t = TABLE8
    inputs = {"system.aerodynamics.deflection_min": t["deflection_min"],
              "system.aerodynamics.deflection_max": t["deflection_max"], "system.cog.dx": 0.0, "system.cog.dz": 0.0}
    inputs.update({f"configuration.fqa.{k}": t[k] for k in ("alpha_min", "alpha_max", "n_alpha", "mach_min",
                                                            "mach_max", "n_mach")})
    return inputs


def horus_fqa(**overrides):
    """FQA outputs of HORUS-2B on its tables with Table 8 settings (``overrides`` change inputs)."""
    from surromiss.disciplines.aero import AeroDatabase
    from surromiss.disciplines.fqa import FQA

    inputs = {"aero_database": AeroDatabase.from_csv("builtin:horus2b"), **table8_inputs()}
    inputs.update(overrides)
    return FQA()(inputs)


def _reference_trim(db, mach, alpha, dmin, dmax):
    from scipy.optimize import brentq

    f = lambda d: float(db.coefficients(mach, alpha, d)[2])  # noqa: E731
    grid = np.linspace(dmin, dmax, 201)
    vals = np.array([f(d) for d in grid])
    roots = []
    for i in range(grid.size - 1):
        if vals[i] == 0 or vals[i] * vals[i + 1] < 0:
            roots.append(brentq(f, grid[i], grid[i + 1], xtol=1e-12) if vals[i] != 0 else grid[i])
    return min(roots, key=abs) if roots else np.nan


def _reference_margin(db, mach, alpha, delta):
    """Eq. (5) with exact derivatives of the linearly interpolated tables (cell slopes, analytic rotation)."""
    i = int(np.clip(np.searchsorted(db.alpha, alpha, side="right") - 1, 0, db.alpha.size - 2))
    a0, a1 = db.alpha[i], db.alpha[i + 1]
    (cl0, cd0, cm0), (cl1, cd1, cm1) = (db.coefficients(mach, a, delta) for a in (a0, a1))
    cl, cd, cm = (float(v) for v in db.coefficients(mach, alpha, delta))
    cl_a, cd_a, cm_a = (float(v1 - v0) / (a1 - a0) for v0, v1 in ((cl0, cl1), (cd0, cd1), (cm0, cm1)))
    c, s = np.cos(alpha), np.sin(alpha)
    ca, cn = cd * c - cl * s, cd * s + cl * c
    ca_a = cd_a * c - cd * s - cl_a * s - cl * c
    cn_a = cd_a * s + cd * c + cl_a * c - cl * s
    den = cn * ca_a - cn_a * ca
    x_np = (cm * ca_a - cm_a * ca) / den
    return float(-np.sign(den / ca) * (0.0 - x_np)), cm_a


def run():
    from surromiss.disciplines.aero import AeroDatabase

    out = horus_fqa()
    line = out["trim_line"]
    db = AeroDatabase.from_csv("builtin:horus2b")
    src = "brentq root of Cm / Eq. (5) with exact table derivatives (M-692 tables)"
    rows, agree, n = [], 0, 0
    for target in MACHS:
        k = int(np.argmin(np.abs(line.mach - target)))  # the trim line's own Mach points
        m, a = float(line.mach[k]), float(line.alpha[k])
        ref_d = _reference_trim(db, m, a, TABLE8["deflection_min"], TABLE8["deflection_max"])
        rows.append(Row(CASE, f"trim deflection Mach {m:.3g} (alpha {np.degrees(a):.1f} deg)",
                        float(np.degrees(ref_d)), float(np.degrees(line.deflection[k])), "deg", src,
                        "" if np.isfinite(ref_d) else "no root of Cm in the flap range"))
        if np.isfinite(ref_d):
            ref_sm, cm_a = _reference_margin(db, m, a, ref_d)
            sm = float(line.static_margin[k])
            rows.append(Row(CASE, f"static margin Mach {m:.3g}", ref_sm, sm, "-", src))
            n += 1
            agree += int(np.sign(sm) == np.sign(-cm_a))
    upto20 = line.mach <= 20.0 + 1e-9
    rows.append(Row(CASE, "trim line trimmed and stable, Mach 2-20 (fraction of its Mach points)", 1.0,
                    float(np.mean(line.valid[upto20])), "-", "issue 3 acceptance"))
    rows.append(Row(CASE, "static-margin sign agrees with -dCm/dalpha (fraction)", 1.0, agree / max(n, 1), "-", src))
    rows.append(Row(CASE, "stable fraction of the alpha-Mach grid", 1.0, float(out["stable_fraction"]), "-",
                    "paper Fig. 7 text (whole domain trimmed and stable)"))
    rows.append(Row(CASE, "trimmable fraction of the alpha-Mach grid", 1.0, float(out["trimmable_fraction"]), "-",
                    "paper Fig. 7 text (whole domain trimmed and stable)"))
    return rows
