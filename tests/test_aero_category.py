"""Category database (shipped tables, regeneration, rescaling) and the AEDB discipline."""

import numpy as np
import pytest

import surromiss
from surromiss.disciplines.aero.category import (CategoryTable, generate, geometry_of, load_category,
                                                 MOMENT_REFERENCE_RATIO, NOMINAL_LENGTH)
from surromiss.disciplines.aero.discipline import AEDB
from surromiss.disciplines.aero.geometry import build_mesh
from surromiss.disciplines.aero.panel import PanelMethod
from surromiss.errors import ConfigError

R = np.radians


def test_shipped_table_equals_panel_method_at_a_node():
    table = load_category("WRV")
    f, b, m, a, d = 5.0, 2.0, 10.0, R(30.0), R(10.0)
    mesh = build_mesh(geometry_of("WRV", f, b, NOMINAL_LENGTH))
    L = NOMINAL_LENGTH
    cl, cd, cm = PanelMethod().coefficients(mesh, [m], [a], [d], reference_area=mesh.planform_area,
                                            reference_length=L, moment_reference=(MOMENT_REFERENCE_RATIO["WRV"] * L, 0))
    got = table.coefficients(f, b, m, a, d)
    np.testing.assert_allclose([float(x) for x in got], [cl.item(), cd.item(), cm.item()], rtol=1e-5, atol=1e-6)


def test_generate_save_load_round_trip(tmp_path):
    t = generate("LB", fineness=[2.0, 3.0], mach=[5.0, 10.0], alpha_deg=[0.0, 20.0, 40.0], deflection_deg=[0.0, 20.0])
    assert t.CL.shape == (2, 1, 2, 3, 2)
    back = CategoryTable.load(t.save(tmp_path), "LB")
    np.testing.assert_allclose(back.CL, t.CL, rtol=1e-6)
    # 5-D interpolation halfway between the two geometries is the mean (linear)
    mid = back.coefficients(2.5, 0.0, 10.0, R(20.0), 0.0)[0]
    assert mid == pytest.approx(0.5 * (back.CL[0, 0, 1, 1, 0] + back.CL[1, 0, 1, 1, 0]), rel=1e-6)


def test_database_rescales_to_reference_area():
    table = load_category("WRV")
    own = table.database(5.0, 1.7, length=23.0)
    s110 = table.database(5.0, 1.7, length=23.0, reference_area=110.0)
    m, a = 10.0, R(25.0)
    assert own.coefficients(m, a)[0] * own.reference_area == pytest.approx(s110.coefficients(m, a)[0] * 110.0)
    assert s110.moment_reference_x == pytest.approx(MOMENT_REFERENCE_RATIO["WRV"] * 23.0)


def test_category_ordering_of_lift_to_drag():
    # paper Table 5: L/D at alpha 30 deg, Mach 5 decreases WRV > WLB > LB
    ld = {c: float(np.divide(*load_category(c).coefficients(f, b, 5.0, R(30.0))[:2]))
          for c, f, b in (("WRV", 5.0, 1.7), ("WLB", 3.5, 2.0), ("LB", 2.6, 0.0))}
    assert ld["WRV"] > ld["WLB"] > ld["LB"]


def test_aedb_discipline_sources():
    concrete = surromiss.load_mission("examples/horus2b.toml").nominal()
    out = AEDB()(dict(concrete))
    db = out["aero_database"]
    assert db.reference_area == 110.0 and db.coefficients(10.0, R(30.0))[0] == pytest.approx(0.63)
    cat = AEDB()(dict(concrete, **{"system.aerodynamics.source": "category"}))
    assert cat["aedb_in_range"] and cat["aero_database"].reference_area == 110.0
    wide = AEDB()(dict(concrete, **{"system.aerodynamics.source": "category", "fineness_ratio": 12.0}))
    assert not wide["aedb_in_range"] and "outside" in wide["aedb_reason"]
    panel = AEDB()(dict(concrete, **{"system.aerodynamics.source": "panel", "configuration.aedb.n_mach": 3,
                                     "configuration.aedb.mach_min": 2.0}))
    assert panel["aero_database"].shape == (3, 10, 6)
    with pytest.raises(ConfigError, match="tables"):
        AEDB()(dict(concrete, **{"system.aerodynamics.tables": None}))


