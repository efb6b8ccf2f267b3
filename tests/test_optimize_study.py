"""Static and dynamic studies: budget, verification on the true function, seeds, failures."""

import json

import numpy as np
import pytest

from surromiss.errors import ConfigError
from surromiss.optimize import DynamicStudy, Infill, StaticStudy, run_study
from surromiss.evaluate import Result

FAST = dict(pop_size=20, n_gen=15)


def zdt1(X):
    X = np.atleast_2d(X)
    f1 = X[:, 0]
    g = 1 + 9 * X[:, 1:].mean(axis=1)
    return {"f1": f1, "f2": g * (1 - np.sqrt(f1 / g))}


def zdt1_point(x):
    out = zdt1(np.asarray(x)[None, :])
    return {k: float(v[0]) for k, v in out.items()}


def dtlz2(X):
    X = np.atleast_2d(X)
    g = ((X[:, 2:] - 0.5) ** 2).sum(axis=1)
    a, b = X[:, 0] * np.pi / 2, X[:, 1] * np.pi / 2
    return {"f1": (1 + g) * np.cos(a) * np.cos(b), "f2": (1 + g) * np.cos(a) * np.sin(b),
            "f3": (1 + g) * np.sin(a)}


BOX = (np.zeros(3), np.ones(3))
OBJ = ["minimize f1", "minimize f2"]


@pytest.mark.slow
@pytest.mark.parametrize("budget,batch", [(23, 4), (17, 10)])
def test_budget_is_never_exceeded(budget, batch):
    calls = []

    def f(X):
        calls.append(len(X))
        return zdt1(X)

    res = DynamicStudy(f, BOX, OBJ, budget=budget, n_init=8, batch_size=batch, vectorized=True, seed=0,
                       **FAST).run()
    assert sum(calls) == budget == res.n_evaluations
    assert max(h["n_true_evals"] for h in res.history) == budget


def test_every_returned_point_is_a_true_evaluation():
    res = DynamicStudy(zdt1_point, BOX, OBJ, budget=24, n_init=10, batch_size=7, seed=1, **FAST).run()
    assert len(res.X) >= 3
    F_true = np.column_stack(list(zdt1(res.X).values()))
    assert np.allclose(res.F, F_true)
    for x in res.X:  # each front design is one of the archive rows
        assert np.any(np.all(res.archive.X == x, axis=1))
    # non-dominated among everything evaluated
    A = np.column_stack([res.archive.values["f1"], res.archive.values["f2"]])
    for f in res.F:
        assert not np.any(np.all(A <= f, axis=1) & np.any(A < f, axis=1))
    # prediction + error = true value; trusted means inside the cross-validated band
    assert np.allclose(res.predicted["F"] + res.predicted["error"], res.F)
    assert np.array_equal(res.trusted, np.all(np.abs(res.predicted["error"]) <= res.predicted["band"], axis=1))
    assert set(res.predicted["source"]) <= {"infill", "cv"}


@pytest.mark.slow
def test_results_reproducible_with_a_seed():
    kw = dict(budget=20, n_init=8, batch_size=4, vectorized=True, **FAST)
    a = DynamicStudy(zdt1, BOX, OBJ, seed=3, **kw).run()
    b = DynamicStudy(zdt1, BOX, OBJ, seed=3, **kw).run()
    c = DynamicStudy(zdt1, BOX, OBJ, seed=4, **kw).run()
    assert np.array_equal(a.archive.X, b.archive.X)
    assert np.array_equal(a.X, b.X)
    assert not np.array_equal(a.archive.X, c.archive.X)


def test_hypervolume_improves_over_the_doe_on_zdt1():
    res = DynamicStudy(zdt1, BOX, OBJ, budget=40, n_init=10, batch_size=10, vectorized=True, seed=0,
                       ref_point=[1.1, 10.0], pop_size=40, n_gen=30).run()
    hv = [h["hypervolume"] for h in res.history]
    assert hv == sorted(hv)  # the verified front never loses points
    assert hv[-1] > hv[0] + 0.5
    # ZDT1's front is x2 = x3 = 0: the infill drives those variables down
    assert np.median(res.X[:, 1:]) < 0.1


@pytest.mark.slow
def test_failed_evaluations_are_recorded_and_never_returned():
    def f(x):
        if x[0] > 0.7:
            raise RuntimeError("untrimmable")
        if x[0] < 0.05:
            return {"f1": float("nan"), "f2": 1.0}
        return zdt1_point(x)

    res = DynamicStudy(f, BOX, OBJ, budget=24, n_init=12, batch_size=6, seed=2, **FAST).run()
    failed = res.archive.failed()
    assert failed.any() and res.n_evaluations == 24
    assert np.all(res.X[:, 0] <= 0.7) and np.all(res.X[:, 0] >= 0.05)
    assert res.history[-1]["n_failed"] == int(failed.sum())
    assert any("untrimmable" in e for e in res.archive.errors if e)


@pytest.mark.slow
def test_constraints_and_flags_hold_on_the_returned_front():
    def f(X):
        out = zdt1(X)
        out["margin"] = X[:, 0] - 0.3          # margin >= 0  <=>  x1 >= 0.3
        out["trimmable"] = (X[:, 1] < 0.8).astype(float)
        return out

    res = DynamicStudy(f, BOX, OBJ, ["margin >= 0", "trimmable"], budget=26, n_init=12, batch_size=7,
                       vectorized=True, seed=0, **FAST).run()
    assert len(res.X) and np.all(res.X[:, 0] >= 0.3) and np.all(res.X[:, 1] < 0.8)
    assert np.all(res.G <= 0)


def test_custom_runner_gets_one_batch_per_iteration():
    batches = []

    def runner(f, items):
        batches.append(len(items))
        return [Result(i, value=f(x)) for i, x in enumerate(items)]

    res = DynamicStudy(zdt1_point, BOX, OBJ, budget=20, n_init=10, batch_size=5, runner=runner, seed=0,
                       **FAST).run()
    assert batches == [10, 5, 5] and res.n_evaluations == 20


