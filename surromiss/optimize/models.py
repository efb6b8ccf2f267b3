"""Surrogates as the study uses them: one regressor per output, uncertainty where there is one.

The study accepts any scikit-learn-protocol regressor as ``surrogate=`` (it is cloned once per
output). :class:`GPModel` is the default: a Matern-5/2 ARD kriging on scikit-learn's
``GaussianProcessRegressor`` with warm-started hyper-parameters and the closed-form
leave-one-out residuals. When :mod:`surromiss.surrogates` provides ``Kriging`` it can be passed
as ``surrogate=Kriging()``.
"""

from __future__ import annotations

import logging
import warnings

import numpy as np
from scipy.linalg import cho_solve, solve_triangular
from scipy.stats import norm
from sklearn.base import BaseEstimator, RegressorMixin, clone
from sklearn.exceptions import ConvergenceWarning
from sklearn.gaussian_process import GaussianProcessRegressor
from sklearn.gaussian_process.kernels import ConstantKernel, Matern, Product, Sum, WhiteKernel
from sklearn.model_selection import KFold, cross_val_predict
from threadpoolctl import ThreadpoolController

from surromiss.errors import ConfigError

log = logging.getLogger(__name__)
_CONTROLLER = None
# Length-scale bound of the studies' default objective kriging (see GPModel.length_scale_max).
# bench_sbo.py, hypervolume after 100 evaluations, 3 seeds: DTLZ2 0.767 -> 0.814, ZDT1/ZDT2 unchanged;
# the constraint models keep 100 (with 2, C2DTLZ2 lost the front's middle on 2 seeds of 4).
OBJECTIVE_LENGTH_SCALE_MAX = 2.0


def one_thread():
    """Context manager limiting BLAS to one thread (small Cholesky factorisations are faster so).

    The controller is built once: building it scans the loaded libraries, which is slow.
    """
    global _CONTROLLER
    if _CONTROLLER is None:
        _CONTROLLER = ThreadpoolController()
    return _CONTROLLER.limit(limits=1)


class GPModel(RegressorMixin, BaseEstimator):
    """Kriging (Gaussian process) regressor for one output, for use inside optimisation loops.

    Parameters
    ----------
    nu : float, default 2.5
        Smoothness of the Matern kernel (0.5, 1.5, 2.5 or inf).
    n_restarts : int, default 2
        Random restarts of the likelihood optimisation at the first fit (and without warm start).
    refit_restarts : int, default 0
        Random restarts at a warm-started refit (0: one short L-BFGS run from the previous optimum).
    warm_start : bool, default True
        Refits start from the previous hyper-parameters with no restart.
    noise : bool, default True
        Fit a small white-noise term (numerical robustness on near-duplicate samples).
    length_scale_max : float, default 100.0
        Upper bound of the length scales (inputs scaled to the unit cube). With few samples the
        likelihood often sends the length scale of an input with a modest effect to the bound,
        which makes the mean flat (or linear) along it; an optimiser of the mean then wanders to
        that input's bounds. The studies model their objectives with ``OBJECTIVE_LENGTH_SCALE_MAX``
        (a Matern-5/2 of length scale 2 is still nearly linear over the unit range).
    random_state : int or None, default None
    """

    def __init__(self, nu=2.5, n_restarts=2, refit_restarts=0, warm_start=True, noise=True, length_scale_max=100.0,
                 random_state=None):
        self.nu = nu
        self.length_scale_max = length_scale_max
        self.n_restarts = n_restarts
        self.refit_restarts = refit_restarts
        self.warm_start = warm_start
        self.noise = noise
        self.random_state = random_state

    def _validate(self):
        if self.nu not in (0.5, 1.5, 2.5, np.inf):
            raise ConfigError(f"The 'nu' parameter of GPModel must be 0.5, 1.5, 2.5 or inf, got {self.nu!r}.")
        for key in ("n_restarts", "refit_restarts"):
            v = getattr(self, key)
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 0:
                raise ConfigError(f"The '{key}' parameter of GPModel must be an int >= 0, got {v!r}.")
        v = self.length_scale_max
        if isinstance(v, bool) or not isinstance(v, (int, float, np.floating)) or not np.isfinite(v) or v <= 0.01:
            raise ConfigError(f"The 'length_scale_max' parameter of GPModel must be a float > 0.01, got {v!r}.")

    def fit(self, X, y):
        self._validate()
        X = np.asarray(X, dtype=float)
        y = np.asarray(y, dtype=float).reshape(-1)
        d = X.shape[1]
        self.x_lo_ = X.min(axis=0)
        self.x_span_ = np.where(X.max(axis=0) - self.x_lo_ > 0, X.max(axis=0) - self.x_lo_, 1.0)
        Z = (X - self.x_lo_) / self.x_span_
        prev = getattr(self, "gp_", None)
        if self.warm_start and prev is not None and getattr(self, "n_features_in_", None) == d:
            kernel, restarts = prev.kernel_, int(self.refit_restarts)
        else:
            bounds = (1e-2, float(self.length_scale_max))
            kernel = ConstantKernel(1.0, (1e-3, 1e3)) * Matern(np.full(d, min(0.5, bounds[1])), bounds, nu=self.nu)
            if self.noise:
                kernel = kernel + WhiteKernel(1e-8, (1e-12, 1e-6))
            restarts = int(self.n_restarts)
        optimizer = _short_lbfgs if restarts == 0 and prev is not None else "fmin_l_bfgs_b"
        gp = GaussianProcessRegressor(kernel=kernel, alpha=1e-10, normalize_y=True, optimizer=optimizer,
                                      n_restarts_optimizer=restarts, random_state=self.random_state)
        with one_thread(), warnings.catch_warnings():
            warnings.simplefilter("ignore", ConvergenceWarning)
            warnings.simplefilter("ignore", UserWarning)
            gp.fit(Z, y)
        self.gp_ = gp
        self.n_features_in_ = d
        self._fast = _FastMatern.from_gp(gp)
        return self

    def predict(self, X, return_std=False):
        Z = (np.asarray(X, dtype=float) - self.x_lo_) / self.x_span_
        if self._fast is not None:
            return self._fast.predict(Z, return_std)
        if return_std:
            mu, sd = self.gp_.predict(Z, return_std=True)
            return mu, np.maximum(sd, 0.0)
        return self.gp_.predict(Z)

    def loo_residuals(self):
        """Closed-form leave-one-out residuals ``y_i - y_hat_{-i}`` at the training points."""
        gp = self.gp_
        Kinv_diag = np.diag(cho_solve((gp.L_, True), np.eye(gp.L_.shape[0])))
        alpha = np.asarray(gp.alpha_).reshape(-1)
        return alpha / Kinv_diag * float(np.atleast_1d(gp._y_train_std)[0])


