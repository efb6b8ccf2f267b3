"""FQA: the trim line is continuous in the inputs (corridor edges by root finding, not grid snapping)."""

import numpy as np
import pytest

from surromiss.disciplines.aero import AeroDatabase
from surromiss.disciplines.fqa import FQA, trim, trim_map
from surromiss.verification.fqa import horus_fqa

R = np.radians
MACHS = (3.0, 5.0, 10.0, 15.0)


def _linear_db(alpha0):
    """Cm = -0.05 (alpha - alpha0) - 0.04 delta, CL = 1.5 alpha: trimmable with |delta| <= 20 deg
    exactly for |alpha - alpha0| <= 16 deg, stable everywhere (dCm/dalpha < 0)."""
    mach = np.array([2.0, 10.0, 25.0])
    alpha = np.linspace(0.0, R(45.0), 10)
    delta = np.linspace(R(-30.0), R(30.0), 7)
    M, A, D = np.meshgrid(mach, alpha, delta, indexing="ij")
    return AeroDatabase(mach, alpha, delta, 1.5 * A, 0.05 + 0.5 * A, -0.05 * (A - alpha0) - 0.04 * D,
                        reference_length=20.0, reference_area=100.0, moment_reference_x=12.0)


def _inputs(db, **kw):
    d = {"aero_database": db, "system.aerodynamics.deflection_min": R(-20.0),
         "system.aerodynamics.deflection_max": R(20.0), "configuration.fqa.alpha_min": 0.0,
         "configuration.fqa.alpha_max": R(45.0), "configuration.fqa.n_alpha": 31,
         "configuration.fqa.mach_min": 2.0, "configuration.fqa.mach_max": 25.0, "configuration.fqa.n_mach": 7}
    d.update(kw)
    return d


def test_corridor_edges_closed_form():
    alpha0 = R(20.3)  # edges at 4.3 and 36.3 deg, between the 1.5 deg grid's nodes
    tm = trim_map(_linear_db(alpha0), [5.0, 12.0], np.linspace(0.0, R(45.0), 31), R(-20.0), R(20.0))
    ce = tm.edges
    for row in ce.edge:
        edges = row[np.isfinite(row)]
        np.testing.assert_allclose(edges, [alpha0 - R(16.0), alpha0 + R(16.0)], atol=2e-8)
    found = np.isfinite(ce.edge)
    np.testing.assert_allclose(ce.edge_CL[found], 1.5 * ce.edge[found], rtol=1e-12)
    np.testing.assert_allclose(ce.width, R(32.0), atol=5e-8)
    # the edges are themselves trimmed: the deflection sits on its bound there
    r = trim(_linear_db(alpha0), 5.0, ce.edge[0][found[0]], R(-20.0), R(20.0))
    assert r["trimmable"].all()
    np.testing.assert_allclose(np.abs(r["deflection"]), R(20.0), atol=1e-7)


def test_max_cl_line_follows_the_corridor_edge_exactly():
    # CL grows with alpha: the line is the corridor's upper edge alpha0 + 16 deg, whatever alpha0
    for a0 in np.linspace(20.0, 21.5, 7):
        line = FQA()(_inputs(_linear_db(R(a0))))["trim_line"]
        np.testing.assert_allclose(np.degrees(line.alpha), a0 + 16.0, atol=1e-6)
        assert line.ok and np.all(np.abs(line.deflection) <= R(20.0) + 1e-12)


def test_request_is_projected_onto_the_corridor_edge():
    db = _linear_db(R(20.3))
    out = FQA()(_inputs(db, trim_line_request={"alpha_offset": R(5.0)}))
    np.testing.assert_allclose(np.degrees(out["trim_line"].alpha), 36.3, atol=1e-6)
    assert out["trimmed_ok"]
    down = FQA()(_inputs(db, trim_line_request={"alpha_offset": -R(10.0)}))["trim_line"]
    np.testing.assert_allclose(np.degrees(down.alpha), 26.3, atol=1e-6)  # inside: moved as asked