def test_single_objective_with_trust_region_sqp_refinement():
    def sphere(X):
        return {"f": np.sum((X - 0.3) ** 2, axis=1)}

    study = DynamicStudy(sphere, (np.zeros(2), np.ones(2)), ["minimize f"], budget=24, n_init=8,
                         batch_size=4, vectorized=True, seed=0, **FAST)
    res = study.run()
    assert res.n_evaluations <= 24
    assert res.F[0, 0] < 1e-4
    assert len(study.infill_.refine_steps_) >= 1
    assert any(s.get("accepted") for s in study.infill_.refine_steps_) or res.F[0, 0] < 1e-6


def test_maximize_objective_comes_back_in_its_own_sign():
    def f(X):
        return {"area": 1 - np.sum((X - 0.5) ** 2, axis=1)}

    res = DynamicStudy(f, (np.zeros(2), np.ones(2)), ["maximize area"], budget=16, n_init=8, batch_size=4,
                       vectorized=True, seed=0, refine=False, **FAST).run()
    assert res.F[0, 0] > 0.95 and res.F[0, 0] <= 1.0


def test_static_study_verifies_a_spread_subset(tmp_path):
    res = StaticStudy(zdt1, BOX, OBJ, budget=30, n_verify=6, vectorized=True, seed=0, output_dir=tmp_path,
                      **FAST).run()
    v = res.extra["verification"]
    assert res.n_evaluations == 30 and len(v["X"]) == 6
    assert np.allclose(v["F_true"], np.column_stack(list(zdt1(v["X"]).values())))
    assert np.allclose(v["error"], v["F_true"] - v["F_pred"])
    saved = json.loads((tmp_path / "result.json").read_text())
    assert saved["n_evaluations"] == 30 and len(saved["front"]["X"]) == len(res.X)
    assert json.loads((tmp_path / "history.json").read_text())["history"][0]["n_true_evals"] == 24


def test_history_goes_to_a_repository_when_given():
    class Repo:
        def __init__(self):
            self.saved = {}

        def save_study(self, name, files, meta=None, parents=()):
            self.saved[name] = {f: json.loads(b) for f, b in files.items()}
            self.meta = meta
            return {"id": "id-1"}

    repo = Repo()
    res = run_study(zdt1, BOX, OBJ, budget=14, n_init=10, batch_size=4, vectorized=True, seed=0, repository=repo,
                    name="zdt", **FAST)
    assert repo.saved["zdt"]["result.json"]["n_evaluations"] == 14 == res.n_evaluations
    assert [h["n_true_evals"] for h in repo.saved["zdt"]["history.json"]["history"]] == [10, 14]
    assert repo.meta["n_evaluations"] == 14


def test_history_goes_to_the_real_repository(tmp_path):
    from surromiss.repository import Repository

    repo = Repository(tmp_path / "repo")
    res = run_study(zdt1, BOX, OBJ, budget=12, n_init=10, batch_size=2, vectorized=True, seed=0,
                    repository=repo, name="zdt", **FAST)
    saved = res.extra["saved"]["repository"]
    assert saved["id"] and saved["new"]
    items = [i for i in repo.items("study") if i["name"] == "zdt"]
    assert len(items) == 1


@pytest.mark.parametrize("kw,match", [(dict(budget=0), "budget"), (dict(n_init=50, budget=20), "n_init"),
                                      (dict(batch_size=0), "batch_size"), (dict(kappa=-1.0), "kappa"),
                                      (dict(seed="x"), "seed"), (dict(n_spread=-1), "n_spread")])
def test_bad_settings_raise_config_error(kw, match):
    with pytest.raises(ConfigError, match=match):
        DynamicStudy(zdt1, BOX, OBJ, vectorized=True, **{"budget": 20, **kw}).run()


def test_default_objective_kriging_keeps_every_input_in_the_model():
    # the studies' objective kriging caps the length scales at OBJECTIVE_LENGTH_SCALE_MAX ranges
    # (theta >= 1 / (12 L**2)), the constraint models at 100 ranges (see test_optimize_models)
    from surromiss.optimize.models import OBJECTIVE_LENGTH_SCALE_MAX

    study = DynamicStudy(zdt1, BOX, OBJ, budget=12, batch_size=2, seed=0, vectorized=True, **FAST)
    study.run()
    low = 1.0 / (12.0 * OBJECTIVE_LENGTH_SCALE_MAX ** 2)
    assert OBJECTIVE_LENGTH_SCALE_MAX == 2.0
    for m in study.surrogates_.f_model.estimators_:
        assert m.theta_bounds[0] == pytest.approx(low) and m.warm_start and m.kernel == "matern52"
        assert np.all(m.theta_ >= low * (1 - 1e-9))


def test_study_kriging_length_scale_bound_is_validated():
    from surromiss.optimize.models import study_kriging

    with pytest.raises(ConfigError, match="'length_scale_max' parameter of study_kriging must be a float > 0"):
        study_kriging(length_scale_max=0.0)


def test_reference_directions_are_the_finest_das_dennis_lattice_within_the_cap():
    from surromiss.optimize.indicators import reference_directions

    W = reference_directions(3, 50)  # p = 8: C(10, 2) = 45 <= 50 < C(11, 2) = 55
    assert W.shape == (45, 3)
    np.testing.assert_allclose(W.sum(axis=1), 1.0)
    assert reference_directions(3, 100).shape == (91, 3)


def test_spread_pick_serves_only_uncovered_directions_nearest_first():
    from surromiss.optimize.indicators import spread_pick

    W = np.eye(3) * 0.999 + 0.0005  # three directions near the axes
    front = np.array([[1.0, 0.0, 0.0]])  # covers the first one
    cand = np.array([[0.9, 0.01, 0.0],  # first direction: covered, never picked
                     [0.0, 0.8, 0.0],  # second direction, nearer than the next
                     [0.0, 0.9, -0.05],  # second direction too, a trade-off with the one before
                     [0.0, 0.0, 1.2]])  # third direction
    assert spread_pick(cand, front, W, 5) == [1, 3]  # one per uncovered direction
    assert spread_pick(cand, front, W, 1) == [1]
    assert spread_pick(cand, front, W, 5, weights=np.array([1, 0.1, 1, 1])) == [2, 3]
    # a candidate dominated by the front is never picked
    assert spread_pick(np.array([[1.0, 0.0, 0.1]]), front, W, 1) == []
    # nor one dominated by another candidate: it is short of the predicted front
    dominated = np.array([[0.0, 0.8, 0.0], [0.0, 0.9, 0.0]])
    assert spread_pick(dominated, front, W, 5, weights=np.array([0.01, 1.0])) == [0]  # weights favour 1
    assert spread_pick(dominated, front, W, 5) == [0]


