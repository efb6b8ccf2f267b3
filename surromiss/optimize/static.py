"""Static surrogate-based optimisation: DOE -> fit -> NSGA-II on the surrogates -> verification.

The surrogates are fitted once on a Latin hypercube of ``budget - n_verify`` true evaluations;
the infill strategy (:class:`~surromiss.optimize.infill.StaticInfill` by default) gives one batch:
``n_verify`` designs of the predicted Pareto set, spread along the predicted front, that go back
to the true function. The result carries the predicted vs true values at those designs
(``extra["verification"]``) and, like every study, the verified front: non-dominated among all
true evaluations.
"""

from __future__ import annotations

import numpy as np

from surromiss.errors import ConfigError
from surromiss.optimize.base import StudyBase
from surromiss.optimize.infill import StaticInfill
from surromiss.optimize.problems import archive_arrays
from surromiss.optimize.result import verified_front
from surromiss.surrogates._base import limit_threads


class StaticStudy(StudyBase):
    """One-shot surrogate-based optimisation with verification of a subset on the true function.

    Parameters are those of :class:`~surromiss.optimize.DynamicStudy` (of the termination only the
    budget is used; ``budget`` is required, as there), with ``infill`` a
    :class:`~surromiss.optimize.infill.StaticInfill` (keywords ``n_verify`` (10), ``pop_size``,
    ``n_gen`` (100)), and

    n_init : int or None
        Latin hypercube size (default ``budget - n_verify``, or 0 with ``initial``).
    initial : SampleSet, DataFrame, (X, values) or None
        Prior true evaluations to fit on, not counted in ``budget``.
    surrogates : fitted surrogates or None
        Searched instead of surrogates fitted by the study, e.g. a stored model
        (:class:`~surromiss.optimize.stored.StoredSurrogates`: no refit, its CV band as the trust band).
    """

    _owner = "StaticStudy"
    _infill_class = StaticInfill

    def __init__(self, problem, space=None, objectives=None, constraints=(), *, name="static", surrogates=None,
                 **kw):
        if kw.get("tol") is not None:
            raise ConfigError("StaticStudy has no 'tol': it makes one batch of verifications (see DynamicStudy).")
        super().__init__(problem, space, objectives, constraints, name=name, **kw)
        self.surrogates = surrogates

    def _default_n_init(self, d):
        return max(2, self.budget_ - int(self.infill_.batch_size_))

    def run(self):
        """Run the study; return a :class:`~surromiss.optimize.StudyResult`."""
        with limit_threads(1):
            return self._run()

    def _run(self):
        self._setup()
        if self.surrogates is not None:
            self.surrogates_ = self.surrogates
        self._initial_design()
        self.fit_surrogates()
        q = min(self.infill_.batch_size_, self.budget_ - self.spent())
        U_new, pred = self.infill_.propose(self, 1, q)
        start = len(self.archive_)
        n_new = self.evaluate(U_new, "verify", 1, pred=pred, at_most=q)
        self.record(1, n_new, self.infill_errors(start))
        verification = self._verification_table(start, pred)
        band = self.surrogates_.f_model.cv_band()  # of the model that made the predictions
        self.fit_surrogates()
        extra = {"study": "static", "verification": verification, "cv_band_at_prediction": band}
        front = getattr(self.infill_, "front_", None)
        if front is not None:
            extra["predicted_front"] = {"X": self.space_.from_unit(front[0]), "F": front[1] * self._signs()}
        result = verified_front(self.spec_, self.space_, self.archive_, self.surrogates_, self.history_,
                                ref_point=None, extra=extra)
        self._save(result)
        return result

    def _signs(self):
        return np.array([o.sign for o in self.spec_.objectives])

    def _verification_table(self, start, pred):
        F, _, valid, _ = archive_arrays(self.spec_, self.archive_)
        signs = self._signs()
        k = len(F) - start
        true, mu = F[start:] * signs, pred[0][:k] * signs
        return {"X": self.archive_.X[start:], "F_true": true, "F_pred": mu, "F_std": pred[1][:k],
                "error": true - mu, "feasible": valid[start:]}
