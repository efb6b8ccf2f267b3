"""The optimal footprint's boundary and its comparison with FE's edges (closed-form cases)."""

import math

import numpy as np
import pytest

from surromiss.trajopt.problems.footprint import OptimalFootprint, compare_with_fe


def _optimal():
    lon = np.array([0.1, 0.2, 0.3])
    lat = np.array([[-0.05, -0.06, -0.07], [0.05, 0.06, 0.07]])
    ok = np.array([[True, True, True], [True, True, False]])
    status = [["ok"] * 3, ["ok", "ok", "infeasible"]]
    return OptimalFootprint(lon, lat, np.abs(lat), ok, status, [[], []], settings=None)


def test_polygon_keeps_the_downranges_solved_on_both_sides_and_closes():
    lat, lon = _optimal().polygon()
    np.testing.assert_allclose(lat, [-0.05, -0.06, 0.06, 0.05, -0.05])
    np.testing.assert_allclose(lon, [0.1, 0.2, 0.2, 0.1, 0.1])


def test_fe_edges_are_interpolated_and_compared_side_by_side():
    fe_lat = np.array([[-0.03, -0.08], [0.06, 0.04]])
    fe_lon = np.array([[0.1, 0.3], [0.3, 0.1]])  # the left edge given far to near: sorted inside
    rows = compare_with_fe(_optimal(), fe_lat, fe_lon)
    assert [(r["side"], round(r["longitude_deg"], 6)) for r in rows] == [
        (side, round(math.degrees(x), 6)) for side in ("right", "left") for x in (0.1, 0.2, 0.3)]
    # right: FE -0.03, -0.055, -0.08 against -0.05, -0.06, -0.07; left: 0.04, 0.05, 0.06, the last unsolved
    assert [r["inside"] for r in rows] == [True, True, False, True, True, False]
    assert rows[1]["fe_latitude_deg"] == pytest.approx(math.degrees(-0.055))
    assert rows[5]["to_status"] == "infeasible"
    loose = compare_with_fe(_optimal(), fe_lat, fe_lon, tolerance=0.02)
    assert [r["inside"] for r in loose] == [True, True, True, True, True, False]