def test_objective_floors_need_several_distinct_designs_at_the_minimum():
    from surromiss.optimize.indicators import objective_floors

    X = np.array([[0.0, 0.1], [0.0, 0.5], [0.0, 0.9], [0.5, 0.5], [0.0, 0.5]])
    F = np.column_stack([[0.0, 0.0, 0.0, 0.3, 0.0],  # three distinct designs at 0: a floor
                         [0.2, 0.1, 0.1, 0.5, 0.1],  # the minimum 0.1 at two distinct designs only
                         [np.nan, 1.0, 2.0, 3.0, np.nan]])  # NaN rows are ignored
    floors = objective_floors(F, X)
    assert floors[0] == 0.0
    assert floors[1] == -np.inf
    assert floors[2] == -np.inf
    assert objective_floors(F, X, k=2)[1] == 0.1


@pytest.mark.slow
def test_three_objective_study_spreads_its_picks_over_reference_directions():
    obj = ["minimize f1", "minimize f2", "minimize f3"]
    default = DynamicStudy(dtlz2, (np.zeros(4), np.ones(4)), obj, budget=12, n_init=10, vectorized=True, seed=0,
                           **FAST)
    default.run()
    assert default.infill_.n_spread_ == 0 and default.infill_.n_exploit_ == 5  # measured best on DTLZ2: all by the means
    st = DynamicStudy(dtlz2, (np.zeros(4), np.ones(4)), obj, budget=30, n_init=10, batch_size=10, n_spread=5,
                      vectorized=True, seed=0, **FAST)
    res = st.run()
    # last pick: 20 evaluations made + 5 to spread, so at most 12 directions: p = 3 gives C(5, 2) = 10
    assert st.infill_.n_spread_ == 5 and st.infill_.ref_dirs_.shape == (10, 3)
    assert res.n_evaluations == 30
    F = np.column_stack([st.archive_.values[k] for k in ("f1", "f2", "f3")])
    assert np.all(np.linalg.norm(F, axis=1) >= 1 - 1e-12)  # DTLZ2 never goes below the unit sphere
    two = DynamicStudy(zdt1, BOX, OBJ, budget=12, n_init=8, vectorized=True, seed=0, **FAST)
    two.run()
    assert two.infill_.n_spread_ == 0 and not hasattr(two.infill_, "ref_dirs_")


@pytest.mark.slow
def test_a_larger_budget_does_not_change_the_first_evaluations():
    obj = ["minimize f1", "minimize f2", "minimize f3"]
    runs = [DynamicStudy(dtlz2, (np.zeros(4), np.ones(4)), obj, budget=b, n_init=10, n_spread=2, vectorized=True,
                         seed=3,
                         **FAST) for b in (20, 30)]
    for st in runs:
        st.run()
    np.testing.assert_array_equal(runs[0].archive_.X, runs[1].archive_.X[:20])


# ---- the parts of a study: problem, infill, termination, storage, runner ---------------------------
from surromiss.evaluate import ProcessRunner, SerialRunner  # noqa: E402
from surromiss.optimize import (ExpensiveFunction, Infill, InfillStrategy, StaticInfill, StudyProblem,  # noqa: E402
                                StudyStorage, Termination)
from surromiss.optimize.spec import DesignSpace  # noqa: E402


class CornerInfill(InfillStrategy):
    """A user's strategy: the corners x = (t, 0, 0), t on a fixed grid, asks ``2 q`` (too many)."""

    def setup(self, study):
        super().setup(study)
        self.asked_ = []

    def propose(self, study, iteration, q):
        t = (np.arange(2 * q) + 0.5 + iteration * 2 * q) / 60.0 % 1.0
        U = np.column_stack([t, np.zeros((2 * q, study.space_.n_var - 1))])
        self.asked_.append(len(U))
        p = study.surrogates_.predict(U)
        return U, (p["F"], p["F_std"])


def test_a_user_written_infill_plugs_in_and_the_budget_still_caps_it():
    problem = StudyProblem(zdt1, BOX, OBJ, vectorized=True)
    study = DynamicStudy(problem, infill=CornerInfill(batch_size=3), termination=Termination(17), n_init=8, seed=0)
    res = study.run()
    assert res.n_evaluations == 17 == len(study.archive_)
    assert study.infill_.asked_ == [6, 6, 6]  # q = 3 each time: the first 3 of the 6 are evaluated
    infill = np.array(study.archive_.source) == "infill"
    assert infill.sum() == 9
    X = study.archive_.X[infill]
    np.testing.assert_array_equal(X[:, 1:], 0.0)  # only the strategy's designs were evaluated
    np.testing.assert_allclose(X[:3, 0], (np.arange(3) + 0.5 + 6) / 60.0)
    np.testing.assert_allclose(X[3:6, 0], (np.arange(3) + 0.5 + 12) / 60.0)
    # on x2 = x3 = 0 ZDT1 is on its true front f2 = 1 - sqrt(f1)
    F = np.column_stack([study.archive_.values["f1"], study.archive_.values["f2"]])[infill]
    np.testing.assert_allclose(F[:, 1], 1 - np.sqrt(F[:, 0]))


class StopAt(Termination):
    def __init__(self, budget, at):
        super().__init__(budget)
        self.at = at

    def stop_reason(self, history):
        return "enough" if history[-1]["n_true_evals"] >= self.at else None