class _FastMatern:
    """The fitted ``ConstantKernel * Matern (+ WhiteKernel)`` predictor, without sklearn's overhead.

    Same numbers as ``GaussianProcessRegressor.predict`` (tested to 1e-9) without its input
    validation and kernel-object calls at every prediction (NSGA-II and the polishing predict
    thousands of times per iteration; in a profile of C2DTLZ2 that overhead was about a third of
    the predictions' time). The squared distances come from one matrix product.
    """

    def __init__(self, gp, const, length_scale, nu, noise):
        self.X_ = gp.X_train_ / length_scale
        self.X_sq_ = (self.X_ ** 2).sum(axis=1)
        self.length_scale, self.const, self.nu, self.noise = length_scale, const, nu, noise
        self.alpha_ = np.asarray(gp.alpha_).reshape(-1)
        self.L_ = gp.L_
        self.y_mean = float(np.atleast_1d(gp._y_train_mean)[0])
        self.y_std = float(np.atleast_1d(gp._y_train_std)[0])

    @classmethod
    def from_gp(cls, gp):
        k = gp.kernel_
        noise = 0.0
        if isinstance(k, Sum) and isinstance(k.k2, WhiteKernel):
            noise, k = float(k.k2.noise_level), k.k1
        if not (isinstance(k, Product) and isinstance(k.k1, ConstantKernel) and isinstance(k.k2, Matern)):
            return None
        if np.ndim(gp.alpha_) > 1 and np.shape(gp.alpha_)[1] != 1:
            return None
        return cls(gp, float(k.k1.constant_value), np.asarray(k.k2.length_scale, dtype=float), float(k.k2.nu),
                   noise)

    def _kernel(self, Z):
        Zs = Z / self.length_scale
        d2 = (Zs ** 2).sum(axis=1)[:, None] + self.X_sq_[None, :] - 2.0 * (Zs @ self.X_.T)
        r = np.sqrt(np.maximum(d2, 0.0))
        if self.nu == 0.5:
            K = np.exp(-r)
        elif self.nu == 1.5:
            r = np.sqrt(3.0) * r
            K = (1.0 + r) * np.exp(-r)
        elif self.nu == 2.5:
            r = np.sqrt(5.0) * r
            K = (1.0 + r + r * r / 3.0) * np.exp(-r)
        else:
            K = np.exp(-0.5 * np.maximum(d2, 0.0))
        return self.const * K

    def predict(self, Z, return_std=False):
        K = self._kernel(np.atleast_2d(Z))
        mu = (K @ self.alpha_) * self.y_std + self.y_mean
        if not return_std:
            return mu
        V = solve_triangular(self.L_, K.T, lower=True, check_finite=False)
        var = self.const + self.noise - np.einsum("ij,ij->j", V, V)
        return mu, np.sqrt(np.maximum(var, 0.0)) * self.y_std


def _short_lbfgs(obj_func, initial_theta, bounds):
    """L-BFGS-B capped at 30 iterations: enough for a warm start from the previous optimum."""
    from scipy.optimize import minimize

    res = minimize(obj_func, initial_theta, method="L-BFGS-B", jac=True, bounds=bounds,
                   options={"maxiter": 30})
    return res.x, res.fun