def _sweep(dxs):
    alpha, cd, rows, valid = [], [], [], []
    for dx in dxs:
        out = horus_fqa(**{"system.cog.dx": float(dx)})
        line = out["trim_line"]
        alpha.append(np.degrees(line.alpha))
        cd.append(line.coefficients_at(MACHS)[1])
        rows.append(out["trim_map"].stable.any(axis=1))
        valid.append(line.valid)
    return np.array(alpha), np.array(cd), np.array(rows), np.array(valid)


@pytest.mark.slow
@pytest.mark.parametrize("window", [(-0.40, -0.36), (-0.10, -0.06)])
def test_horus_trim_line_continuous_in_cog_shift(window):
    # 41 values, 1 mm apart: there the low-Mach corridor edge moves by ~4 deg (4-5 grid steps of
    # 0.9 deg); snapped to the grid the line jumped by 0.9-1.35 deg and its CD at Mach 3 by 2-5 %
    alpha, cd, rows, valid = _sweep(np.linspace(*window, 41))
    assert np.all(rows == rows[0])  # the corridor exists at the same Mach numbers throughout
    assert np.ptp(alpha, axis=0).max() > 3.5  # the line does move by several grid steps
    step = np.diff(alpha, axis=0)
    assert np.abs(step).max() < 0.25
    assert np.abs(np.diff(step, axis=0)).max() < 0.15  # no isolated jump
    assert np.abs(np.diff(cd, axis=0) / cd[:-1]).max() < 0.01
    assert np.all(valid[:, rows[0]])


@pytest.mark.slow
def test_horus_trim_line_sweep_whole_range():
    dxs = np.linspace(-0.4, 0.4, 41)
    alpha, cd, rows, valid = _sweep(dxs)
    # the line is trimmed and stable wherever the Mach row has a corridor (not half a cell outside)
    assert np.all(valid[rows])
    # between the dx where a Mach row gains or loses its corridor the lowest line alpha is monotone
    # (it was 29.7, 34.2, 28.8, 35.1 deg at dx = -0.40, -0.36, -0.32, -0.28 with grid snapping)
    same = np.all(rows[1:] == rows[:-1], axis=1)
    dmin = np.diff(alpha.min(axis=1))
    assert np.all(dmin[same & (dxs[1:] < 0.3)] >= -1e-9)
    assert np.all(np.abs(np.diff(alpha, axis=0))[same & (dxs[1:] < 0.3)] < 5.0)


def _horus_line(fqa, dx):
    from surromiss.verification.fqa import TABLE8 as t

    d = {"aero_database": _HORUS, "system.aerodynamics.deflection_min": t["deflection_min"],
         "system.aerodynamics.deflection_max": t["deflection_max"], "system.cog.dx": float(dx)}
    d.update({f"configuration.fqa.{k}": t[k] for k in ("alpha_min", "alpha_max", "n_alpha", "mach_min", "mach_max", "n_mach")})
    return np.degrees(fqa(d)["trim_line"].alpha)


_HORUS = AeroDatabase.from_csv("builtin:horus2b")


@pytest.mark.slow
def test_opening_corridor_takes_the_line_over_gradually():
    # near dx = -0.331 m a corridor opens at Mach 2.92 around alpha 25 deg, 11 deg below the
    # line of its neighbours: with min_corridor_width = 0 the line jumps there; with the default
    # (1 deg) it moves over ~3 mm of dx, by < 1 deg per 0.1 mm
    dxs = np.linspace(-0.3325, -0.3285, 41)
    soft = np.array([_horus_line(FQA(), dx) for dx in dxs])
    hard = np.array([_horus_line(FQA(min_corridor_width=0.0), dx) for dx in dxs])
    assert np.abs(np.diff(hard, axis=0)).max() > 8.0
    assert np.abs(np.diff(soft, axis=0)).max() < 1.0
    assert np.ptp(soft, axis=0).max() > 8.0  # the same move, spread out
    np.testing.assert_allclose(soft[-1], hard[-1], atol=0.5)  # and the same line once it is open
