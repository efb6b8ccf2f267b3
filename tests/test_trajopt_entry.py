"""Entry problems: HORUS-2B maximum crossrange, its feasibility study, GNC profiles, user problem, TO."""

import importlib.util
import json
import math
from pathlib import Path

import numpy as np
import pytest

from surromiss.environment import US76, ExponentialAtmosphere, Planet
from surromiss.errors import ConfigError
from surromiss.trajopt.gnc import ProfileFit, export_profiles, fit_profile, trajectory_profiles
from surromiss.trajopt.problems.crossrange import (CrossrangeSettings, boundary_loads, crossrange_angle,
                                                   solve_max_crossrange, table11)
from surromiss.trajopt.problems.entry import EntryModel, EntryVehicle

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def horus():
    from surromiss.verification.crossrange import horus_vehicle

    return horus_vehicle()


def test_entry_model_matches_closed_forms(horus):
    atm = ExponentialAtmosphere(1.225, 7200.0)
    model = EntryModel(horus, atm, Planet(), atmosphere_spacing=500.0)
    q = model.numeric([30e3, 60e3], [600.0, 5000.0])
    rho = 1.225 * np.exp(-np.array([30e3, 60e3]) / 7200.0)
    assert np.allclose(q["rho"], rho, rtol=1e-4)
    assert np.allclose(q["heat_flux"], 5.25e-5 * np.sqrt(rho / 0.8) * np.array([600.0, 5000.0]) ** 3.15, rtol=1e-4)
    cl, cd = horus.aero.coefficients_at(q["mach"])
    assert np.allclose(q["CL"], cl, rtol=1e-2)  # cubic B-spline of a piecewise-linear line: <1 % at its kinks
    d = 0.5 * rho * np.array([600.0, 5000.0]) ** 2 * 110.0 * cd / 26029.0
    assert np.allclose(q["D"], d, rtol=1e-2)


def test_final_point_alone_breaks_the_load_limit(horus):
    # the evidence for the infeasibility of Table 11 with the FQA trim line (alpha 45 deg)
    ends = boundary_loads(EntryModel(horus, US76(), Planet()), table11())
    f = ends["final"]
    assert f["mach"] == pytest.approx(1.99, abs=0.01)
    assert math.degrees(f["alpha"]) == pytest.approx(45.0, abs=0.1)
    # n = q S sqrt(CL^2 + CD^2) / (m g0), q = 0.5 rho(30 km) 600^2
    cl, cd = horus.aero.coefficients_at(f["mach"])
    n = 0.5 * 0.0184101 * 600.0**2 * 110.0 * math.hypot(cl, cd) / (26029.0 * 9.80665)
    assert f["load_factor"] == pytest.approx(n, rel=2e-3)
    assert f["load_factor"] > 2.5


def test_crossrange_angle_is_latitude_for_an_equatorial_entry():
    s = table11()
    assert crossrange_angle(s, 0.15, 0.7) == pytest.approx(0.15, abs=1e-12)
    s45 = table11(entry_heading=math.radians(45.0))
    # a point on the entry great circle has zero crossrange
    assert crossrange_angle(s45, math.asin(math.sin(0.5) * math.cos(math.radians(45.0))),
                            math.atan2(math.sin(0.5) * math.sin(math.radians(45.0)), math.cos(0.5))) == \
        pytest.approx(0.0, abs=1e-12)


@pytest.mark.slow
def test_horus_max_crossrange_coarse_mesh(horus):
    out = solve_max_crossrange(horus, US76(), Planet(), table11(n_intervals=30))
    # as stated: infeasible (the final point's load); reported, with the smallest relaxation
    assert not out.attempts[0]["success"]
    assert out.relaxed and "max_load_factor" in out.relaxations[0]
    r = out.result
    assert r.success
    ph = r.phase()
    assert math.degrees(ph.final("phi")) == pytest.approx(8.79, rel=0.15)
    assert ph.final("theta") == pytest.approx(math.radians(39.0), abs=1e-9)
    assert ph.final("V") == pytest.approx(600.0, abs=1e-6)
    # the heat-flux limit is active, the others respected
    assert np.max(ph.path["heat_flux"]) == pytest.approx(530e3, rel=1e-5)
    assert np.max(ph.path["dynamic_pressure"]) <= 10e3 * (1 + 1e-6)
    assert np.max(ph.path["load_factor"]) <= out.settings.max_load_factor * (1 + 1e-6)
    assert np.all(np.abs(ph.states["sigma"]) >= math.radians(1.0) - 1e-9)


