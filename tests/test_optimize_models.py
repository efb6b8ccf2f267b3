"""Kriging wrapper (closed-form leave-one-out) and feasibility classifier."""

import numpy as np
import pytest
from sklearn.gaussian_process import GaussianProcessRegressor

from surromiss.optimize import FeasibilityModel, GPModel, MultiOutputModel


def test_gp_loo_residuals_match_refitting_without_each_point():
    rng = np.random.default_rng(0)
    X = rng.random((15, 2))
    y = np.sin(3 * X[:, 0]) + X[:, 1] ** 2
    m = GPModel(random_state=0).fit(X, y)
    loo = m.loo_residuals()
    Z = (X - m.x_lo_) / m.x_span_
    brute = []
    for i in range(len(X)):
        keep = np.arange(len(X)) != i
        gp = GaussianProcessRegressor(kernel=m.gp_.kernel_, alpha=1e-10, normalize_y=False, optimizer=None)
        # the closed form keeps the normalisation of the full fit: reproduce it exactly
        ymu, ysd = float(np.mean(y)), float(np.std(y))
        gp.fit(Z[keep], (y[keep] - ymu) / ysd)
        brute.append(y[i] - (gp.predict(Z[i:i + 1])[0] * ysd + ymu))
    assert np.allclose(loo, brute, rtol=1e-5, atol=1e-8)


def test_gp_interpolates_and_has_uncertainty():
    X = np.linspace(0, 1, 8)[:, None]
    y = X[:, 0] ** 3
    m = GPModel(random_state=0).fit(X, y)
    mu, sd = m.predict(X, return_std=True)
    assert np.allclose(mu, y, atol=1e-3)
    _, sd_mid = m.predict(np.array([[1 / 14]]), return_std=True)
    assert sd_mid[0] > sd.max()


def test_multioutput_skips_nan_rows_per_column():
    rng = np.random.default_rng(1)
    X = rng.random((20, 2))
    Y = np.column_stack([X[:, 0], 2 * X[:, 1]])
    Y[:5, 1] = np.nan
    mm = MultiOutputModel(random_state=0).fit(X, Y)
    assert mm.n_train_ == [20, 15]
    assert np.allclose(mm.predict(np.array([[0.5, 0.5]])), [[0.5, 1.0]], atol=1e-2)


def test_feasibility_model_separates_half_plane():
    rng = np.random.default_rng(2)
    X = rng.random((60, 2))
    feasible = X[:, 0] + X[:, 1] < 1.0
    fm = FeasibilityModel(random_state=0).fit(X, feasible)
    T = rng.random((400, 2))
    truth = T[:, 0] + T[:, 1] < 1.0
    margin = np.abs(T[:, 0] + T[:, 1] - 1.0) > 0.1
    assert (fm.predict(T)[margin] == truth[margin]).mean() > 0.95
    assert np.all(FeasibilityModel().fit(X, np.ones(60, bool)).predict_proba(T) == 1.0)


def test_surrogates_without_uncertainty_are_used_by_their_means():
    # surromiss RBF/RSM accept predict(..., return_std) only to refuse it: the study must not ask
    from surromiss.optimize.models import MultiOutputModel
    from surromiss.surrogates import RBF, RSM, Kriging

    rng = np.random.default_rng(0)
    X = rng.uniform(size=(30, 2))
    Y = np.column_stack([X.sum(1), X[:, 0] ** 2])
    for model, has_std in ((RBF(), False), (RSM(degree=2), False), (Kriging(random_state=0), True)):
        mm = MultiOutputModel(model).fit(X, Y)
        mu, sd = mm.predict(X[:5], return_std=True)
        assert mm.has_std is has_std
        np.testing.assert_allclose(mu[:, 0], X[:5].sum(1), atol=1e-3)
        assert (sd == 0).all() != has_std


@pytest.mark.parametrize("nu", [0.5, 1.5, 2.5, np.inf])
@pytest.mark.parametrize("noise", [True, False])
def test_fast_predictions_are_scikit_learns(nu, noise):
    from surromiss.optimize.models import GPModel

    rng = np.random.default_rng(0)
    X = rng.random((60, 4)) * [1, 2, 3, 4]
    y = np.sin(X.sum(axis=1)) * 3 + 2
    m = GPModel(nu=nu, noise=noise, random_state=0).fit(X, y)
    assert m._fast is not None
    Z = rng.random((50, 4)) * [1, 2, 3, 4]
    mu, sd = m.predict(Z, return_std=True)
    mu_ref, sd_ref = m.gp_.predict((Z - m.x_lo_) / m.x_span_, return_std=True)
    np.testing.assert_allclose(mu, mu_ref, rtol=0, atol=1e-9)
    np.testing.assert_allclose(sd, sd_ref, rtol=0, atol=1e-9)
    np.testing.assert_allclose(m.predict(Z), mu_ref, rtol=0, atol=1e-9)
