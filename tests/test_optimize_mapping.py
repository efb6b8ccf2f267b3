"""Performance maps, capability mapping and the common feasible design space of several cases."""

import json

import numpy as np
import pytest

from surromiss.errors import ConfigError
from surromiss.optimize import (DesignSpace, OutputModels, capability_map, common_feasible_space,
                                performance_maps)

SPACE = DesignSpace(("a", "b", "c"), (0.0, 0.0, 0.0), (1.0, 2.0, 1.0))


def test_performance_maps_of_a_linear_output_match_the_closed_form():
    rng = np.random.default_rng(0)
    X = SPACE.from_unit(rng.random((25, 3)))
    vals = {"y": X[:, 0] + 2 * X[:, 1] - X[:, 2]}
    m = OutputModels(SPACE, ["y"], random_state=0).fit(X, vals, np.ones(25, bool))
    maps = performance_maps(m.predict, SPACE, pairs=[("a", "b")], n_grid=7, nominal=[0.5, 1.0, 0.25])
    assert len(maps) == 1 and (maps[0]["x"], maps[0]["y"]) == ("a", "b")
    A, B = np.meshgrid(maps[0]["x_grid"], maps[0]["y_grid"])
    assert np.allclose(maps[0]["values"]["y"], A + 2 * B - 0.25, atol=0.02)
    assert np.all(maps[0]["values"]["p_feasible"] == 1.0)
    assert len(performance_maps(m.predict, SPACE, n_grid=3)) == 3  # every pair
    with pytest.raises(ConfigError):
        performance_maps(m.predict, SPACE, pairs=[("a", "a")])


def two_missions(X, case):
    """Case 0 flies when a < 0.6, case 1 when a > 0.4; the mass is worse in case 1."""
    X = np.atleast_2d(X)
    ok = X[:, 0] < 0.6 if case == 0 else X[:, 0] > 0.4
    return {"mass": 1 + X[:, 1] + (0.5 if case == 1 else 0.0) * X[:, 2], "range": X[:, 0] + X[:, 2],
            "corridor_open": ok.astype(float)}


@pytest.mark.slow
def test_common_feasible_space_of_two_missions():
    out = common_feasible_space(two_missions, SPACE, [0, 1], ["minimize mass", "maximize range"], ["corridor_open"],
                                n_samples=40, vectorized=True, seed=0, n_grid=11, pairs=[("a", "b")])
    a = out["X"][:, 0]
    assert np.array_equal(out["feasible"][:, 0], a < 0.6) and np.array_equal(out["feasible"][:, 1], a > 0.4)
    assert np.array_equal(out["flies_all"], (a > 0.4) & (a < 0.6))
    assert np.array_equal(out["flies_some_not_all"], (a <= 0.4) | (a >= 0.6))
    assert out["missions"][int(np.argmin(a))] == [0] and out["missions"][int(np.argmax(a))] == [1]
    # worst case: the heavier mass (case 1), range the same in both cases
    assert np.allclose(out["worst_F"][:, 0], 1 + out["X"][:, 1] + 0.5 * out["X"][:, 2])
    assert out["n_evaluations"] == 80
    m = out["maps"][0]
    code = m["values"]["mission_code"]
    xg = m["x_grid"]
    assert np.all(code[:, xg < 0.3] == 1) and np.all(code[:, xg > 0.7] == 2)
    assert np.mean(code[:, (xg > 0.45) & (xg < 0.55)] == 3) >= 0.8  # a classifier from 40 samples
    assert np.array_equal(m["values"]["common_feasible"] == 1.0, code == 3)


@pytest.mark.slow
def test_common_front_is_verified_on_every_case():
    out = common_feasible_space(two_missions, SPACE, [0, 1], ["minimize mass", "maximize range"], ["corridor_open"],
                                n_samples=40, n_verify=5, vectorized=True, seed=1, pop_size=20, n_gen=15)
    v = out["verified"]
    assert len(v["X"]) == 5 and out["n_evaluations"] == 90
    assert v["feasible"].all(axis=1).mean() >= 0.6  # predicted common-feasible designs mostly fly both
    true_mass = 1 + v["X"][:, 1] + 0.5 * v["X"][:, 2]
    assert np.allclose(v["worst_F_true"][:, 0], true_mass)
    assert np.allclose(v["error"], v["worst_F_true"] - v["worst_F_pred"])


@pytest.mark.slow
def test_capability_map_writes_front_and_maps(tmp_path):
    def f(X):
        return two_missions(X, 0)

    out = capability_map(f, SPACE, ["minimize mass", "maximize range"], ["corridor_open"], budget=20, n_init=12,
                         batch_size=4, vectorized=True, seed=0, n_grid=5, output_dir=tmp_path, pop_size=20, n_gen=10)
    res = out["result"]
    assert res.n_evaluations == 20 and np.all(res.X[:, 0] < 0.6)
    assert len(out["maps"]) == 3 and "mass" in out["maps"][0]["values"]
    saved = json.loads((tmp_path / "maps.json").read_text())
    assert len(saved["maps"]) == 3
    assert json.loads((tmp_path / "result.json").read_text())["n_evaluations"] == 20
    assert len(res.predicted["error"]) == len(res.X)


def test_worst_case_function_over_two_missions():
    from surromiss.optimize import WorstCaseFunction, make_spec

    def f(x, case):
        return {"mass": 1.0 + case, "range": 3.0 - case, "width": 0.5 - case, "open": float(case == 0)}

    spec = make_spec(["minimize mass", "maximize range"], ["width >= 0", "open"])
    out = WorstCaseFunction(f, [0, 1], spec)(np.zeros(2))
    assert (out["mass"], out["range"], out["width"], out["open"]) == (2.0, 2.0, -0.5, 0.0)
    assert out["mass[0]"] == 1.0 and out["open[1]"] == 0.0


def test_multi_case_samples_become_worst_case_rows():
    import pandas as pd

    from surromiss.optimize import WorstCaseFunction, make_spec
    from surromiss.optimize.mapping import worst_case_samples

    spec = make_spec(["minimize a", "maximize c"], ["b >= 0"])
    wc = WorstCaseFunction(lambda x, case: {}, [0, 1], spec)
    frame = pd.DataFrame({
        "point": [0, 0, 1, 1, 2], "case": [0, 1, 0, 1, 0], "status": ["ok", "ok", "ok", "failed", "ok"],
        "x": [0.1, 0.1, 0.5, 0.5, 0.9], "a": [1.0, 3.0, 2.0, np.nan, 1.0], "b": [0.5, -0.2, 1.0, np.nan, 1.0],
        "c": [4.0, 6.0, 1.0, np.nan, 1.0]})
    rows = worst_case_samples(frame, wc, ["x"])
    assert list(rows["status"]) == ["ok", "failed", "failed"]  # point 2 lacks case 1
    first = rows.iloc[0]
    assert first["a"] == 3.0 and first["c"] == 4.0 and first["b"] == -0.2  # worst of each
    assert first["a[0]"] == 1.0 and first["a[1]"] == 3.0
