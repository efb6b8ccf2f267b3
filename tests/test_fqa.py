"""FQA: trim roots, static margin (Eqs. 4-5), corridor, trim line, HORUS-2B acceptance."""

import numpy as np
import pytest

from surromiss.disciplines.aero import AeroDatabase
from surromiss.disciplines.fqa import FQA, TrimLine, TrimLineRequest, trim, trim_map
from surromiss.errors import ConfigError
from surromiss.verification.fqa import TABLE8, horus_fqa

R = np.radians


def _linear_db(a_slope=-0.05, k=-0.04, alpha0=R(20.0)):
    """Cm = a (alpha - alpha0) + k delta (closed-form trim), CL = 1.5 alpha, CD = 0.05 + 0.5 alpha (exact on the grid)."""
    mach = np.array([2.0, 10.0, 25.0])
    alpha = np.linspace(0.0, R(45.0), 10)
    delta = np.linspace(R(-30.0), R(30.0), 7)
    M, A, D = np.meshgrid(mach, alpha, delta, indexing="ij")
    return AeroDatabase(mach, alpha, delta, 1.5 * A, 0.05 + 0.5 * A, a_slope * (A - alpha0) + k * D,
                        reference_length=20.0, reference_area=100.0, moment_reference_x=12.0)


def test_trim_deflection_closed_form():
    db = _linear_db()
    a = np.linspace(0.0, R(45.0), 13)
    r = trim(db, 10.0, a, R(-20.0), R(20.0))
    expected = -(-0.05) * (a - R(20.0)) / (-0.04)
    inside = np.abs(expected) <= R(20.0)
    np.testing.assert_allclose(r["deflection"][inside], expected[inside], atol=1e-12)
    assert np.all(r["trimmable"] == inside)
    np.testing.assert_allclose(r["Cm"][inside], 0.0, atol=1e-12)
    assert np.all(r["static_margin"][inside] > 0)  # dCm/dalpha = -0.05 < 0: stable


def test_static_margin_closed_form_at_trim():
    # at trim, Eq. (5) gives sm = -Cm_a |CA / (CN CA_a - CN_a CA)|
    db = _linear_db()
    a = R(25.0)
    r = trim(db, 10.0, a, R(-30.0), R(30.0))
    cl, cd = 1.5 * a, 0.05 + 0.5 * a
    cl_a, cd_a = 1.5, 0.5
    c, s = np.cos(a), np.sin(a)
    ca, cn = cd * c - cl * s, cd * s + cl * c
    ca_a = cd_a * c - cd * s - cl_a * s - cl * c
    cn_a = cd_a * s + cd * c + cl_a * c - cl * s
    expected = 0.05 * abs(ca / (cn * ca_a - cn_a * ca))
    assert r["static_margin"] == pytest.approx(expected, rel=1e-6)


def test_unstable_vehicle_is_trimmable_but_not_stable():
    tm = trim_map(_linear_db(a_slope=+0.05, k=-0.04), [5.0, 10.0], np.linspace(R(15), R(25), 5), R(-20), R(20))
    assert tm.trimmable.all() and not tm.stable.any() and tm.stable_fraction == 0.0
    assert np.isnan(tm.max_lift_to_drag)


def test_cog_shift_aft_reduces_static_margin():
    base = horus_fqa()
    aft = horus_fqa(**{"system.cog.dx": 0.3})
    k = 30  # a Mach row of the trim line
    assert aft["trim_line"].static_margin[k] < base["trim_line"].static_margin[k]


def test_horus_trimmable_along_trim_line_mach_2_to_20():
    out = horus_fqa()
    line = out["trim_line"]
    sel = (line.mach > 2.0) & (line.mach <= 20.0)
    d = line.deflection[sel]
    assert np.all(np.isfinite(d)) and np.all(d >= R(-20.0) - 1e-12) and np.all(d <= R(30.0) + 1e-12)
    assert np.all(line.valid[sel])
    # at Mach 2.0 exactly the tables cannot be trimmed with the body flap: Cm_clean(45 deg) = -0.017,
    # dCm(-20 deg) = +0.015 at most
    assert not line.valid[0] and not out["trimmed_ok"] and "Mach 2" in out["fqa_reason"]
    assert out["trim_deflection"].shape == (51, 51) and out["alpha_grid"][-1] == pytest.approx(R(45.0))


