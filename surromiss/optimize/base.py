"""What the static and dynamic studies share: settings, DOE, fitting, NSGA-II on surrogates."""

from __future__ import annotations

import logging
import time

import numpy as np
from pymoo.algorithms.moo.nsga2 import NSGA2
from pymoo.algorithms.moo.nsga3 import NSGA3
from pymoo.algorithms.soo.nonconvex.ga import GA
from pymoo.optimize import minimize
from scipy.stats import qmc

from surromiss.errors import ConfigError
from surromiss.optimize.evaluation import Archive, ExpensiveFunction
from surromiss.optimize.indicators import hypervolume, nondominated_mask, reference_directions
from surromiss.optimize.prior import prior_evaluations
from surromiss.optimize.problems import SurrogateProblem, SurrogateSet, archive_arrays
from surromiss.optimize.spec import DesignSpace, ProblemSpec, make_spec

log = logging.getLogger(__name__)


def _int(name, value, low, owner):
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < low:
        raise ConfigError(f"The '{name}' parameter of {owner} must be an int >= {low}, got {value!r}.")
    return int(value)


def _space(space) -> DesignSpace:
    if isinstance(space, DesignSpace):
        return space
    try:
        lower, upper = space
    except (TypeError, ValueError):
        raise ConfigError("'space' must be a DesignSpace or a pair (lower, upper) of bound arrays.") from None
    return DesignSpace.from_bounds(lower, upper)


