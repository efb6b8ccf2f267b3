"""What the static and dynamic studies share: composition of the parts, DOE, fitting, records.

A study composes a :class:`~surromiss.optimize.problem.StudyProblem` (function, design space,
objectives and constraints), an infill strategy (:mod:`surromiss.optimize.infill`: which designs
go to the true function), a :class:`~surromiss.optimize.termination.Termination` (budget of true
evaluations, optional convergence tests) and a storage
(:class:`~surromiss.optimize.history.StudyStorage`). The infill strategy sees the study through
its public attributes and methods: ``problem_``, ``space_``, ``spec_``, ``archive_``,
``surrogates_``, ``ref_point``, :meth:`unit_X`, :meth:`spent`, :meth:`lhs`, :meth:`seed_for`,
:meth:`ref_point_min`, :meth:`evaluate`, :meth:`record`, :meth:`infill_errors`,
:meth:`fit_surrogates`.
"""

from __future__ import annotations

import inspect
import logging
import time

import numpy as np

from surromiss.errors import ConfigError
from surromiss.optimize.evaluation import Archive, nonfinite_failures
from surromiss.optimize.history import StudyStorage
from surromiss.optimize.indicators import hypervolume
from surromiss.optimize.models import CONSTRAINT_OBJECTIVES
from surromiss.optimize.prior import prior_evaluations
from surromiss.optimize.problem import StudyProblem
from surromiss.optimize.problems import SurrogateSet, archive_arrays
from surromiss.optimize.termination import Termination
from surromiss.sampling import unit_sample

log = logging.getLogger(__name__)


def _int(name, value, low, owner):
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < low:
        raise ConfigError(f"The '{name}' parameter of {owner} must be an int >= {low}, got {value!r}.")
    return int(value)


def _either(owner, name, given, convenience):
    """``given`` (a part object) unless convenience keywords for it were also given."""
    if given is not None and convenience:
        raise ConfigError(f"{owner} got '{name}' and also {', '.join(sorted(convenience))}: give these "
                          f"settings to the {name} object, or the keywords without it.")
    return given