def test_a_custom_termination_stops_the_study_and_is_recorded():
    res = DynamicStudy(zdt1, BOX, OBJ, termination=StopAt(40, 14), n_init=10, batch_size=2, vectorized=True,
                       seed=0, **FAST).run()
    assert res.extra["stop_reason"] == "enough"
    assert res.n_evaluations == 14 and [h["n_true_evals"] for h in res.history] == [10, 12, 14]


def test_hypervolume_stagnation_stops_when_the_gain_is_below_the_tolerance():
    hist = [{"hypervolume": 1.0}, {"hypervolume": 1.5}, {"hypervolume": 1.5004}]
    t = Termination(100, hv_patience=1, hv_rtol=1e-3)
    assert t.stop_reason(hist[:2]) is None  # +50 %
    assert t.stop_reason(hist) == "hv_stagnation"  # +0.027 % of 1.5
    assert Termination(100, hv_patience=2).stop_reason(hist) is None  # +50 % over the last two
    res = DynamicStudy(zdt1, BOX, OBJ, termination=Termination(40, hv_patience=1, hv_rtol=1e9), n_init=10,
                       batch_size=2, vectorized=True, seed=0, **FAST).run()
    assert res.extra["stop_reason"] == "hv_stagnation" and res.n_evaluations == 12
    res = DynamicStudy(zdt1, BOX, OBJ, budget=40, tol=1e9, n_init=10, batch_size=2, vectorized=True, seed=0,
                       **FAST).run()  # any verified infill error is below 1e9
    assert res.extra["stop_reason"] == "tol" and res.n_evaluations == 12
    with pytest.raises(ConfigError, match="'hv_patience' parameter of DynamicStudy must be an int >= 1"):
        DynamicStudy(zdt1, BOX, OBJ, termination=Termination(20, hv_patience=0), vectorized=True).run()


def test_the_composed_study_is_the_convenience_study():
    kw = dict(n_init=8, seed=5, ref_point=[1.1, 10.0])
    a = DynamicStudy(zdt1, BOX, OBJ, budget=16, batch_size=4, vectorized=True, pop_size=20, n_gen=15, **kw).run()
    b = DynamicStudy(StudyProblem(zdt1, BOX, OBJ, vectorized=True), infill=Infill(batch_size=4, pop_size=20, n_gen=15),
                     termination=Termination(16), **kw).run()
    np.testing.assert_array_equal(a.archive.X, b.archive.X)
    np.testing.assert_array_equal(a.F, b.F)
    assert [h["hypervolume"] for h in a.history] == [h["hypervolume"] for h in b.history]
    s1 = StaticStudy(zdt1, BOX, OBJ, budget=20, n_verify=5, vectorized=True, seed=1, **FAST).run()
    s2 = StaticStudy(StudyProblem(zdt1, BOX, OBJ, vectorized=True), infill=StaticInfill(n_verify=5, **FAST),
                     budget=20, seed=1).run()
    np.testing.assert_array_equal(s1.archive.X, s2.archive.X)
    assert len(s2.extra["verification"]["X"]) == 5


def test_a_custom_storage_receives_the_result(tmp_path):
    class Keep:
        def save(self, result, name):
            self.got = (name, result.n_evaluations)
            return {}

    keep = Keep()
    DynamicStudy(zdt1, BOX, OBJ, budget=12, n_init=10, vectorized=True, seed=0, storage=keep, name="k",
                 **FAST).run()
    assert keep.got == ("k", 12)
    StaticStudy(zdt1, BOX, OBJ, budget=12, n_verify=2, vectorized=True, seed=0,
                storage=StudyStorage(output_dir=tmp_path), **FAST).run()
    assert json.loads((tmp_path / "result.json").read_text())["n_evaluations"] == 12


@pytest.mark.parametrize("kw,match", [
    (dict(infill=Infill(), batch_size=3), "got 'infill' and also batch_size"),
    (dict(termination=Termination(20), budget=30), "got 'termination' and also budget"),
    (dict(storage=StudyStorage(), output_dir="x", budget=20), "got 'storage' and also output_dir"),
    (dict(batch_sise=3), "unknown keyword.*batch_sise.*batch_size"),
    (dict(n_verify=3), "unknown keyword.*n_verify"),
    (dict(g_kappa=-1.0, budget=20), "'g_kappa' parameter of Infill must be a finite float >= 0"),
    (dict(kappa=float("inf"), budget=20), "'kappa' parameter of Infill must be a finite float >= 0, got inf"),
    (dict(seed=-1, budget=20), "'seed' parameter of DynamicStudy must be an int >= 0"),
    (dict(pop_size=2, budget=20), "'pop_size' parameter of Infill must be an int >= 4"),
    (dict(), "DynamicStudy needs a budget of true evaluations: give 'budget'"),
    (dict(tol=0.1), "DynamicStudy needs a budget of true evaluations")])
def test_conflicting_or_unknown_part_settings_raise_config_error(kw, match):
    with pytest.raises(ConfigError, match=match):
        DynamicStudy(zdt1, BOX, OBJ, vectorized=True, **kw).run()


def test_a_problem_object_takes_no_problem_keywords():
    with pytest.raises(ConfigError, match="got a StudyProblem and also"):
        DynamicStudy(StudyProblem(zdt1, BOX, OBJ), vectorized=True)
    with pytest.raises(ConfigError, match="needs the objectives"):
        DynamicStudy(zdt1, BOX)


def test_static_study_rejects_dynamic_infill_settings():
    with pytest.raises(ConfigError, match="unknown keyword.*batch_size.*n_verify"):
        StaticStudy(zdt1, BOX, OBJ, batch_size=4)
    with pytest.raises(ConfigError, match="StaticStudy has no 'tol'"):
        StaticStudy(zdt1, BOX, OBJ, tol=0.1)
    with pytest.raises(ConfigError, match="StaticStudy needs a budget of true evaluations"):
        StaticStudy(zdt1, BOX, OBJ, n_verify=4)
    with pytest.raises(TypeError, match="budget"):
        Termination()


def raise_above(x):
    if x[0] > 0.5:
        raise ValueError("too far")
    return zdt1_point(x)