def test_invalid_crossrange_settings():
    with pytest.raises(ConfigError, match="side"):
        table11(side="up")
    with pytest.raises(ConfigError, match="Bank limits"):
        table11(min_bank=1.0, max_bank=0.5)
    with pytest.raises(TypeError, match="entry_altitude"):  # the conditions the schema requires have no default
        CrossrangeSettings(n_intervals=10)


def test_table11_is_the_paper_case_with_the_schema_bank_limits():
    s = table11()
    assert (s.entry_altitude, s.entry_velocity, s.final_altitude, s.final_velocity) == (100e3, 7500.0, 30e3, 600.0)
    assert s.entry_heading == pytest.approx(math.radians(90.0))  # not the schema's 45 deg
    assert (s.min_bank, s.max_bank, s.max_bank_rate) == pytest.approx(np.radians([1.0, 90.0, 5.0]))
    assert (s.n_intervals, s.max_time, s.equilibrium_glide_velocity) == (80, 5000.0, 7000.0)


def test_fit_profile_recovers_a_polynomial_and_round_trips(tmp_path):
    e = np.linspace(-30e6, -60e6, 50)
    s = (e[0] - e) / (e[0] - e[-1])
    y = 1.0 + 2.0 * s - 3.0 * s**3
    fit = fit_profile(e, y, degree=3, basis="power")
    assert np.allclose(fit.coefficients, [1.0, 2.0, 0.0, -3.0], atol=1e-9)
    assert fit.rms_error < 1e-10
    cheb = fit_profile(e, y, degree=5)
    assert np.allclose(cheb.evaluate(e), y, atol=1e-10)
    paths = export_profiles({"drag": cheb}, tmp_path)
    back = ProfileFit.load(paths[0])
    assert back == cheb
    d = json.loads(Path(paths[0]).read_text())
    assert d["format"] == "surromiss.gnc_profile/1" and len(d["coefficients"]) == 6
    with pytest.raises(ConfigError, match="degree"):
        fit_profile(e, y, degree=60)


@pytest.mark.slow
def test_trajectory_profiles_of_an_entry(horus):
    from surromiss.trajopt import solve
    from surromiss.trajopt.problems.crossrange import max_crossrange_problem

    s = table11(n_intervals=20, max_load_factor=2.58)
    r = solve(max_crossrange_problem(horus, US76(), Planet(), s), relaxed_start=True)
    assert r.success
    model = EntryModel(horus, US76(), Planet())
    fits = trajectory_profiles(r.phase(), model, degree=10)
    samples = fits["_samples"]
    assert fits["drag"].relative_rms_error < 0.05
    assert np.allclose(fits["drag"].evaluate(samples["energy"]), samples["drag"], atol=5 * fits["drag"].rms_error + 1)


def _load_example(name):
    spec = importlib.util.spec_from_file_location(name, ROOT / "examples" / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.mark.slow
def test_user_problem_outside_the_library():
    ex = _load_example("custom_problem")
    from surromiss.trajopt import solve

    r = solve(ex.build_problem(n_intervals=20), relaxed_start=True)
    assert r.success, r.status
    ph = r.phase()
    assert np.max(ph.path["heat_flux"]) <= ex.Q_MAX * (1 + 1e-6)
    assert np.max(ph.path["heat_flux"]) == pytest.approx(ex.Q_MAX, rel=1e-4)  # active
    assert abs(ph.final("phi")) < 1e-6  # wings level: no crossrange
    assert ph.final("h") == pytest.approx(25e3) and ph.final("V") == pytest.approx(800.0)


def test_infeasible_heat_limit_is_an_outcome_not_an_exception():
    ex = _load_example("custom_problem")
    from surromiss.trajopt import solve

    r = solve(ex.build_problem(n_intervals=10, q_max=50e3), max_iterations=200)
    assert not r.success
    assert r.status  # says why