class MultiOutputModel:
    """One clone of ``surrogate`` per output column, each fitted on the rows where it is finite.

    Parameters
    ----------
    surrogate : regressor or None
        scikit-learn-protocol regressor; ``None`` uses :class:`GPModel`.
    random_state : int or None
    """

    def __init__(self, surrogate=None, random_state=None):
        self.surrogate = surrogate
        self.random_state = random_state
        self.models_ = None

    def fit(self, X, Y):
        X = np.asarray(X, dtype=float)
        Y = np.asarray(Y, dtype=float).reshape(len(X), -1)
        if self.models_ is None or len(self.models_) != Y.shape[1]:
            base = GPModel(random_state=self.random_state) if self.surrogate is None else self.surrogate
            self.models_ = [clone(base) for _ in range(Y.shape[1])]
        self.n_train_ = []
        self.X_train_, self.Y_train_ = X, Y
        for j, model in enumerate(self.models_):
            rows = np.isfinite(Y[:, j])
            if rows.sum() < 2:
                raise ConfigError(f"cannot fit a surrogate of output {j}: fewer than 2 finite values.")
            model.fit(X[rows], Y[rows, j])
            self.n_train_.append(int(rows.sum()))
        self._band = None
        return self

    @property
    def has_std(self) -> bool:
        return all(_has_std(m) for m in self.models_)

    def predict(self, X, return_std=False):
        """``(n, m)`` means and, if asked, standard deviations (zeros where a model has none)."""
        X = np.atleast_2d(np.asarray(X, dtype=float))
        mus, sds = [], []
        for model in self.models_:
            if return_std and _has_std(model):
                mu, sd = model.predict(X, return_std=True)
            else:
                mu, sd = model.predict(X), np.zeros(len(X))
            mus.append(np.asarray(mu).reshape(-1))
            sds.append(np.asarray(sd).reshape(-1))
        mu = np.column_stack(mus) if mus else np.zeros((len(X), 0))
        if return_std:
            return mu, (np.column_stack(sds) if sds else np.zeros((len(X), 0)))
        return mu

    def cv_residuals(self, n_splits=5):
        """Cross-validated residuals per output (closed-form LOO for :class:`GPModel`)."""
        out = []
        for j, model in enumerate(self.models_):
            rows = np.isfinite(self.Y_train_[:, j])
            y = self.Y_train_[rows, j]
            if hasattr(model, "loo_residuals"):
                out.append(np.asarray(model.loo_residuals()))
            else:
                k = min(n_splits, len(y))
                pred = cross_val_predict(clone(model), self.X_train_[rows], y,
                                         cv=KFold(k, shuffle=True, random_state=0))
                out.append(y - pred)
        return out

    def cv_band(self, quantile=0.95):
        """Per-output error band: the ``quantile`` of the absolute cross-validated residuals."""
        if self._band is None:
            self._band = np.array([np.quantile(np.abs(r), quantile) if len(r) else np.inf
                                   for r in self.cv_residuals()])
        return self._band


def _has_std(model) -> bool:
    if isinstance(model, GPModel):
        return True
    declared = getattr(model, "_has_std", None)  # surromiss surrogates say whether they have one
    if isinstance(declared, (bool, np.bool_)):
        return bool(declared)
    inner = getattr(model, "predict", None)
    try:
        import inspect

        return inner is not None and "return_std" in inspect.signature(inner).parameters
    except (TypeError, ValueError):
        return False


class FeasibilityModel:
    """Probability that a design is feasible, from a kriging of the signed label (+1 / -1).

    The sign of the kriging mean is the class; ``Phi(mean / std)`` is the probability.
    Any scikit-learn classifier with ``predict_proba`` can be given as ``classifier=``.

    Parameters
    ----------
    classifier : classifier or None
    random_state : int or None
    """

    def __init__(self, classifier=None, random_state=None):
        self.classifier = classifier
        self.random_state = random_state
        self.model_ = None
        self.constant_ = None

    def fit(self, X, feasible):
        X = np.asarray(X, dtype=float)
        feasible = np.asarray(feasible, dtype=bool).reshape(-1)
        if feasible.all() or not feasible.any():
            self.constant_ = 1.0 if feasible.all() else 0.0
            return self
        self.constant_ = None
        if self.classifier is not None:
            self.model_ = clone(self.classifier).fit(X, feasible.astype(int))
        else:
            if self.model_ is None or not isinstance(self.model_, GPModel):
                self.model_ = GPModel(nu=1.5, random_state=self.random_state)
            self.model_.fit(X, np.where(feasible, 1.0, -1.0))
        return self

    def predict_proba(self, X):
        """``(n,)`` probability of feasibility."""
        X = np.atleast_2d(np.asarray(X, dtype=float))
        if self.constant_ is not None:
            return np.full(len(X), self.constant_)
        if self.classifier is not None:
            classes = list(self.model_.classes_)
            return self.model_.predict_proba(X)[:, classes.index(1)]
        mu, sd = self.model_.predict(X, return_std=True)
        return norm.cdf(mu / np.maximum(sd, 1e-9))

    def predict(self, X):
        return self.predict_proba(X) >= 0.5
