"""Shared machinery of the surrogate models: validation, scaling, NaN targets, duplicates.

Every surrogate derives from :class:`Surrogate`, which implements the scikit-learn estimator
protocol once (``fit`` returns ``self``, ``predict`` with an optional ``return_std``, fitted
attributes ending in ``_``) and hands each family a clean problem:

- inputs standardised (zero mean, unit standard deviation per column; constant columns keep scale 1);
- outputs standardised the same way, always as a 2-D array ``(n, k)``;
- samples whose targets contain NaN (failed MDA evaluations) removed, with a warning that says how many;
- outputs that are constant over the samples removed from the problem (they are predicted exactly);
- for interpolating families, duplicate input rows merged into one sample with the mean target.

A family implements ``_fit_scaled(Xs, Ys)`` and ``_predict_scaled(Xs, return_std)`` in the scaled
space. ``Ys`` holds only the non-constant outputs.
"""

from __future__ import annotations

import contextlib
import logging
import numbers
import warnings

import numpy as np
from sklearn.base import BaseEstimator, RegressorMixin
from sklearn.utils.validation import check_array, check_is_fitted

log = logging.getLogger(__name__)

__all__ = ["Surrogate", "NaNTargetWarning", "check_int", "check_float", "check_choice", "limit_threads"]

_CONTROLLER = None  # threadpoolctl's controller: building one scans the loaded libraries (~ms)
_LIMITS = []  # thread limits in force, innermost last


@contextlib.contextmanager
def limit_threads(n):
    """Limit the BLAS / OpenMP thread pools to ``n`` threads (re-entrant, cheap when nested).

    Small factorisations and products are fastest on one thread. The controller is built once,
    and inside a block with the same limit nothing is done (the predictions of an optimisation
    loop enter it thousands of times).
    """
    global _CONTROLLER
    if _LIMITS and _LIMITS[-1] == n:
        yield
        return
    if _CONTROLLER is None:
        from threadpoolctl import ThreadpoolController

        _CONTROLLER = ThreadpoolController()
    with _CONTROLLER.limit(limits=n):
        _LIMITS.append(n)
        try:
            yield
        finally:
            _LIMITS.pop()


class NaNTargetWarning(UserWarning):
    """Some samples were excluded from a fit because their targets contain NaN."""


# ---------------------------------------------------------------------------------------------
# hyper-parameter validation helpers (messages in the scikit-learn style)
# ---------------------------------------------------------------------------------------------
def check_int(owner, name, value, low=None, high=None, allow_none=False):
    """Validate an integer hyper-parameter and return it as ``int``.

    Raises
    ------
    ValueError
        "The 'name' parameter of Owner must be an int >= low, got value."
    """
    if value is None and allow_none:
        return None
    ok = isinstance(value, numbers.Integral) and not isinstance(value, bool)
    ok = ok and (low is None or value >= low) and (high is None or value <= high)
    if not ok:
        raise ValueError(f"The '{name}' parameter of {owner} must be {_range('an int', low, high)}"
                         f"{' or None' if allow_none else ''}, got {value!r}.")
    return int(value)


def check_float(owner, name, value, low=None, high=None, allow_none=False, low_open=False):
    """Validate a real hyper-parameter and return it as ``float``."""
    if value is None and allow_none:
        return None
    ok = isinstance(value, numbers.Real) and not isinstance(value, bool) and np.isfinite(value)
    if ok and low is not None:
        ok = value > low if low_open else value >= low
    if ok and high is not None:
        ok = value <= high
    if not ok:
        desc = _range("a float", low, high, low_open)
        raise ValueError(f"The '{name}' parameter of {owner} must be {desc}"
                         f"{' or None' if allow_none else ''}, got {value!r}.")
    return float(value)


def check_choice(owner, name, value, choices):
    """Validate a string hyper-parameter against a set of choices."""
    if not isinstance(value, str) or value not in choices:
        listed = ", ".join(repr(c) for c in choices)
        raise ValueError(f"The '{name}' parameter of {owner} must be one of {listed}, got {value!r}.")
    return value