class StudyBase:
    """Shared machinery; see :class:`~surromiss.optimize.DynamicStudy` for the parameters."""

    _owner = "Study"

    def __init__(self, function, space, objectives, constraints=(), *, budget=200, n_init=None,
                 surrogate=None, classifier=None, runner=None, vectorized=False, as_dict=False,
                 pop_size=100, n_gen=60, ref_point=None, seed=None, repository=None, output_dir=None,
                 name="study", initial=None, links=None):
        self.function, self.space, self.objectives, self.constraints = function, space, objectives, constraints
        self.budget, self.n_init, self.surrogate, self.classifier = budget, n_init, surrogate, classifier
        self.runner, self.vectorized, self.as_dict = runner, vectorized, as_dict
        self.pop_size, self.n_gen, self.ref_point, self.seed = pop_size, n_gen, ref_point, seed
        self.repository, self.output_dir, self.name = repository, output_dir, name
        self.initial, self.links = initial, links

    # ---- set-up -------------------------------------------------------------------------
    def _setup(self):
        o = self._owner
        self.space_ = _space(self.space)
        self.spec_ = self.objectives if isinstance(self.objectives, ProblemSpec) else make_spec(
            self.objectives, self.constraints)
        d = self.space_.n_var
        self.budget_ = _int("budget", self.budget, 2, o)
        if self.initial is not None:  # prior evaluations replace the study's own first design
            self.n_init_ = _int("n_init", 0 if self.n_init is None else self.n_init, 0, o)
        else:
            self.n_init_ = _int("n_init", self.n_init if self.n_init is not None else self._default_n_init(d), 2, o)
        if self.n_init_ > self.budget_:
            raise ConfigError(f"The 'n_init' parameter of {o} ({self.n_init_}) exceeds the budget ({self.budget_}).")
        self.pop_size_ = _int("pop_size", self.pop_size, 4, o)
        self.n_gen_ = _int("n_gen", self.n_gen, 1, o)
        if self.seed is not None and not isinstance(self.seed, (int, np.integer)):
            raise ConfigError(f"The 'seed' parameter of {o} must be an int or None, got {self.seed!r}.")
        self.rng_ = np.random.default_rng(self.seed)
        self.fun_ = ExpensiveFunction(self.function, self.space_, vectorized=self.vectorized,
                                      as_dict=self.as_dict, runner=self.runner)
        self.archive_ = Archive(d)
        self.n_prior_ = 0
        if self.initial is not None:
            X0, values0, errors0 = prior_evaluations(self.initial, self.space_, o)
            self.archive_.add(X0, values0, errors0, "prior", 0, n_obj=self.spec_.n_obj)
            self.n_prior_ = len(X0)
        rs = None if self.seed is None else int(self.seed)
        self.surrogates_ = SurrogateSet(self.spec_, self.surrogate, self.classifier, random_state=rs)
        self.history_ = []
        self.t0_ = time.perf_counter()

    def _default_n_init(self, d):
        return min(max(2 * d + 2, 10), self.budget if isinstance(self.budget, int) else 10)

    def _seed(self, k):
        return None if self.seed is None else int(self.seed) * 1009 + k

    # ---- evaluations ----------------------------------------------------------------------
    def _spent(self):
        """True evaluations made by this study (prior ones are not counted in the budget)."""
        return len(self.archive_) - self.n_prior_

    def _evaluate(self, U, source, iteration, pred=None):
        """Evaluate unit-cube designs ``U`` on the true function and record them."""
        U = np.atleast_2d(U)
        room = self.budget_ - self._spent()
        if len(U) > room:  # the budget is a hard cap
            U = U[:room]
            pred = None if pred is None else (pred[0][:room], pred[1][:room])
        if len(U) == 0:
            return 0
        X = self.space_.from_unit(U)
        values, errors = self.fun_(X)
        pf, ps = (None, None) if pred is None else pred
        self.archive_.add(X, values, errors, source, iteration, pred_F=pf, pred_std=ps, n_obj=self.spec_.n_obj)
        return len(U)

    def _lhs(self, n, k=0):
        return qmc.LatinHypercube(d=self.space_.n_var, seed=self._seed(1000 + k)).random(n)

    def _U(self):
        return self.space_.to_unit(self.archive_.X)

    def _fit(self):
        self.surrogates_.fit(self._U(), self.archive_)

    # ---- surrogate optimisation ---------------------------------------------------------------
    def _nsga_on_surrogates(self, iteration, kappa=0.0, g_kappa=0.0, nsga3=False):
        """Run NSGA-II (GA for one objective) on the surrogates; return the final population (unit).

        With ``nsga3=True`` and 3 or more objectives, NSGA-III on a Das-Dennis lattice of at most
        ``pop_size`` directions is used instead, so that the population spreads along the front.
        """
        problem = SurrogateProblem(self.surrogates_, self.space_, kappa=kappa, g_kappa=g_kappa)
        F, _, valid, _ = archive_arrays(self.spec_, self.archive_)
        X0 = self.archive_.X[valid]
        if len(X0):
            X0 = X0[nondominated_mask(F[valid])][: self.pop_size_ // 2]
        n_rest = self.pop_size_ - len(X0)
        prev = getattr(self, "last_pop_", None)
        if prev is not None and len(prev):  # warm start: the previous surrogate front goes on
            rest = self.space_.from_unit(prev[np.random.default_rng(self._seed(iteration)).permutation(len(prev))[:n_rest]])
            if len(rest) < n_rest:
                rest = np.vstack([rest, self.space_.from_unit(self._lhs(n_rest - len(rest), k=iteration))])
        else:
            rest = self.space_.from_unit(self._lhs(n_rest, k=iteration))
        sampling = np.vstack([X0, rest]) if len(X0) else rest
        m = self.spec_.n_obj
        if nsga3 and m >= 3:
            algo = NSGA3(ref_dirs=reference_directions(m, self.pop_size_), pop_size=self.pop_size_,
                         sampling=sampling, eliminate_duplicates=False)
        else:
            algo = (GA if m == 1 else NSGA2)(pop_size=self.pop_size_, sampling=sampling, eliminate_duplicates=False)
        res = minimize(problem, algo, ("n_gen", self.n_gen_), seed=self._seed(iteration), verbose=False,
                       save_history=False)
        U = self.space_.to_unit(np.clip(res.pop.get("X"), self.space_.xl, self.space_.xu))
        self.last_pop_ = U
        return U

    # ---- history ------------------------------------------------------------------------------
    def _ref_point(self):
        if getattr(self, "ref_point_", None) is not None:
            return self.ref_point_
        if self.ref_point is not None:
            ref = np.asarray(self.ref_point, dtype=float).reshape(-1)
            if ref.size != self.spec_.n_obj:
                raise ConfigError(f"'ref_point' needs {self.spec_.n_obj} values, got {ref.size}.")
            self.ref_point_ = np.array([o.to_min(r) for o, r in zip(self.spec_.objectives, ref)])
            return self.ref_point_
        F, _, valid, _ = archive_arrays(self.spec_, self.archive_)
        if not valid.any():
            return None
        Fv = F[valid]
        lo, hi = Fv.min(axis=0), Fv.max(axis=0)
        self.ref_point_ = hi + 0.1 * np.where(hi > lo, hi - lo, 1.0)
        return self.ref_point_

    def _verified_hv(self, n=None):
        F, _, valid, _ = archive_arrays(self.spec_, self.archive_)
        if n is not None:
            F, valid = F[:n], valid[:n]
        ref = self._ref_point()
        if ref is None or not valid.any():
            return 0.0
        return hypervolume(F[valid], ref)

    def _record(self, iteration, n_new, infill_err=None, **more):
        rec = {"iteration": int(iteration), "n_true_evals": self._spent(), "n_prior": self.n_prior_,
               "n_new": int(n_new),
               "n_failed": int(self.archive_.failed().sum()),
               "hypervolume": self._verified_hv(), "elapsed_s": time.perf_counter() - self.t0_}
        if infill_err is not None:
            rec.update(infill_err)
        rec.update(more)
        self.history_.append(rec)
        log.info("%s iteration %d: %d true evaluations, HV %.6g", self.name, iteration, rec["n_true_evals"],
                 rec["hypervolume"])
        return rec

    def _infill_errors(self, start):
        """Errors of the predictions made for the rows ``start:`` (normalised by the output range)."""
        F, _, _, _ = archive_arrays(self.spec_, self.archive_)
        pred = self.archive_.pred_F[start:]
        true = F[start:]
        ok = np.all(np.isfinite(true), axis=1) & np.all(np.isfinite(pred), axis=1)
        if not ok.any():
            return {"infill_abs_error": None, "infill_rel_error": None}
        Fall = F[np.all(np.isfinite(F), axis=1)]
        span = np.where(np.ptp(Fall, axis=0) > 0, np.ptp(Fall, axis=0), 1.0)
        err = np.abs(true[ok] - pred[ok])
        return {"infill_abs_error": err.mean(axis=0).tolist(),
                "infill_rel_error": float((err / span).max()),
                "infill_rel_error_mean": float((err / span).mean())}

    def _save(self, result):
        from surromiss.optimize.history import save_study

        save_study(result, name=self.name, repository=self.repository, output_dir=self.output_dir, links=self.links)