class StudyBase:
    """Shared machinery; see :class:`~surromiss.optimize.DynamicStudy` for the parameters."""

    _owner = "Study"
    _infill_class = None

    def __init__(self, problem, space=None, objectives=None, constraints=(), *, infill=None, termination=None,
                 storage=None, budget=None, n_init=None, initial=None, surrogate=None, classifier=None,
                 constraint_objectives=CONSTRAINT_OBJECTIVES, runner=None, vectorized=False, as_dict=False,
                 outputs=None, ref_point=None, seed=None, tol=None, name="study",
                 repository=None, output_dir=None, links=None, **infill_params):
        o = self._owner
        if isinstance(problem, StudyProblem):
            if space is not None or objectives is not None or vectorized or as_dict or outputs is not None:
                raise ConfigError(f"{o} got a StudyProblem and also 'space'/'objectives'/'vectorized'/'as_dict'/"
                                  f"'outputs': give them to the problem.")
            self.problem = problem
        else:
            if objectives is None:
                raise ConfigError(f"{o} needs the objectives (a StudyProblem, or function, space, objectives).")
            self.problem = StudyProblem(problem, space, objectives, constraints, vectorized=vectorized,
                                        as_dict=as_dict, outputs=outputs)
        allowed = set(inspect.signature(self._infill_class.__init__).parameters) - {"self"}
        unknown = set(infill_params) - allowed
        if unknown:
            raise ConfigError(f"{o} got unknown keyword(s) {', '.join(sorted(unknown))}; the infill settings "
                              f"of {self._infill_class.__name__} are {', '.join(sorted(allowed))}.")
        if _either(o, "infill", infill, infill_params) is None:
            infill = self._infill_class(**infill_params)
        stop = {k for k, v in (("budget", budget), ("tol", tol)) if v is not None}
        if _either(o, "termination", termination, stop) is None:
            # no generic budget: the caller passes its own (surromiss optimize, the pipeline and the
            # demo the mission's configuration.optimization.budget, the one declaration of its default)
            if budget is None:
                raise ConfigError(f"{o} needs a budget of true evaluations: give 'budget' (an int >= 2) "
                                  f"or a 'termination' object.")
            termination = Termination(budget, tol=tol)
        places = {k for k, v in (("repository", repository), ("output_dir", output_dir), ("links", links))
                  if v is not None}
        if _either(o, "storage", storage, places) is None:
            storage = StudyStorage(repository, output_dir, links)
        self.infill, self.termination, self.storage = infill, termination, storage
        self.n_init, self.initial, self.surrogate, self.classifier = n_init, initial, surrogate, classifier
        self.constraint_objectives = constraint_objectives
        self.runner, self.ref_point, self.seed, self.name = runner, ref_point, seed, name

    # ---- set-up -------------------------------------------------------------------------
    def _setup(self):
        o = self._owner
        self.problem_ = self.problem
        self.space_, self.spec_ = self.problem.space, self.problem.spec
        d = self.space_.n_var
        self.termination_ = self.termination
        if hasattr(self.termination_, "validate"):
            self.termination_.validate(o)
        self.budget_ = _int("budget", getattr(self.termination_, "budget", None), 2, o)
        if self.seed is not None and (isinstance(self.seed, bool) or not isinstance(self.seed, (int, np.integer))
                                      or self.seed < 0):
            raise ConfigError(f"The 'seed' parameter of {o} must be an int >= 0 or None, got {self.seed!r}.")
        self.seed_ = int(np.random.SeedSequence().entropy % 2 ** 31) if self.seed is None else int(self.seed)
        self.__dict__.pop("ref_point_", None)  # a run's reference point is not the next run's
        user_ref = self._user_ref_point(o)
        if user_ref is not None:
            self.ref_point_ = user_ref
        self.infill_ = self.infill
        self.infill_.setup(self)
        if self.initial is not None:  # prior evaluations replace the study's own first design
            self.n_init_ = _int("n_init", 0 if self.n_init is None else self.n_init, 0, o)
        else:
            self.n_init_ = _int("n_init", self.n_init if self.n_init is not None else self._default_n_init(d), 2, o)
        if self.n_init_ > self.budget_:
            raise ConfigError(f"The 'n_init' parameter of {o} ({self.n_init_}) exceeds the budget ({self.budget_}).")
        self.fun_ = self.problem.expensive(self.runner)
        self.archive_ = Archive(d)
        self._outputs_checked = False
        self.n_prior_ = 0
        if self.initial is not None:
            X0, values0, errors0 = prior_evaluations(self.initial, self.space_, o)
            errors0 = nonfinite_failures(values0, errors0, self.spec_.output_names)
            self.archive_.add(X0, values0, errors0, "prior", 0, n_obj=self.spec_.n_obj)
            self.n_prior_ = len(X0)
        rs = None if self.seed is None else int(self.seed)
        self.surrogates_ = SurrogateSet(self.spec_, self.surrogate, self.classifier, random_state=rs,
                                        constraint_objectives=self.constraint_objectives)
        self.surrogates_.check_settings(o)  # before any true evaluation
        self.history_ = []
        self.t0_ = time.perf_counter()

    def _default_n_init(self, d):
        """The default initial sample: a quarter of the budget where it is large against ``2 d + 2``.

        ``quarter = max(10, budget // 4)``; ``n_init = quarter`` when ``2 d + 2 <= budget // 5``
        (few variables for the budget), else ``max(2 d + 2, 10)``; never more than ``quarter`` nor
        the budget. ``2 d + 2`` points (at least 10) give a kriging of ``d`` variables a first fit;
        with few variables that is a sparse look at the whole space (10 points for Kursawe's 3),
        and the infill then stays in the basins those points saw. A quarter of the budget keeps
        three quarters for the infill (30 variables, 100 evaluations: 25 instead of 62).
        bench_sbo.py, 100 evaluations, 3 seeds, 10 / 14 points -> 25: Kursawe 0.61 -> 0.81,
        C2DTLZ2 0.975 -> 0.980, DTLZ2 0.885 -> 0.890 (benchmarks/results/sbo_issue16_s7.json;
        ``n_init=20`` gave 0.71, 0.975, 0.888); ZDT1 (10 variables) keeps 22 (0.986; ``n_init=25``
        gave 0.984, under its floor).
        """
        quarter = max(10, self.budget_ // 4)
        n = quarter if 2 * d + 2 <= self.budget_ // 5 else max(2 * d + 2, 10)
        return min(n, quarter, self.budget_)

    def seed_for(self, k):
        """The seed of the study's ``k``-th random stream (a pure function of ``seed`` and ``k``)."""
        return self.seed_ * 1009 + k

    # ---- evaluations ----------------------------------------------------------------------
    def spent(self):
        """True evaluations made by this study (prior ones are not counted in the budget)."""
        return len(self.archive_) - self.n_prior_

    def evaluate(self, U, source, iteration, pred=None, at_most=None):
        """Evaluate unit-cube designs ``U`` (the first ``at_most``) on the true function and record
        them; return how many (the budget is never exceeded)."""
        U = np.atleast_2d(U)
        room = self.budget_ - self.spent() if at_most is None else min(at_most, self.budget_ - self.spent())
        if len(U) > room:  # the budget is a hard cap
            U = U[:room]
            pred = None if pred is None else (pred[0][:room], pred[1][:room])
        if len(U) == 0:
            return 0
        X = self.space_.from_unit(U)
        values, errors = self.fun_(X)
        if not self._outputs_checked and self.problem_.outputs is None and any(e is None for e in errors):
            self.problem_.check_returned(values, errors)  # names the function did not declare
            self._outputs_checked = True
        errors = nonfinite_failures(values, errors, self.spec_.output_names)
        pf, ps = (None, None) if pred is None else pred
        self.archive_.add(X, values, errors, source, iteration, pred_F=pf, pred_std=ps, n_obj=self.spec_.n_obj)
        return len(U)

    def lhs(self, n, k=0):
        """A Latin hypercube of ``n`` points in the unit cube, from the study's stream ``1000 + k``."""
        if n == 0:
            return np.zeros((0, self.space_.n_var))
        return unit_sample("lhs", self.space_.n_var, n, seed=self.seed_for(1000 + k), n_candidates=1, n_iter=0)

    def unit_X(self):
        """The archive's designs in the unit cube."""
        return self.space_.to_unit(self.archive_.X)

    def fit_surrogates(self):
        self.surrogates_.fit(self.unit_X(), self.archive_)

    def _initial_design(self):
        self.evaluate(self.lhs(self.n_init_), "doe", 0)
        self.record(0, len(self.archive_))

    # ---- history ------------------------------------------------------------------------------
    def _user_ref_point(self, owner):
        """The given ``ref_point`` in the minimised sign (None without one), checked before any evaluation."""
        if self.ref_point is None:
            return None
        n = self.spec_.n_obj
        want = (f"The 'ref_point' parameter of {owner} must be {n} finite number{'s' if n > 1 else ''} "
                f"(one per objective, in its own units and sense)")
        if isinstance(self.ref_point, (str, bytes)):
            raise ConfigError(f"{want}, got {self.ref_point!r}.")
        try:
            ref = np.asarray(self.ref_point, dtype=float).reshape(-1)
        except (TypeError, ValueError):
            raise ConfigError(f"{want}, got {self.ref_point!r}.") from None
        if ref.size != n or not np.isfinite(ref).all():
            raise ConfigError(f"{want}, got {self.ref_point!r}.")
        return np.array([o.to_min(r) for o, r in zip(self.spec_.objectives, ref)])

    def ref_point_min(self):
        """The hypervolume's reference point (minimised sign): the user's, else of the verified front."""
        if getattr(self, "ref_point_", None) is not None:
            return self.ref_point_
        F, _, valid, _ = archive_arrays(self.spec_, self.archive_)
        if not valid.any():
            return None
        Fv = F[valid]
        lo, hi = Fv.min(axis=0), Fv.max(axis=0)
        self.ref_point_ = hi + 0.1 * np.where(hi > lo, hi - lo, 1.0)
        return self.ref_point_

    def _signed_ref(self):
        ref = self.ref_point_min()
        return None if ref is None else np.array([o.from_min(r) for o, r in zip(self.spec_.objectives, ref)])

    def _verified_hv(self):
        F, _, valid, _ = archive_arrays(self.spec_, self.archive_)
        ref = self.ref_point_min()
        if ref is None or not valid.any():
            return 0.0
        return hypervolume(F[valid], ref)

    def record(self, iteration, n_new, infill_err=None, **more):
        """Append the record of an iteration to ``history_``; return it."""
        rec = {"iteration": int(iteration), "n_true_evals": self.spent(), "n_prior": self.n_prior_,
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

    def infill_errors(self, start):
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
        self.storage.save(result, self.name)