def _range(kind, low, high, low_open=False):
    if low is not None and high is not None:
        return f"{kind} in [{low}, {high}]" if not low_open else f"{kind} in ({low}, {high}]"
    if low is not None:
        return f"{kind} {'>' if low_open else '>='} {low}"
    if high is not None:
        return f"{kind} <= {high}"
    return kind


def merge_duplicates(X, Y):
    """Merge identical rows of ``X``; the merged target is the mean of the duplicates.

    Returns
    -------
    X_unique, Y_mean, n_merged
    """
    Xu, inverse, counts = np.unique(X, axis=0, return_inverse=True, return_counts=True)
    if len(Xu) == len(X):
        return X, Y, 0
    inverse = inverse.reshape(-1)
    Ym = np.zeros((len(Xu), Y.shape[1]))
    np.add.at(Ym, inverse, Y)
    Ym /= counts[:, None]
    return Xu, Ym, len(X) - len(Xu)


# ---------------------------------------------------------------------------------------------
class Surrogate(RegressorMixin, BaseEstimator):
    """Base class of all surromiss surrogates (not used directly).

    Subclasses define their hyper-parameters as keyword arguments of ``__init__`` (stored verbatim,
    validated in :meth:`_validate_params`), and implement ``_fit_scaled`` / ``_predict_scaled``.
    """

    #: whether identical input rows are merged before fitting (interpolators need it)
    _merge_duplicate_rows = False
    #: whether ``predict(X, return_std=True)`` is available
    _has_std = False

    # -- the protocol ---------------------------------------------------------------------------
    def fit(self, X, y):
        """Fit the surrogate.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            Inputs. NaN or infinite inputs raise ``ValueError``.
        y : array-like of shape (n_samples,) or (n_samples, n_outputs)
            Targets. Samples with a NaN target (any output) are excluded with a
            :class:`NaNTargetWarning`; infinite targets raise ``ValueError``.

        Returns
        -------
        self
        """
        self._validate_params()
        if y is None:
            raise ValueError(f"{type(self).__name__} requires y to be passed, but the target y is None.")
        X = check_array(X, dtype=np.float64, ensure_2d=True, ensure_min_samples=1)
        y = np.asarray(y, dtype=np.float64) if not hasattr(y, "to_numpy") else y.to_numpy(np.float64)
        if y.ndim not in (1, 2):
            raise ValueError(f"y must be 1-D or 2-D, got an array of shape {y.shape}.")
        if y.shape[0] != X.shape[0]:
            raise ValueError(f"X and y have inconsistent numbers of samples: {X.shape[0]} and {y.shape[0]}.")
        self._y_1d_ = y.ndim == 1
        Y = y.reshape(len(y), -1)
        if np.isinf(Y).any():
            raise ValueError("Input y contains infinity; failed samples must be NaN, not inf.")
        bad = np.isnan(Y).any(axis=1)
        n_bad = int(bad.sum())
        if n_bad == len(Y):
            raise ValueError(f"Input y contains NaN in all {n_bad} samples: nothing to fit.")
        if n_bad:
            msg = (f"{type(self).__name__}: excluded {n_bad} of {len(Y)} samples whose targets "
                   "contain NaN (failed evaluations).")
            warnings.warn(msg, NaNTargetWarning, stacklevel=2)
            log.info(msg)
            X, Y = X[~bad], Y[~bad]
        self.n_features_in_ = X.shape[1]
        self.n_outputs_ = Y.shape[1]
        self.n_samples_fit_ = X.shape[0]
        self.n_nan_excluded_ = n_bad

        self.x_mean_ = X.mean(axis=0)
        xs = X.std(axis=0)
        self.x_scale_ = np.where(xs > 1e-12 * np.maximum(1.0, np.abs(self.x_mean_)), xs, 1.0)
        self.y_mean_ = Y.mean(axis=0)
        ys = Y.std(axis=0)
        const = ys <= 1e-12 * np.maximum(1.0, np.abs(self.y_mean_))
        self.y_scale_ = np.where(const, 1.0, ys)
        self.active_outputs_ = ~const
        Xs = (X - self.x_mean_) / self.x_scale_
        Ys = ((Y - self.y_mean_) / self.y_scale_)[:, self.active_outputs_]
        if self._merge_duplicate_rows:
            Xs, Ys, n_dup = merge_duplicates(Xs, Ys)
            if n_dup:
                log.info("%s: merged %d duplicate samples (mean target)", type(self).__name__, n_dup)
        if Ys.shape[1]:
            self._fit_scaled(Xs, Ys)
        return self

    def predict(self, X, return_std=False):
        """Predict the targets at ``X``.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
        return_std : bool, default False
            Also return the predictive standard deviation (families with an uncertainty only).

        Returns
        -------
        y_pred : ndarray of shape (n_samples,) or (n_samples, n_outputs)
            1-D when the model was fitted on a 1-D ``y``.
        y_std : ndarray, same shape as ``y_pred``
            Only when ``return_std`` is True.
        """
        if not hasattr(self, "x_mean_"):
            check_is_fitted(self, "x_mean_")
        if return_std and not self._has_std:
            raise ValueError(f"{type(self).__name__} has no predictive uncertainty"
                             f"{self._std_hint()}; call predict(X) without return_std.")
        # check_array costs more than a small prediction: skip it for clean float arrays
        fast = isinstance(X, np.ndarray) and X.dtype == np.float64 and X.ndim == 2 and X.shape[0] > 0
        if not (fast and np.isfinite(X).all()):
            X = check_array(X, dtype=np.float64, ensure_2d=True)
        if X.shape[1] != self.n_features_in_:
            raise ValueError(f"X has {X.shape[1]} features, but {type(self).__name__} is expecting "
                             f"{self.n_features_in_} features as input.")
        Xs = (X - self.x_mean_) / self.x_scale_
        n = X.shape[0]
        act = self.active_outputs_
        if act.all():
            out = self._predict_scaled(Xs, return_std)
            m, s = out if return_std else (out, None)
            mean = m * self.y_scale_ + self.y_mean_
            std = s * self.y_scale_ if return_std else None
        else:
            mean = np.tile(self.y_mean_, (n, 1))
            std = np.zeros((n, self.n_outputs_))
            if act.any():
                out = self._predict_scaled(Xs, return_std)
                m, s = out if return_std else (out, None)
                mean[:, act] = m * self.y_scale_[act] + self.y_mean_[act]
                if return_std:
                    std[:, act] = s * self.y_scale_[act]
        if self._y_1d_:
            mean, std = mean[:, 0], (None if std is None else std[:, 0])
        return (mean, std) if return_std else mean

    def _std_hint(self):
        return ""

    # -- hooks ----------------------------------------------------------------------------------
    def _validate_params(self):  # pragma: no cover - overridden
        pass

    def _fit_scaled(self, Xs, Ys):  # pragma: no cover - abstract
        raise NotImplementedError

    def _predict_scaled(self, Xs, return_std):  # pragma: no cover - abstract
        raise NotImplementedError

    def __sklearn_tags__(self):
        tags = super().__sklearn_tags__()
        tags.target_tags.multi_output = True
        tags.target_tags.single_output = True
        tags.input_tags.allow_nan = False
        return tags


def seeded(estimator, random_state):
    """``estimator``, or a clone of it seeded with ``random_state`` when its own seed is None.

    A study or a cross-validation run is reproducible only if every model it fits is seeded
    (kriging's random restarts otherwise draw from the operating system's entropy); an explicit
    seed of the user's is kept.
    """
    from sklearn.base import clone

    params = estimator.get_params(deep=False) if hasattr(estimator, "get_params") else {}
    if random_state is None or "random_state" not in params or params["random_state"] is not None:
        return estimator
    return clone(estimator).set_params(random_state=random_state)


def chunks(n, size):
    """Yield slices covering ``range(n)`` in blocks of ``size``."""
    for start in range(0, n, size):
        yield slice(start, min(n, start + size))
