"""Same seed, same study: the MDA is a pure function of the design, whichever worker evaluates it,
and every random draw of a study (its surrogates' restarts included) comes from its seed."""

import math
import pickle
from pathlib import Path

import numpy as np
import pytest

import surromiss
from surromiss.evaluate import ProcessRunner
from surromiss.mda import build_available_mda
from surromiss.optimize import DynamicStudy
from surromiss.surrogates import Kriging, cross_validate_models

ROOT = Path(__file__).resolve().parents[1]
HORUS = ROOT / "examples" / "horus2b.toml"
GOALS = dict(objectives=["maximize footprint_area", "maximize corridor_mean_width"],
             constraints=["corridor_min_width >= 0"])


def _untimed(values):
    return {k: v for k, v in values.items() if not k.startswith("time.")}


def _horus():
    spec = surromiss.load_mission(HORUS)
    mda, _ = build_available_mda(spec)
    return spec, mda.as_function()


def _designs(space, n, seed):
    X = space.from_unit(np.random.default_rng(seed).random((n, space.n_var)))
    return [{name: float(v) for name, v in zip(space.names, x)} for x in X]


@pytest.mark.slow
def test_a_design_gives_the_same_record_in_a_fresh_mda_and_after_other_designs():
    spec, f = _horus()
    designs = _designs(spec.design_space, 3, seed=1)
    target = designs[0]
    fresh = _untimed(pickle.loads(pickle.dumps(f))(target))
    used = pickle.loads(pickle.dumps(f))
    for d in designs[1:]:
        used(d)
    used.mda._cache.clear()  # computed again, not read from the record cache
    np.testing.assert_equal(_untimed(used(target)), fresh)  # bit for bit, NaN equal to NaN
    # a worker that evaluated other designs of the same call first: one worker, in order
    with ProcessRunner(n_workers=1) as runner:
        results = runner(f, designs[1:] + [target])
    assert all(r.ok for r in results) and len({r.worker for r in results}) == 1
    np.testing.assert_equal(_untimed(results[-1].value), fresh)
    assert not math.isnan(fresh["footprint_area"])


@pytest.mark.slow
def test_a_study_on_the_mda_through_a_process_runner_is_reproducible():
    spec, f = _horus()

    def run():
        with ProcessRunner(n_workers=2) as runner:
            study = DynamicStudy(f, spec.design_space, **GOALS, budget=16, n_init=8, batch_size=4,
                                 runner=runner, as_dict=True, pop_size=16, n_gen=6, seed=0)
            return study.run(), study.archive_

    (a, arch_a), (b, arch_b) = run(), run()
    assert len(arch_a) == len(arch_b) == 16
    assert np.array_equal(arch_a.X, arch_b.X)
    for name in ("footprint_area", "corridor_mean_width", "corridor_min_width", "feasible"):
        np.testing.assert_array_equal(arch_a.values[name], arch_b.values[name])
    np.testing.assert_array_equal(arch_a.pred_F, arch_b.pred_F)
    assert np.array_equal(a.X, b.X) and len(a.X) >= 1


def _zdt1(X):
    X = np.atleast_2d(X)
    g = 1 + 9 * X[:, 1:].mean(axis=1)
    return {"f1": X[:, 0], "f2": g * (1 - np.sqrt(X[:, 0] / g))}


@pytest.mark.slow
def test_a_study_with_a_given_unseeded_surrogate_is_reproducible():
    kw = dict(budget=20, n_init=8, batch_size=4, vectorized=True, pop_size=20, n_gen=15, seed=3)
    box = (np.zeros(3), np.ones(3))
    a = DynamicStudy(_zdt1, box, ["minimize f1", "minimize f2"], surrogate=Kriging(n_restarts=3), **kw).run()
    b = DynamicStudy(_zdt1, box, ["minimize f1", "minimize f2"], surrogate=Kriging(n_restarts=3), **kw).run()
    assert np.array_equal(a.archive.X, b.archive.X)
    np.testing.assert_array_equal(a.archive.pred_F, b.archive.pred_F)


def test_cross_validation_of_an_unseeded_kriging_is_reproducible():
    rng = np.random.default_rng(0)
    X = rng.random((30, 3))
    Y = np.column_stack([np.sin(3 * X[:, 0]) + X[:, 1] ** 2, X[:, 2] * X[:, 0]])
    a = cross_validate_models("kriging", X, Y, cv=3)
    b = cross_validate_models("kriging", X, Y, cv=3)
    np.testing.assert_array_equal(a.scores["kriging"]["rmse"], b.scores["kriging"]["rmse"])


def test_seeded_seeds_only_an_unseeded_estimator():
    from surromiss.surrogates import seeded

    own = Kriging(random_state=7)
    assert seeded(own, 3) is own  # the user's seed wins
    free = Kriging()
    got = seeded(free, 3)
    assert got is not free and got.random_state == 3 and free.random_state is None
    assert seeded(free, None) is free