def test_verify_aero_meets_the_issue_acceptance():
    from surromiss.verification import run_cases

    rows = run_cases(["aero"])
    coef = [r for r in rows if r.passed is not None]
    assert len(coef) == 3 * 3 * (7 * 2 + 1)
    assert all(r.tolerance == (0.03 if "L/D" in r.quantity else 0.10) for r in coef)
    for r in coef:
        if r.quantity.startswith("panel hypersonic"):
            continue
        # issue 3's acceptance, met by the Newtonian panel method and the category database
        if "L/D" in r.quantity:
            assert abs(r.error) <= 0.10, r
        elif abs(r.reference) < 0.3:
            assert abs(r.value - r.reference) <= 0.05, r
        else:
            assert abs(r.error) <= 0.15, r
    # the tangent-cone + viscous-interaction variant at Mach 5 and 10: every CL, CD within 10.5 %, L/D within 4 %
    hyp = [r for r in coef if r.quantity.startswith("panel hypersonic") and "Mach 20" not in r.quantity]
    assert len(hyp) == 30
    assert all(abs(r.error) <= (0.04 if "L/D" in r.quantity else 0.105) for r in hyp), [r for r in hyp if not r.passed]
    counts = {r.quantity: r.value for r in rows if "rows within the acceptance" in r.quantity}
    assert counts["panel hypersonic Mach 10: rows within the acceptance"] >= 14
    # issue 17, Mach 20: the tables' normal force falls 11-40 % from Mach 10 to 20, the methods' 1-12 %
    by = {r.quantity: r for r in rows}
    for ad in (10, 15, 20, 25, 30, 35, 40):
        for name in ("panel", "panel hypersonic"):
            r = by[f"{name} CN Mach 20 / Mach 10 alpha {ad} deg"]
            assert r.reference <= 0.90 and r.value >= 0.88 and r.value - r.reference >= 0.09, r
    assert by["panel CN Mach 20 / Mach 10 alpha 10 deg"].reference == pytest.approx(0.601, abs=1e-3)
    # real gas (effective gamma 1.2 behind the shock) raises Cp_max and the Mach-20 lift: the wrong way
    cp = by["Cp_max Mach 20, effective gamma 1.2 (equilibrium air)"]
    assert cp.reference == pytest.approx(1.8374, abs=1e-4) and cp.value == pytest.approx(1.9088, abs=1e-4)
    # the 2-D oblique-shock pressure follows the tables' fall at the larger angles (Mach 5 -> 10 in perfect
    # gas, Mach 10 -> 20 with gamma 1.2) and misses it at alpha 10 deg
    for ad in (30, 35, 40):
        r = by[f"flat-plate tangent wedge Cp Mach 20 (gamma 1.2) / Mach 10 (gamma 1.4) alpha {ad} deg"]
        assert abs(r.value - r.reference) <= 0.06, r
        r = by[f"flat-plate tangent wedge Cp Mach 10 / Mach 5 (gamma 1.4) alpha {ad} deg"]
        assert abs(r.value - r.reference) <= 0.01, r
    r = by["flat-plate tangent wedge Cp Mach 20 (gamma 1.2) / Mach 10 (gamma 1.4) alpha 10 deg"]
    assert r.value - r.reference > 0.2
    for ad in (10, 25, 40):
        assert (by[f"panel effective gamma 1.2 CL Mach 20 alpha {ad} deg"].value
                > by[f"panel CL Mach 20 alpha {ad} deg"].value > by[f"panel CL Mach 20 alpha {ad} deg"].reference)


def test_aedb_command(capsys):
    import json

    from surromiss.cli import main

    assert main(["aedb", "query", "WRV", "--fineness", "5", "--aspect", "1.7", "--mach", "10", "--alpha", "30",
                 "--json"]) == 0
    row = json.loads(capsys.readouterr().out)
    assert row["clamped"] is False and 1.2 < row["L/D"] < 1.8
    assert main(["aedb", "query", "LB", "--fineness", "9", "--mach", "10", "--alpha", "30", "--json", "--clamp"]) == 0
    assert json.loads(capsys.readouterr().out)["clamped"] is True


@pytest.mark.parametrize("argv,message", [
    (["LB", "--fineness", "9", "--mach", "10", "--alpha", "30"],
     "query: --fineness 9 is outside the LB table (from 1.8 to 5); --clamp takes its nearest edge"),
    (["WRV", "--fineness", "5", "--aspect", "1.7", "--mach", "10", "--alpha", "100"],
     "query: --alpha 100 deg is outside the WRV table (from 0 to 50 deg); --clamp takes its nearest edge"),
    (["WRV", "--fineness", "5", "--aspect", "1.7", "--mach", "nan", "--alpha", "10", "--clamp"],
     "query: --mach must be a finite number, got nan"),
    (["WLB", "--fineness", "4", "--mach", "10", "--alpha", "30"],
     "query WLB: --aspect (b/c) is needed; the table has b/c from 1 to 4"),
])
def test_aedb_query_refuses_what_the_table_does_not_hold(capsys, argv, message):
    from surromiss.cli import main

    assert main(["aedb", "query", *argv]) == 2
    captured = capsys.readouterr()
    assert message in captured.err and captured.out == ""
    assert "Traceback" not in captured.err
    assert main(["aedb"]) == 2