@pytest.mark.parametrize("vectorized", [False, True])
def test_the_true_function_runs_through_any_evaluate_runner(vectorized):
    space = DesignSpace.from_bounds(np.zeros(3), np.ones(3))
    X = np.random.default_rng(0).random((7, 3))
    f = zdt1 if vectorized else raise_above
    with ProcessRunner(n_workers=2) as runner:
        v_proc, e_proc = ExpensiveFunction(f, space, vectorized=vectorized, runner=runner)(X)
    v_ser, e_ser = ExpensiveFunction(f, space, vectorized=vectorized, runner=SerialRunner())(X)
    assert e_proc == e_ser
    for k, v in zdt1(X).items():
        ok = np.ones(7, bool) if vectorized else X[:, 0] <= 0.5
        np.testing.assert_allclose(v_proc[k][ok], v[ok], rtol=0, atol=0)
        np.testing.assert_array_equal(v_proc[k], v_ser[k])
        assert np.isnan(v_proc[k][~ok]).all()
    if not vectorized:
        assert e_ser[int(np.argmax(X[:, 0]))] == "ValueError: too far"


def test_a_failing_vectorised_call_fails_every_row_with_the_library_error():
    def boom(X):
        raise RuntimeError("solver diverged")

    space = DesignSpace.from_bounds(np.zeros(2), np.ones(2))
    values, errors = ExpensiveFunction(boom, space, vectorized=True)(np.full((3, 2), 0.5))
    assert values == {} and errors == ["RuntimeError: solver diverged"] * 3
    with pytest.raises(ConfigError, match="runner must be a surromiss.evaluate runner"):
        ExpensiveFunction(zdt1, space, runner="processes")


def test_a_study_through_processes_is_the_study_in_series():
    kw = dict(budget=14, n_init=8, batch_size=3, seed=2, **FAST)
    with ProcessRunner(n_workers=2) as runner:
        a = DynamicStudy(raise_above, BOX, OBJ, runner=runner, **kw).run()
    b = DynamicStudy(raise_above, BOX, OBJ, runner=SerialRunner(), **kw).run()
    np.testing.assert_array_equal(a.archive.X, b.archive.X)
    assert a.archive.errors == b.archive.errors and any(a.archive.errors)
    np.testing.assert_array_equal(a.F, b.F)


def test_a_nan_output_is_a_failed_evaluation_like_an_exception():
    calls = []

    def f(x):
        calls.append(x)
        if x[0] > 0.8:
            raise RuntimeError("untrimmable")
        out = zdt1_point(x)
        if x[0] < 0.2:
            out["f2"] = float("nan")
        return out

    study = DynamicStudy(f, BOX, OBJ, budget=12, n_init=10, batch_size=2, seed=3, **FAST)
    res = study.run()
    X, errors = study.archive_.X, study.archive_.errors
    raised, nan = X[:, 0] > 0.8, X[:, 0] < 0.2
    assert raised.any() and nan.any() and len(calls) == 12
    np.testing.assert_array_equal(study.archive_.failed(), raised | nan)
    assert all(e == "output 'f2' is nan" for e, bad in zip(errors, nan) if bad)
    assert res.history[0]["n_failed"] == int((raised | nan)[:10].sum())
    assert res.history[-1]["n_failed"] == int((raised | nan).sum())
    assert np.all(res.X[:, 0] >= 0.2)  # a failed design is never on the front


def test_an_unknown_output_is_refused_before_any_true_evaluation():
    calls = []

    def f(X):
        calls.append(len(X))
        return zdt1(X)

    f.output_names = ("f1", "f2")
    for objectives, constraints, bad in ((["minimize f1", "minimize f3"], (), "objective 'f3' is not computed by the function (in 'minimize f3')"),
                                         (OBJ, ["g1 <= 0"], "constraint 'g1' is not computed by the function (in 'g1 <= 0')")):
        with pytest.raises(ConfigError, match=r"is not computed by the function \(in '.*'\); the outputs it computes are: "
                                              r"f1, f2\.") as err:
            DynamicStudy(f, BOX, objectives, constraints, budget=12, vectorized=True, seed=0).run()
        assert bad in str(err.value)
        with pytest.raises(ConfigError, match="objective 'f3'|constraint 'g1'"):
            DynamicStudy(zdt1, BOX, objectives, constraints, budget=12, vectorized=True, seed=0,
                         outputs=["f1", "f2"]).run()
    assert calls == []
    # undeclared outputs: refused at the first evaluations that return, before any surrogate is fitted
    with pytest.raises(ConfigError, match="objective 'f3' .* the outputs its evaluations returned are: f1, f2"):
        DynamicStudy(zdt1, BOX, ["minimize f1", "minimize f3"],
                     budget=12, n_init=10, vectorized=True, seed=0).run()


@pytest.mark.parametrize("study_cls", [DynamicStudy, StaticStudy])
@pytest.mark.parametrize("ref", [[1.1, float("nan")], [1.1, float("inf")], [1.1], [1.0, 2.0, 3.0], "1.1 10",
                                 ["a", 1.0], {"f1": 1.1}])
def test_a_bad_reference_point_is_refused_before_any_true_evaluation(study_cls, ref):
    calls = []

    def f(X):
        calls.append(len(X))
        return zdt1(X)

    with pytest.raises(ConfigError, match=rf"The 'ref_point' parameter of {study_cls.__name__} must be 2 finite "
                                          r"numbers \(one per objective, in its own units and sense\), got "):
        study_cls(f, BOX, OBJ, budget=12, vectorized=True, seed=0, ref_point=ref).run()
    assert calls == []


def test_the_reference_point_is_the_runs_own():
    study = DynamicStudy(zdt1, BOX, ["minimize f1", "maximize f2"], budget=14, n_init=10, vectorized=True, seed=0,
                         **FAST)
    study.run()
    F = np.column_stack([study.archive_.values["f1"], -study.archive_.values["f2"]])[:10]  # minimised sign
    own = F.max(axis=0) + 0.1 * np.ptp(F, axis=0)  # of the first verified front: the initial sample's
    assert np.allclose(study.ref_point_, own, rtol=1e-12)
    study.ref_point = [2.0, -20.0]  # the user's, in the objectives' own sense: f2 is maximised
    study.run()
    assert study.ref_point_.tolist() == [2.0, 20.0]
    study.ref_point = None  # the next run's is its own again, not the last run's
    study.run()
    assert np.allclose(study.ref_point_, own, rtol=1e-12)


