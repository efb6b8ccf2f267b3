"""Static surrogate-based optimisation: DOE -> fit -> NSGA-II on the surrogates -> verification.

The surrogates are fitted once on a Latin hypercube of ``budget - n_verify`` true evaluations;
NSGA-II gives the predicted Pareto set; ``n_verify`` of its designs, spread along the predicted
front (greedy hypervolume improvement of the predictions), go back to the true function. The
result carries the predicted vs true values at those designs (``extra["verification"]``) and,
like every study, the verified front: non-dominated among all true evaluations.
"""

from __future__ import annotations

import numpy as np

from surromiss.optimize.base import StudyBase, _int
from surromiss.optimize.indicators import greedy_hvi, nondominated_mask
from surromiss.optimize.problems import archive_arrays
from surromiss.optimize.result import verified_front
from surromiss.surrogates._base import limit_threads


class StaticStudy(StudyBase):
    """One-shot surrogate-based optimisation with verification of a subset on the true function.

    Parameters are those of :class:`~surromiss.optimize.DynamicStudy` (no infill settings) plus

    n_verify : int, default 10
        Designs of the predicted front evaluated on the true function (taken from the budget).
    n_init : int or None
        Latin hypercube size (default ``budget - n_verify``, or 0 with ``initial``).
    initial : SampleSet, DataFrame, (X, values) or None
        Prior true evaluations to fit on, not counted in ``budget``.
    """

    _owner = "StaticStudy"

    def __init__(self, function, space, objectives, constraints=(), *, budget=100, n_verify=10,
                 surrogate=None, classifier=None, runner=None, vectorized=False, as_dict=False, pop_size=100,
                 n_gen=100, ref_point=None, seed=None, repository=None, output_dir=None, name="static",
                 initial=None, n_init=None, links=None):
        super().__init__(function, space, objectives, constraints, budget=budget, n_init=n_init,
                         surrogate=surrogate, classifier=classifier, runner=runner, vectorized=vectorized,
                         as_dict=as_dict, pop_size=pop_size, n_gen=n_gen, ref_point=ref_point, seed=seed,
                         repository=repository, output_dir=output_dir, name=name, initial=initial, links=links)
        self.n_verify = n_verify

    def _default_n_init(self, d):
        return max(2, int(self.budget) - int(self.n_verify))

    def run(self):
        """Run the study; return a :class:`~surromiss.optimize.StudyResult`."""
        with limit_threads(1):
            return self._run()

    def _run(self):
        _int("n_verify", self.n_verify, 1, self._owner)
        self._setup()
        self._evaluate(self._lhs(self.n_init_), "doe", 0)
        self._record(0, len(self.archive_))
        self._fit()
        U_cand = self._nsga_on_surrogates(1)
        p = self.surrogates_.predict(U_cand)
        mu, sd = p["F"], p["F_std"]
        feas = p["p_feasible"] >= 0.5
        if p["G"].shape[1]:
            feas &= np.all(p["G"] <= 0, axis=1)
        pool = np.flatnonzero(feas) if feas.any() else np.arange(len(U_cand))
        pool = pool[nondominated_mask(mu[pool])]
        U_front, mu_front = U_cand[pool], mu[pool]
        lo, hi = mu_front.min(axis=0), mu_front.max(axis=0)
        span = np.where(hi > lo, hi - lo, 1.0)
        q = min(int(self.n_verify), self.budget_ - self._spent())
        picked = greedy_hvi((mu_front - lo) / span, np.zeros((0, mu.shape[1])), np.full(mu.shape[1], 1.1), q,
                            X_cand=U_front, X_taken=self._U(), min_dist=1e-6)
        if len(picked) < q:
            rest = [i for i in range(len(pool)) if i not in picked]
            picked += rest[: q - len(picked)]
        sel = pool[picked]
        start = len(self.archive_)
        n_new = self._evaluate(U_cand[sel], "verify", 1, pred=(mu[sel], sd[sel]))
        self._record(1, n_new, self._infill_errors(start))
        verification = self._verification_table(start, sel, mu, sd)
        band = self.surrogates_.f_model.cv_band()  # of the model that made the predictions
        self._fit()
        result = verified_front(self.spec_, self.space_, self.archive_, self.surrogates_, self.history_,
                                ref_point=None, extra={"study": "static", "verification": verification,
                                                       "predicted_front": {"X": self.space_.from_unit(U_front),
                                                                           "F": mu_front * self._signs()},
                                                       "cv_band_at_prediction": band})
        self._save(result)
        return result

    def _signs(self):
        return np.array([o.sign for o in self.spec_.objectives])

    def _verification_table(self, start, sel, mu, sd):
        F, _, valid, _ = archive_arrays(self.spec_, self.archive_)
        signs = self._signs()
        true, pred = F[start:] * signs, mu[sel][: len(F) - start] * signs
        return {"X": self.archive_.X[start:], "F_true": true, "F_pred": pred, "F_std": sd[sel][: len(F) - start],
                "error": true - pred, "feasible": valid[start:]}