def test_horus_static_margin_sign_matches_finite_difference():
    out = horus_fqa()
    db = AeroDatabase.from_csv("builtin:horus2b")
    tm = out["trim_map"]
    h = R(0.05)
    m, a = np.meshgrid(tm.mach_grid, tm.alpha_grid, indexing="ij")
    ok = tm.trimmable & (a > h) & (a < R(45.0) - h) & (np.abs(tm.static_margin) > 1e-4)
    d = tm.trim_deflection
    fd = (db.coefficients(m, a + h, np.nan_to_num(d))[2] - db.coefficients(m, a - h, np.nan_to_num(d))[2]) / (2 * h)
    agree = np.sign(tm.static_margin[ok]) == np.sign(-fd[ok])
    assert ok.sum() > 500 and agree.mean() > 0.99


def _inputs(**kw):
    t = TABLE8
    d = {"aero_database": AeroDatabase.from_csv("builtin:horus2b"), "system.aerodynamics.deflection_min": t["deflection_min"],
         "system.aerodynamics.deflection_max": t["deflection_max"]}
    d.update({f"configuration.fqa.{k}": t[k] for k in ("alpha_min", "alpha_max", "n_alpha", "mach_min", "mach_max", "n_mach")})
    d.update(kw)
    return d


def test_constant_and_profile_trim_lines():
    out = FQA()(_inputs(**{"configuration.fqa.trim_line": "constant", "configuration.fqa.alpha_constant": R(40.0)}))
    np.testing.assert_allclose(out["trim_line"].alpha, R(40.0))
    prof = FQA()(_inputs(**{"configuration.fqa.trim_line": "profile", "configuration.fqa.profile_mach": (5, 25),
                            "configuration.fqa.profile_alpha": (R(30.0), R(40.0))}))
    assert prof["trim_line"].alpha_at(15.0) == pytest.approx(R(35.0))
    with pytest.raises(ConfigError, match="alpha_constant"):
        FQA()(_inputs(**{"configuration.fqa.trim_line": "constant"}))
    # the discipline reads SI values only: units are parsed by the mission file, not here
    with pytest.raises(ConfigError, match="'profile_alpha' setting of FQA must be a list of numbers"):
        FQA()(_inputs(**{"configuration.fqa.trim_line": "profile", "configuration.fqa.profile_mach": (5, 25),
                         "configuration.fqa.profile_alpha": (30, "40 deg")}))


def test_trim_line_request_moves_alpha_inside_corridor():
    base = FQA()(_inputs())["trim_line"]
    moved = FQA()(_inputs(trim_line_request={"alpha_offset": -R(5.0), "reason": "corridor closed"}))
    line = moved["trim_line"]
    k = 30
    assert line.alpha[k] == pytest.approx(base.alpha[k] - R(5.0), abs=R(0.5))
    assert moved["stable"][k][np.argmin(np.abs(moved["alpha_grid"] - line.alpha[k]))]
    assert TrimLineRequest.coerce(0.1).alpha_offset == 0.1
    with pytest.raises(ConfigError, match="unknown keys"):
        TrimLineRequest.coerce({"offset": 1})


def test_trim_line_interpolation_is_linear_and_clamped():
    line = TrimLine(np.array([2.0, 10.0]), np.array([0.2, 0.6]), np.array([0.0, 0.1]), np.array([0.4, 0.8]),
                    np.array([0.2, 0.5]), np.array([0.01, 0.02]), np.array([True, True]))
    assert line.alpha_at(6.0) == pytest.approx(0.4)
    cl, cd = line.coefficients_at(np.array([0.0, 6.0, 30.0]))
    np.testing.assert_allclose(cl, [0.4, 0.6, 0.8])
    assert line.lift_to_drag_at(30.0) == pytest.approx(1.6)


def test_bad_settings_raise():
    with pytest.raises(ConfigError, match="smoothing"):
        FQA(smoothing=0)
    with pytest.raises(ConfigError, match=r"'min_corridor_width' setting of FQA must be an angle in \[0 deg, 180 deg\)"):
        FQA(min_corridor_width=-0.1)
    with pytest.raises(ConfigError, match="deflection_min"):
        trim(_linear_db(), 5.0, 0.1, R(10), R(-10))
