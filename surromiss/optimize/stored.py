"""A stored, cross-validated model as the surrogates of a study (no refit).

:class:`StoredSurrogates` is a :class:`~surromiss.optimize.problems.SurrogateSet` (its
``predict`` and ``search_values``) whose models are read, not fitted, so that the studies'
NSGA-II (:class:`~surromiss.optimize.problems.SurrogateProblem`) and their verification run on
it; its regression is the model read from the repository: ``fit`` only
fits the feasibility classifier of flags and failed evaluations (which the stored model does not
model), and the error band of the trust test is the stored model's cross-validated band
(:meth:`surromiss.repository.models.StoredModel.band`).
"""

from __future__ import annotations

import numpy as np

from surromiss.errors import ConfigError
from surromiss.optimize.models import FeasibilityModel
from surromiss.optimize.problems import SurrogateSet, archive_arrays

__all__ = ["StoredSurrogates", "check_stored_model"]


def check_stored_model(stored, space, spec):
    """ConfigError unless ``stored`` models ``spec``'s objectives and numeric constraints on ``space``.

    The model's inputs must be the design space's variables in the same order, on the same bounds
    (relative tolerance 1e-9), and every objective and numeric constraint must be one of its outputs.
    """
    where = f"model {stored.id[:12]} ({stored.family})"
    names = list(space.names)
    if list(stored.input_names) != names:
        raise ConfigError(f"{where}: its inputs {list(stored.input_names)} are not the mission's design "
                          f"variables {names} (in that order)")
    if stored.lower is not None and stored.upper is not None:
        for j, n in enumerate(names):
            lo, hi = float(stored.lower[j]), float(stored.upper[j])
            if not (np.isclose(lo, space.xl[j], rtol=1e-9, atol=0.0) and np.isclose(hi, space.xu[j], rtol=1e-9,
                                                                                      atol=0.0)):
                raise ConfigError(f"{where}: input {n!r} was fitted on [{lo:.6g}, {hi:.6g}] (SI), the mission's "
                                  f"bounds are [{space.xl[j]:.6g}, {space.xu[j]:.6g}]")
    outputs = list(stored.output_names)
    for what, items in (("objective", spec.objectives), ("constraint", spec.numeric_constraints)):
        for item in items:
            if item.name not in outputs:
                raise ConfigError(f"{where}: {what} '{item}' needs output {item.name!r}, the model's outputs are "
                                  f"{', '.join(outputs)}")


class _StoredColumns:
    """Minimised objectives (or ``g <= 0`` constraints) of a stored model, on unit-cube designs."""

    def __init__(self, stored, space, items, to_value, band_columns):
        self.stored, self.space, self.items, self.to_value = stored, space, items, to_value
        self.cols = [list(stored.output_names).index(i.name) for i in items]
        self.band_columns = band_columns
        self.has_std = bool(getattr(stored.model, "_has_std", False))
        self.X_train_ = np.zeros((0, space.n_var))
        self.Y_train_ = np.zeros((0, len(self.cols)))
        self._residuals = [np.zeros(0) for _ in self.cols]

    def align(self, X, values):
        """Set the archive rows ``X`` (true ``values``, this object's sign) that the model's cross-validation
        predicted out of fold (the sample set's); their residuals are ``true - out-of-fold prediction``."""
        self.X_train_ = np.asarray(X, float)
        self.Y_train_ = np.full(values.shape, np.nan)
        cv = self.stored.cv
        if cv is None or self.stored.family not in cv.predictions or not len(X):
            self._residuals = [np.zeros(0) for _ in self.cols]
            return
        oof = cv.predictions[self.stored.family]
        same = np.all(np.isclose(self.X_train_[:, None, :], np.asarray(cv.X, float)[None, :, :], rtol=1e-12,
                                 atol=0.0), axis=2)
        hit = same.any(axis=1)
        first = same.argmax(axis=1)
        pred = np.column_stack([self.to_value(i, oof[first, c]) for i, c in zip(self.items, self.cols)])
        self.Y_train_[hit] = values[hit]
        self._residuals = [(self.Y_train_ - pred)[np.isfinite(self.Y_train_[:, j]), j] for j in range(len(self.cols))]

    def cv_residuals(self):
        return self._residuals

    def predict(self, U, return_std=False):
        X = self.space.from_unit(np.atleast_2d(U))
        if return_std and self.has_std:
            Y, S = self.stored.model.predict(X, return_std=True)
        else:
            Y, S = self.stored.model.predict(X), None
        Y = np.asarray(Y, float).reshape(len(X), -1)
        out = np.column_stack([self.to_value(i, Y[:, c]) for i, c in zip(self.items, self.cols)]) \
            if self.cols else np.zeros((len(X), 0))
        if not return_std:
            return out
        S = np.zeros_like(Y) if S is None else np.asarray(S, float).reshape(Y.shape)
        return out, S[:, self.cols]

    def cv_band(self, quantile=0.95):
        return self.stored.band(quantile)[self.cols] if self.band_columns else np.full(len(self.cols), np.inf)


class StoredSurrogates(SurrogateSet):
    """The surrogates of a study taken from a stored model (see the module docstring).

    Its ``predict`` and ``search_values`` are :class:`SurrogateSet`'s; only the models differ.

    Parameters
    ----------
    stored : StoredModel
        From :meth:`surromiss.repository.Repository.load_model`; checked with :func:`check_stored_model`.
    space : DesignSpace
    spec : ProblemSpec
    classifier : classifier or None
        Feasibility of flags and failed evaluations (default: kriging of the label).
    random_state : int or None
    """

    def __init__(self, stored, space, spec, classifier=None, random_state=None):
        check_stored_model(stored, space, spec)  # the regressions are the stored model's, not fitted ones
        self.stored, self.spec = stored, spec
        self.f_model = _StoredColumns(stored, space, spec.objectives, lambda o, v: o.to_min(v), True)
        self.g_model = _StoredColumns(stored, space, spec.numeric_constraints, lambda c, v: c.to_g(v), False) \
            if spec.numeric_constraints else None
        self.p_model = FeasibilityModel(classifier, random_state)

    def fit(self, U, archive):
        """Fit the feasibility classifier only (the stored regression is kept as it is); the archive's
        samples the model was cross-validated on get their out-of-fold predictions (:meth:`align`)."""
        F, _, _, ok = archive_arrays(self.spec, archive)
        good = ~archive.failed()
        self.f_model.align(archive.X[good], F[good])
        self.p_model.fit(U, ok)
        self.uses_classifier_ = self.p_model.constant_ is None
        return self
