"""Dynamic (adaptive) surrogate-based optimisation.

Repeat { fit the surrogates; NSGA-II on them; polish the candidates along their rays towards
the surrogate front; pick a batch of infill points by hypervolume improvement (of the means for
exploitation, of the lower confidence bounds ``mean - kappa * std`` for exploration; predictions
clipped at the objectives' floors), weighted by the probability of feasibility and at a minimum
distance from the samples, optionally part of the batch on reference directions the verified
front does not cover yet (then from NSGA-III candidates); evaluate the batch on the true
function } until the budget of true evaluations is spent or the verified error at the infill
points is below ``tol``. The study may start from prior evaluations (``initial``), which the
budget does not count.
"""

from __future__ import annotations

import logging

import numpy as np
from scipy.stats import norm

from surromiss.errors import ConfigError
from surromiss.optimize.base import StudyBase, _int
from surromiss.optimize.indicators import (greedy_hvi, min_distance, nondominated_mask, objective_floors,
                                           reference_directions, spread_pick)
from surromiss.optimize.polish import polish_candidates
from surromiss.optimize.problems import archive_arrays
from surromiss.optimize.result import verified_front
from surromiss.surrogates._base import limit_threads

log = logging.getLogger(__name__)


class DynamicStudy(StudyBase):
    """Adaptive surrogate-based optimisation with verification on the true function.

    Parameters
    ----------
    function : callable
        The expensive function: ``f(x) -> dict`` (element-wise, through ``runner``) or
        ``f(X) -> dict of arrays`` with ``vectorized=True``.
    space : DesignSpace or (lower, upper)
    objectives : list of str
        E.g. ``["minimize dry_mass", "maximize footprint_area"]``.
    constraints : list of str
        E.g. ``["corridor_min_width >= 0", "trimmable"]``.
    budget : int, default 200
        True evaluations, never exceeded.
    n_init : int or None
        Size of the initial Latin hypercube (default ``max(2 d + 2, 10)``; 0 with ``initial``).
    initial : SampleSet, DataFrame, (X, values) or None
        True evaluations made before the study (e.g. the DOE sample set of the same mission):
        the study starts from them, and they are not counted in ``budget``
        (:func:`~surromiss.optimize.prior.prior_evaluations`).
    batch_size : int, default 5
        Infill points per iteration (the surrogates are refitted after each batch). DTLZ2,
        budget 100, reference point given, polishing on: 0.881 with 5, 0.860 with 10 (bench_sbo.py).
    n_exploit : int or None
        How many of them are picked by hypervolume improvement of the predicted means (default
        ``max(1, batch_size - 2)`` with 1 or 2 objectives, ``batch_size`` with 3 or more; the
        others go to reference directions or the lower confidence bound). With two objectives
        all 5 of 5 by the means left C2DTLZ2 without the ends of its front on some seeds (0.754,
        one seed 0.29), 3 of 5 gave 0.985; on DTLZ2 (3 objectives, budget 100, 6 seeds) all 5 of
        5 gave 0.893, 4 + 1 spread 0.886, 3 + 1 spread + 1 bound 0.873, 3 + 2 spread 0.878.
    kappa : float, default 2.0
        Lower confidence bound ``mean - kappa * std`` for the other picks, and for all of them
        once the means promise no improvement.
    min_dist : float, default 1e-3
        Minimum distance (unit cube) of an infill point to every other sample.
    tol : float or None
        Stop when the largest infill error, relative to each objective's range, is below this.
    surrogate : regressor or None
        Any scikit-learn-protocol regressor, cloned per output (default kriging).
    classifier : classifier or None
        Feasibility classifier (default kriging of the signed label).
    runner : callable or None
    vectorized, as_dict : bool
    pop_size, n_gen : int
        NSGA-II settings on the surrogates.
    refine : bool, default True
        Single-objective studies end with trust-region SQP steps on the surrogate.
    local_sigma : float, default 0.0
        If > 0, Gaussian perturbations of the verified front's designs join the candidates.
    n_spread : int or None
        How many infill points per iteration go to the reference directions (Das-Dennis lattice of
        about half the evaluations made so far, from the front's ideal point) that the verified front does
        not cover yet, one per direction, nearest to the predicted front (default 0); the others
        are picked by hypervolume improvement. When > 0 (and 3+ objectives), the candidates come
        from NSGA-III rather than NSGA-II. DTLZ2 hypervolume ratio, budget 100: before polishing
        and floors 0.814 without, 0.840 with ``batch_size // 2``; with them, 0.893 without and
        0.878 with 2 of 5 (benchmarks/bench_sbo.py).
    g_kappa : float, default 1.0
        Candidates are searched under optimistic constraints ``mean - g_kappa * std <= 0`` (regions
        whose feasibility is uncertain stay open); the probability of feasibility then weighs them.
    polish : bool, default True
        With 2 or more objectives, the surrogate-optimiser's candidates are also polished along
        their rays towards the surrogate front (:func:`~surromiss.optimize.polish.polish_candidates`)
        and both versions compete for the infill. DTLZ2, budget 100: 0.872 without, 0.881 with.
    ref_point : array or None
        Reference point of the hypervolume (outputs' own sign): of the history, and of the box the
        infill picks improve, as BoTorch's ``ref_point``. Without one the history uses the verified
        front's nadir plus 10 % of its range, and the infill the worst objectives seen (a box that
        values the ends of the front highly: on DTLZ2 it draws picks to the front's corners).
    seed : int or None
    repository, output_dir : optional
        Where the result and history are saved.
    name : str
    links : dict or None
        Catalog ids the study derives from (``mission_id``, ``sample_set_id``, ...): parents and
        metadata of the study saved in ``repository``, so that its report can show them.
    """

    _owner = "DynamicStudy"

    def __init__(self, function, space, objectives, constraints=(), *, budget=200, n_init=None,
                 batch_size=5, n_exploit=None, kappa=2.0, min_dist=1e-3, tol=None, surrogate=None,
                 classifier=None, runner=None, vectorized=False, as_dict=False, pop_size=100, n_gen=60,
                 refine=True, local_sigma=0.0, g_kappa=1.0, n_spread=None, polish=True, ref_point=None, seed=None,
                 repository=None, output_dir=None, name="dynamic", initial=None, links=None):
        super().__init__(function, space, objectives, constraints, budget=budget, n_init=n_init,
                         surrogate=surrogate, classifier=classifier, runner=runner, vectorized=vectorized,
                         as_dict=as_dict, pop_size=pop_size, n_gen=n_gen, ref_point=ref_point, seed=seed,
                         repository=repository, output_dir=output_dir, name=name, initial=initial, links=links)
        self.batch_size, self.n_exploit, self.kappa = batch_size, n_exploit, kappa
        self.min_dist, self.tol, self.refine, self.local_sigma = min_dist, tol, refine, local_sigma
        self.g_kappa, self.n_spread, self.polish = g_kappa, n_spread, polish

    def _validate(self):
        o = self._owner
        self.batch_size_ = _int("batch_size", self.batch_size, 1, o)
        many = self.spec_.n_obj >= 3
        if self.n_exploit is None:
            self.n_exploit_ = self.batch_size_ if many else max(1, self.batch_size_ - 2)
        else:
            self.n_exploit_ = _int("n_exploit", self.n_exploit, 0, o)
        if self.n_spread is None:
            self.n_spread_ = 0
        else:
            self.n_spread_ = _int("n_spread", self.n_spread, 0, o)
        for key in ("kappa", "min_dist"):
            v = getattr(self, key)
            if not isinstance(v, (int, float)) or isinstance(v, bool) or not np.isfinite(v) or v < 0:
                raise ConfigError(f"The '{key}' parameter of {o} must be a float >= 0, got {v!r}.")
        if self.tol is not None and (not isinstance(self.tol, (int, float)) or self.tol <= 0):
            raise ConfigError(f"The 'tol' parameter of {o} must be a float > 0 or None, got {self.tol!r}.")

    def run(self):
        """Run the study; return a :class:`~surromiss.optimize.StudyResult`."""
        with limit_threads(1):
            return self._run()

    def _run(self):
        self._setup()
        self._validate()
        self._evaluate(self._lhs(self.n_init_), "doe", 0)
        self._record(0, len(self.archive_))
        reserve = self._refine_reserve()
        it = 0
        stop_reason = "budget"
        while self._spent() < self.budget_ - reserve:
            it += 1
            self._fit()
            q = min(self.batch_size_, self.budget_ - reserve - self._spent())
            U_new, pred = self._pick_infill(it, q)
            start = len(self.archive_)
            n_new = self._evaluate(U_new, "infill", it, pred=pred)
            err = self._infill_errors(start)
            self._record(it, n_new, err)
            if self.tol is not None and err.get("infill_rel_error") is not None and err["infill_rel_error"] < self.tol:
                stop_reason = "tol"
                break
        self._fit()
        if self.spec_.n_obj == 1 and reserve:
            from surromiss.optimize.refine import trust_region_refine

            trust_region_refine(self, it + 1)
            self._fit()
        result = verified_front(self.spec_, self.space_, self.archive_, self.surrogates_, self.history_,
                                ref_point=self._signed_ref(), extra={"stop_reason": stop_reason,
                                                                     "study": "dynamic"})
        self._save(result)
        return result

    def _refine_reserve(self):
        if self.spec_.n_obj != 1 or not self.refine:
            return 0
        return int(min(10, max(0, (self.budget_ - self.n_init_) // 5)))

    def _signed_ref(self):
        ref = self._ref_point()
        return None if ref is None else np.array([o.from_min(r) for o, r in zip(self.spec_.objectives, ref)])

    # ---- infill ---------------------------------------------------------------------------
    def _pick_infill(self, it, q):
        U_cand = self._nsga_on_surrogates(it, g_kappa=self.g_kappa, nsga3=self.n_spread_ > 0)
        if self.local_sigma:
            U_cand = np.vstack([U_cand, self._local_candidates(it)])
        F, _, valid, _ = archive_arrays(self.spec_, self.archive_)
        if valid.any():
            front = F[valid][nondominated_mask(F[valid])]
        else:  # nothing feasible yet: aim at feasibility, measured from the best objectives seen
            front = np.full((1, F.shape[1]), np.inf)
        Fin = F[np.all(np.isfinite(F), axis=1)]
        lo = front.min(axis=0) if np.isfinite(front).all() else Fin.min(axis=0)
        # without a reference point the box is set by everything seen, not by the front alone: a
        # front that covers a corner of the objective space must still gain by growing towards the
        # other corners (infeasible samples included: they tell how wide the objective space is)
        hi = Fin.max(axis=0)
        if self.ref_point is not None:  # the user's reference point bounds the box the infill improves
            hi = lo + (self._ref_point() - lo) / 1.1
        span = np.where(hi - lo > 1e-12, hi - lo, np.maximum(np.abs(hi), 1.0))
        if self.polish and self.spec_.n_obj > 1:
            U_pol, improved = polish_candidates(self.surrogates_, U_cand, ideal=lo, span=span, g_kappa=self.g_kappa)
            U_cand = np.vstack([U_cand, U_pol[improved]])
        p = self.surrogates_.predict(U_cand)
        mu, sd = p["F"], p["F_std"]
        U_all = self._U()
        mu = np.maximum(mu, objective_floors(F, U_all))  # an overshoot below a floor is no gain
        scale = lambda A: (A - lo) / span  # noqa: E731
        ref = np.full(F.shape[1], 1.1)
        pof = self._pof(p)
        front_n = scale(front) if np.isfinite(front).all() else np.zeros((0, F.shape[1]))
        n_spread = min(self.n_spread_, q) if self.spec_.n_obj > 1 and np.isfinite(front).all() else 0
        picked = greedy_hvi(scale(mu), front_n, ref, min(self.n_exploit_, q - n_spread), weights=pof,
                            X_cand=U_cand, X_taken=U_all, min_dist=self.min_dist)
        if n_spread:
            picked += self._spread_picks(mu, pof, U_cand, picked, front, lo, n_spread)
        if len(picked) < q and self.kappa > 0:
            lcb = mu - self.kappa * sd
            taken = np.vstack([U_all, U_cand[picked]]) if picked else U_all
            believed = np.vstack([front_n, scale(mu[picked])]) if picked else front_n
            believed = believed[nondominated_mask(believed)] if len(believed) else believed
            cand = np.setdiff1d(np.arange(len(U_cand)), picked)
            more = greedy_hvi(scale(lcb[cand]), believed, ref, q - len(picked), weights=pof[cand],
                              X_cand=U_cand[cand], X_taken=taken, min_dist=self.min_dist)
            picked += [int(cand[i]) for i in more]
        U_new = U_cand[picked] if picked else np.zeros((0, self.space_.n_var))
        pF, pS = mu[picked], sd[picked]
        if len(picked) < q:  # nothing improves: fill with space-filling points, predicted too
            U_fill = self._space_fill(q - len(picked), np.vstack([U_all, U_new]), it)
            pf = self.surrogates_.predict(U_fill)
            U_new = np.vstack([U_new, U_fill])
            pF, pS = np.vstack([pF, pf["F"]]), np.vstack([pS, pf["F_std"]])
        return U_new, (pF, pS)

    def _spread_picks(self, mu, pof, U_cand, picked, front, lo, n):
        """Candidates on reference directions not covered by the front (nor by ``picked``)."""
        # a lattice of about half the evaluations made so far: the study does not depend on its budget,
        # so its front after 100 evaluations is the same whether the budget is 100 or 200
        self.ref_dirs_ = reference_directions(self.spec_.n_obj, max((self._spent() + n) // 2, self.spec_.n_obj))
        nadir = front.max(axis=0)
        span = np.where(nadir - lo > 1e-12, nadir - lo, 1.0)
        covered = np.vstack([front, mu[picked]]) if picked else front
        rest = np.setdiff1d(np.arange(len(U_cand)), picked)
        taken = np.vstack([self._U(), U_cand[picked]]) if picked else self._U()
        more = spread_pick((mu[rest] - lo) / span, (covered - lo) / span, self.ref_dirs_, n, weights=pof[rest],
                           X_cand=U_cand[rest], X_taken=taken, min_dist=self.min_dist)
        return [int(rest[i]) for i in more]

    def _local_candidates(self, it, per_point=8):
        """Gaussian perturbations (``local_sigma``, unit cube) of the verified front's designs."""
        F, _, valid, _ = archive_arrays(self.spec_, self.archive_)
        if not valid.any():
            return np.zeros((0, self.space_.n_var))
        U = self._U()[valid][nondominated_mask(F[valid])]
        rng = np.random.default_rng(self._seed(7000 + it))
        U = U[rng.permutation(len(U))[:30]]
        C = np.repeat(U, per_point, axis=0) + self.local_sigma * rng.standard_normal((len(U) * per_point, U.shape[1]))
        return np.clip(C, 0.0, 1.0)

    def _pof(self, p):
        """Probability of feasibility: numeric-constraint surrogates times the classifier."""
        pof = np.asarray(p["p_feasible"], dtype=float).copy()
        if p["G"].shape[1]:
            pof *= np.prod(norm.cdf(-p["G"] / np.maximum(p["G_std"], 1e-12)), axis=1)
        return pof

    def _space_fill(self, n, U_taken, it):
        C = self._lhs(max(50 * n, 200), k=5000 + it)
        out = []
        for _ in range(n):
            dist = min_distance(C, np.vstack([U_taken] + out) if out else U_taken)
            i = int(np.argmax(dist))
            out.append(C[i:i + 1])
            C = np.delete(C, i, axis=0)
        return np.vstack(out)