@pytest.mark.parametrize("d,budget,expected", [(30, 100, 25), (10, 100, 22), (3, 100, 25), (6, 100, 25),
                                               (9, 100, 25), (30, 20, 10), (30, 400, 100), (30, 200, 50),
                                               (6, 8, 8), (3, 40, 10)])
def test_the_default_initial_sample_is_sized_for_the_budget_and_the_dimension(d, budget, expected):
    study = DynamicStudy(zdt1, (np.zeros(d), np.ones(d)), OBJ, budget=budget, vectorized=True, seed=0)
    study._setup()
    quarter = max(10, budget // 4)
    assert study.n_init_ == expected == min(quarter if 2 * d + 2 <= budget // 5 else max(2 * d + 2, 10), quarter,
                                            budget)


def test_the_lower_bound_factor_falls_with_the_iterations_not_with_the_budget():
    inf = Infill(kappa=2.0, kappa_decay=4.0)
    assert inf.kappa_at(1) == 2.0 and inf.kappa_at(13) == pytest.approx(1.0)
    assert inf.kappa_at(5) == pytest.approx(2.0 / np.sqrt(2.0))
    assert Infill(kappa=1.5, kappa_decay=0.0).kappa_at(40) == 1.5


def test_the_diverse_pick_goes_far_from_the_samples_and_the_front_among_the_promising():
    inf = Infill(min_dist=1e-3)
    U_all = np.array([[0.1, 0.1], [0.2, 0.2]])
    front_n = np.array([[0.0, 1.0], [1.0, 0.0]])
    U_cand = np.array([[0.9, 0.9],    # far in design space, mean far from the front, promising: the pick
                       [0.95, 0.95],  # farther still, but improbably feasible
                       [0.85, 0.1],   # far, but its lower bound is dominated by the front
                       [0.21, 0.2]])  # promising, next to a sample
    mu_n = np.array([[0.3, 0.3], [0.2, 0.2], [1.5, 1.5], [0.4, 0.3]])
    lcb_n = mu_n - np.array([[0.1, 0.1], [0.1, 0.1], [0.2, 0.2], [0.1, 0.1]])
    pof = np.array([0.9, 0.2, 0.9, 0.9])
    assert inf._diverse_picks(mu_n, lcb_n, pof, U_cand, U_all, front_n, [], 1) == [0]
    # the next one is scored against the first pick too; with 0 already picked, 3 is what is left
    assert inf._diverse_picks(mu_n, lcb_n, pof, U_cand, U_all, front_n, [0], 2) == [3]


def test_exploration_stops_while_the_last_two_batches_were_predicted_within_the_tolerance():
    inf = Infill(explore_tol=0.01)
    doe = {"iteration": 0, "n_true_evals": 22}
    batch = lambda it, err: {"iteration": it, "infill_rel_error_mean": err}  # noqa: E731
    assert inf.exploring([]) and inf.exploring([doe])  # nothing measured yet: explore
    assert not inf.exploring([doe, batch(1, 0.005)])  # the first batch predicted well: exploit
    assert inf.exploring([doe, batch(1, 0.05), batch(2, 0.005)])  # one good batch after a poor one
    assert not inf.exploring([doe, batch(1, 0.05), batch(2, 0.005), batch(3, 0.009)])
    assert inf.exploring([doe, batch(1, 0.005), batch(2, 0.009), batch(3, 0.011)])  # a miss: explore again
    assert inf.exploring([doe, batch(1, None), batch(2, 0.2)])
    assert Infill(explore_tol=0.0).exploring([doe, batch(1, 1e-9), batch(2, 1e-9)])
    assert Infill().explore_tol == 0.01
    # with the verified front's extent: the absolute errors over it (0.02 / 4 and 0.02 / 1: 0.0125)
    absolute = [doe, {"iteration": 1, "infill_abs_error": [0.02, 0.02], "infill_rel_error_mean": 0.001}]
    assert inf.batch_error(absolute, np.array([4.0, 1.0])) == pytest.approx(0.0125)
    assert inf.exploring(absolute, np.array([4.0, 1.0])) and not inf.exploring(absolute)


def test_the_lower_bound_picks_are_given_up_after_lcb_patience_misses_of_the_front():
    from types import SimpleNamespace

    from surromiss.optimize import Archive, make_spec

    archive = Archive(2)
    study = SimpleNamespace(spec_=make_spec(OBJ), archive_=archive, space_=SimpleNamespace(n_var=2),
                            unit_X=lambda: archive.X)
    inf = Infill(lcb_patience=2)
    inf.setup(SimpleNamespace(spec_=make_spec(OBJ), space_=SimpleNamespace(n_var=2), budget_=50, n_init_=10))
    archive.add(np.array([[0.0, 0.0], [1.0, 0.0]]), {"f1": [0.0, 1.0], "f2": [1.0, 0.0]}, [None, None], "init", 0)

    def batch(x, f):  # one lower-bound pick at design x, evaluated to objectives f
        inf._lcb_pending = np.array([x])
        archive.add(np.array([x]), {"f1": [f[0]], "f2": [f[1]]}, [None], "infill", 1)
        return inf.lcb_spent(study)

    assert not batch([0.5, 0.5], [0.4, 0.4])  # on the front: a hit
    assert not batch([0.6, 0.6], [2.0, 2.0])  # a miss, one of two
    assert not batch([0.7, 0.7], [0.3, 0.3])  # a hit (and it dominates the first)
    assert not batch([0.8, 0.8], [1.5, 1.5])
    assert batch([0.9, 0.9], [0.35, 0.5])  # dominated by the third: the last two missed
    assert inf.lcb_hits_ == [True, False, True, False, False]
    assert inf.lcb_spent(study)  # nothing pending: the decision stays
    # an infeasible pick (here a failed one) is not a miss: it resets the count
    inf2 = Infill(lcb_patience=2)
    inf2.setup(SimpleNamespace(spec_=make_spec(OBJ), space_=SimpleNamespace(n_var=2), budget_=50, n_init_=10))
    inf2.lcb_hits_ = [False]
    inf2._lcb_pending = np.array([[0.55, 0.55]])
    archive.add(np.array([[0.55, 0.55]]), {"f1": [np.nan], "f2": [np.nan]}, ["boom"], "infill", 2)
    assert not inf2.lcb_spent(study) and inf2.lcb_hits_ == [False, True]
    off = Infill()
    off.setup(SimpleNamespace(spec_=make_spec(OBJ), space_=SimpleNamespace(n_var=2), budget_=50, n_init_=10))
    assert off.lcb_patience_ == 2 and Infill(lcb_patience=0).lcb_patience == 0
    off = Infill(lcb_patience=0)
    off.setup(SimpleNamespace(spec_=make_spec(OBJ), space_=SimpleNamespace(n_var=2), budget_=50, n_init_=10))
    assert not off.lcb_spent(study) and off.lcb_hits_ == []
    with pytest.raises(ConfigError, match="lcb_patience"):
        Infill(lcb_patience=-1).setup(SimpleNamespace(spec_=make_spec(OBJ), space_=SimpleNamespace(n_var=2)))


def test_the_front_span_is_the_verified_fronts_extent_else_the_range_seen():
    F = np.array([[0.0, 1.0], [1.0, 0.0], [0.5, 2.0], [5.0, 7.0]])
    valid = np.array([True, True, True, False])
    assert Infill.front_span(F, valid).tolist() == [1.0, 1.0]  # the front is the first two
    assert Infill.front_span(F, np.array([True, False, False, False])).tolist() == [5.0, 7.0]  # one point
    assert Infill.front_span(F, np.zeros(4, dtype=bool)).tolist() == [5.0, 7.0]


@pytest.mark.slow
def test_an_accurate_surrogate_stops_the_exploring_picks():
    # ZDT1 in 4 variables: smooth, the batches' errors over the front's extent fall from 0.11 to
    # 0.014 in 30 evaluations; below 3 % the last two batches go to the means
    study = DynamicStudy(zdt1, (np.zeros(4), np.ones(4)), OBJ, budget=40, vectorized=True, seed=0,
                         explore_tol=0.03)
    study.run()
    explored = study.infill_.explored_
    assert explored[0] == (True, None) and [flag for flag, _ in explored[-2:]] == [False, False]
    assert explored[1][1] > 0.1
    for flag, err in explored[1:]:
        assert flag == (err > 0.03)


class _Spent:
    def __init__(self, spent, budget):
        self._spent, self.budget_ = spent, budget

    def spent(self):
        return self._spent


def test_the_last_share_of_the_budget_only_exploits():
    inf = Infill(exploit_share=0.25)
    # budget 100: from 75 evaluations on; budget 30: from 30 - round(7.5) = 22 on
    assert [inf.exploiting_late(_Spent(s, 100)) for s in (0, 74, 75, 99)] == [False, False, True, True]
    assert [inf.exploiting_late(_Spent(s, 30)) for s in (21, 22)] == [False, True]
    assert not Infill(exploit_share=0.0).exploiting_late(_Spent(99, 100))


def _two_valleys(X):
    X = np.atleast_2d(X)
    return {"f1": X[:, 0] ** 2 + np.abs(X[:, 1]), "f2": (X[:, 0] - 0.5) ** 2 + np.abs(X[:, 1])}


@pytest.mark.parametrize("share", [1.5, -0.1, "half", float("nan"), True])
def test_a_bad_exploit_share_raises_config_error(share):
    space = DesignSpace(("x0", "x1"), (0.0, -1.0), (1.0, 1.0))
    with pytest.raises(ConfigError, match=r"'exploit_share' parameter of Infill must be a float in \[0, 1\], got "):
        DynamicStudy(_two_valleys, space, ["minimize f1", "minimize f2"], budget=20, vectorized=True, seed=0,
                     exploit_share=share).run()


def _probe_setup(stall_tol=1e-3, probe_patience=2, constraints=("g1 <= 0",)):
    from types import SimpleNamespace

    from surromiss.optimize import Archive, make_spec

    spec = make_spec(OBJ, list(constraints))
    archive = Archive(2)
    study = SimpleNamespace(spec_=spec, archive_=archive, space_=SimpleNamespace(n_var=2), budget_=50, n_init_=2,
                            unit_X=lambda: archive.X)
    inf = Infill(batch_size=1, stall_tol=stall_tol, probe_patience=probe_patience)
    inf.setup(study)
    return inf, study, archive


def _add(archive, x, f, g):
    archive.add(np.array([x]), {"f1": [f[0]], "f2": [f[1]], "g1": [g]}, [None], "infill", len(archive))


def _arrays(study):
    from surromiss.optimize.problems import archive_arrays

    F, _, valid, _ = archive_arrays(study.spec_, study.archive_)
    return F, valid


def test_the_front_stalls_when_the_last_two_batches_add_at_most_stall_tol_of_its_hypervolume():
    inf, study, archive = _probe_setup()
    for x, f in (([0.0, 0.0], [0.0, 1.0]), ([1.0, 0.0], [1.0, 0.0])):  # the initial sample
        _add(archive, x, f, -1.0)
    assert not inf.stalled(study, *_arrays(study))  # two batches would reach into the initial sample
    _add(archive, [0.5, 0.5], [0.5, 0.5], -1.0)
    _add(archive, [0.6, 0.6], [2.0, 2.0], 1.0)  # infeasible: the box is now [0, 2]^2
    # normalised by 2, reference 1.1: the first two points dominate 2 (1.1 x 0.6) - 0.6^2 = 0.96,
    # (0.25, 0.25) adds the square 0.25^2: a gain of 0.0625 / 1.0225 = 0.061 of the front's
    assert not inf.stalled(study, *_arrays(study))
    loose, study2, archive2 = _probe_setup(stall_tol=0.062)
    tight, study3, archive3 = _probe_setup(stall_tol=0.061)
    for a in (archive2, archive3):
        for x, f, g in (([0.0, 0.0], [0.0, 1.0], -1.0), ([1.0, 0.0], [1.0, 0.0], -1.0),
                        ([0.5, 0.5], [0.5, 0.5], -1.0), ([0.6, 0.6], [2.0, 2.0], 1.0)):
            _add(a, x, f, g)
    assert loose.stalled(study2, *_arrays(study2)) and not tight.stalled(study3, *_arrays(study3))
    _add(archive, [0.7, 0.7], [0.6, 0.6], -1.0)  # dominated
    _add(archive, [0.8, 0.8], [3.0, -1.0], 1.0)  # infeasible
    assert inf.stalled(study, *_arrays(study))  # the last two added nothing


def test_probes_come_with_constraints_and_a_stalled_front_and_are_given_up_after_probe_patience_infeasible():
    inf, study, archive = _probe_setup(probe_patience=2)
    for x, f in (([0.0, 0.0], [0.0, 1.0]), ([1.0, 0.0], [1.0, 0.0]), ([0.5, 0.5], [0.5, 0.5])):
        _add(archive, x, f, -1.0)
    _add(archive, [0.6, 0.6], [0.6, 0.7], -1.0)
    assert not inf.probing(study, *_arrays(study))  # (0.5, 0.5) is one of the last two batches
    _add(archive, [0.65, 0.6], [0.7, 0.7], -1.0)  # dominated: the last two batches (2 points) add nothing
    assert inf.probing(study, *_arrays(study))

    def probe(x, g):  # a probe at x, evaluated feasible (g <= 0) or not; the front stays stalled
        inf._probe_pending = np.array([x])
        _add(archive, x, [0.8, 0.8], g)
        _add(archive, [x[0], 0.9], [0.9, 0.9], -1.0)
        return inf.probing(study, *_arrays(study))

    assert probe([0.1, 0.1], 1.0)  # infeasible, one of two
    assert probe([0.2, 0.2], -1.0)  # feasible: a hit
    assert probe([0.3, 0.3], 1.0)
    assert not probe([0.4, 0.4], 2.0)  # the last two infeasible: given up
    assert inf.probe_hits_ == [False, True, False, False]
    never, study2, archive2 = _probe_setup(probe_patience=0)
    never.probe_hits_ = [False] * 5
    for x, f in (([0.0, 0.0], [0.0, 1.0]), ([1.0, 0.0], [1.0, 0.0]), ([0.5, 0.5], [0.5, 0.5]), ([0.6, 0.6], [0.7, 0.7]),
                 ([0.65, 0.6], [0.7, 0.8])):
        _add(archive2, x, f, -1.0)
    assert never.probing(study2, *_arrays(study2))
    off, study3, archive3 = _probe_setup(stall_tol=None)
    for x, f in (([0.0, 0.0], [0.0, 1.0]), ([1.0, 0.0], [1.0, 0.0]), ([0.5, 0.5], [0.5, 0.5]), ([0.6, 0.6], [0.7, 0.7]),
                 ([0.65, 0.6], [0.7, 0.8])):
        _add(archive3, x, f, -1.0)
    assert off.stall_tol_ is None and not off.probing(study3, *_arrays(study3))


def test_an_unconstrained_study_never_probes():
    from types import SimpleNamespace

    from surromiss.optimize import Archive, make_spec

    archive = Archive(2)
    study = SimpleNamespace(spec_=make_spec(OBJ), archive_=archive, space_=SimpleNamespace(n_var=2), budget_=50,
                            n_init_=2, unit_X=lambda: archive.X)
    inf = Infill(batch_size=1)
    inf.setup(study)
    for i, f in enumerate(([0.0, 1.0], [1.0, 0.0], [0.5, 0.5], [0.7, 0.7], [0.6, 0.8])):
        archive.add(np.array([[i / 4, 0.0]]), {"f1": [f[0]], "f2": [f[1]]}, [None], "init", 0)
    F, valid = _arrays(study)
    assert inf.stalled(study, F, valid) and not inf.probing(study, F, valid)


@pytest.mark.parametrize("key, value", [("stall_tol", -0.1), ("stall_tol", "small"), ("probe_patience", -1),
                                        ("probe_patience", 1.5)])
def test_bad_probe_settings_raise_config_error(key, value):
    space = DesignSpace(("x0", "x1"), (0.0, -1.0), (1.0, 1.0))
    with pytest.raises(ConfigError, match=f"'{key}' parameter of Infill"):
        DynamicStudy(_two_valleys, space, ["minimize f1", "minimize f2"], budget=20, vectorized=True, seed=0,
                     **{key: value}).run()


@pytest.mark.slow
def test_a_probe_opens_the_feasible_pieces_a_confident_constraint_model_calls_infeasible():
    # C2-DTLZ2 (6 variables, 2 objectives), seed 5: the constraint model learns feasibility only
    # near x0 = 0.87 - 1 (f1 < 0.2, one of the front's three pieces) and predicts the rest of the
    # front infeasible at 3 standard deviations; without probes all 75 infill points stay on that
    # piece (hypervolume ratio 0.34, bench_sbo.py), a feasible probe opens the others (0.975)
    from pymoo.problems import get_problem

    p = get_problem("c2dtlz2", n_var=6, n_obj=2)

    def f(X):
        F, G = p.evaluate(X, return_values_of=["F", "G"])
        return {"f1": F[:, 0], "f2": F[:, 1], "g1": G[:, 0]}

    study = DynamicStudy(f, (p.xl, p.xu), OBJ, ["g1 <= 0"], budget=100, vectorized=True, seed=5)
    res = study.run()
    assert sum(study.infill_.probed_) >= 1  # (a hit is recorded only at the next stall)
    F = np.asarray(res.F)
    # the three pieces of the front (f1 ranges from the closed form, benchmarks/sbo_problems.py)
    assert (F[:, 0] < 0.2).any() and ((F[:, 0] > 0.55) & (F[:, 0] < 0.84)).any() and (F[:, 0] > 0.97).any()
    assert np.all(F[:, 0] ** 2 + F[:, 1] ** 2 > 0.99)  # on or beyond the unit sphere
