"""Infill strategies: which designs a study sends to the true function (pymoo's *algorithm*).

The interface (:class:`InfillStrategy`) is small: ``setup(study)`` before the study starts
(validate the settings, reset the state), ``reserve(study)`` evaluations kept for the end,
``propose(study, iteration, q) -> (U, (mu, std))``: at most ``q`` designs in the unit cube with
the surrogate's predicted objectives (minimised sign) and their standard deviations, and
``finish(study, iteration)`` after the loop, to spend the reserve. The study is seen through
its public attributes (see :mod:`surromiss.optimize.base`). :class:`Infill` is the dynamic
study's default, :class:`StaticInfill` the static study's single batch.
"""

from __future__ import annotations

import numpy as np
from pymoo.algorithms.moo.nsga3 import NSGA3
from pymoo.algorithms.soo.nonconvex.ga import GA
from pymoo.optimize import minimize
from scipy.stats import norm

from surromiss.errors import ConfigError
from surromiss.optimize.base import _int
from surromiss.optimize.indicators import (greedy_hvi, hypervolume, min_distance, nondominated_mask, objective_floors,
                                           reference_directions, spread_pick)
from surromiss.optimize.polish import polish_candidates
from surromiss.optimize.problems import SurrogateProblem, archive_arrays
from surromiss.optimize.search import nsga2


#: below this error of the last two batches' predictions (mean, relative to each objective's range)
#: the infill stops exploring (:meth:`Infill.exploring`); see the Infill's ``explore_tol``
EXPLORE_TOL = 0.01
#: the last share of the budget that only exploits (:meth:`Infill.exploiting_late`); see the Infill's ``exploit_share``
EXPLOIT_SHARE = 0.25
#: below this hypervolume gain of the last two batches (relative) a constrained study probes (:meth:`Infill.stalled`);
#: see the Infill's ``stall_tol``
STALL_TOL = 1e-3
#: the probe's candidates: NSGA-II on the means under ``mean - UNCONSTRAINED_G_KAPPA * std <= 0``, no constraint in
#: effect away from the samples
UNCONSTRAINED_G_KAPPA = 1e6


def _float(name, value, owner):
    if not isinstance(value, (int, float)) or isinstance(value, bool) or not np.isfinite(value) or value < 0:
        raise ConfigError(f"The '{name}' parameter of {owner} must be a finite float >= 0, got {value!r}.")
    return float(value)


class InfillStrategy:
    """Base of the infill strategies; subclasses implement :meth:`propose`.

    Parameters
    ----------
    batch_size : int, default 5
        Designs per iteration (the surrogates are refitted after each batch).
    """

    def __init__(self, batch_size=5):
        self.batch_size = batch_size

    def setup(self, study):
        """Validate the settings for ``study`` and reset the state of a previous run."""
        self.batch_size_ = _int("batch_size", self.batch_size, 1, type(self).__name__)

    def reserve(self, study):
        """True evaluations kept for :meth:`finish` (0 by default)."""
        return 0

    def propose(self, study, iteration, q):
        """``(U, (mu, std))``: at most ``q`` unit-cube designs and their predicted objectives."""
        raise NotImplementedError

    def finish(self, study, iteration):
        """Spend the reserve after the infill loop (nothing by default)."""


class _SurrogateSearch(InfillStrategy):
    """NSGA-II (:func:`~surromiss.optimize.search.nsga2`; GA for one objective, NSGA-III on request) on the surrogates, warm-started."""

    def __init__(self, batch_size=5, pop_size=100, n_gen=60):
        super().__init__(batch_size)
        self.pop_size, self.n_gen = pop_size, n_gen

    def setup(self, study):
        super().setup(study)
        o = type(self).__name__
        self.pop_size_ = _int("pop_size", self.pop_size, 4, o)
        self.n_gen_ = _int("n_gen", self.n_gen, 1, o)
        self.last_pop_ = None
        self.last_pops_ = {}

    def candidates(self, study, iteration, kappa=0.0, g_kappa=0.0, nsga3=False, slot="mean"):
        """Final population (unit cube) of the surrogate optimiser.

        With ``nsga3=True`` and 3 or more objectives, NSGA-III on a Das-Dennis lattice of at most
        ``pop_size`` directions is used instead, so that the population spreads along the front.
        Each ``slot`` (e.g. the means, the lower confidence bounds) is warm-started from its own
        previous population.
        """
        space, spec, archive = study.space_, study.spec_, study.archive_
        problem = SurrogateProblem(study.surrogates_, space, kappa=kappa, g_kappa=g_kappa)
        F, _, valid, _ = archive_arrays(spec, archive)
        X0 = archive.X[valid]
        if len(X0):
            X0 = X0[nondominated_mask(F[valid])][: self.pop_size_ // 2]
        n_rest = self.pop_size_ - len(X0)
        prev = self.last_pops_.get(slot)
        if prev is not None and len(prev):  # warm start: the previous surrogate front goes on
            order = np.random.default_rng(study.seed_for(iteration)).permutation(len(prev))
            rest = space.from_unit(prev[order[:n_rest]])
            if len(rest) < n_rest:
                rest = np.vstack([rest, space.from_unit(study.lhs(n_rest - len(rest), k=iteration))])
        else:
            rest = space.from_unit(study.lhs(n_rest, k=iteration))
        sampling = np.vstack([X0, rest]) if len(X0) else rest
        m = spec.n_obj
        seed = study.seed_for(iteration) if slot == "mean" else study.seed_for(iteration) + 500_000
        if m >= 2 and not (nsga3 and m >= 3):  # pymoo's NSGA-II on arrays (the same population, a fraction of the CPU)
            X, _, _ = nsga2(lambda X: problem.evaluate(X, return_values_of=["F", "G"]), space.xl, space.xu, sampling,
                            self.n_gen_, seed=seed, pop_size=self.pop_size_)
        else:
            if m >= 3:
                algo = NSGA3(ref_dirs=reference_directions(m, self.pop_size_), pop_size=self.pop_size_,
                             sampling=sampling, eliminate_duplicates=False)
            else:
                algo = GA(pop_size=self.pop_size_, sampling=sampling, eliminate_duplicates=False)
            X = minimize(problem, algo, ("n_gen", self.n_gen_), seed=seed, verbose=False, save_history=False).pop.get("X")
        U = space.to_unit(np.clip(X, space.xl, space.xu))
        self.last_pops_[slot] = U
        if slot == "mean":
            self.last_pop_ = U
        return U


class Infill(_SurrogateSearch):
    """The dynamic study's infill: hypervolume improvement of the surrogates' predictions.

    Each iteration: NSGA-II on the surrogate means and (``explore``) on their lower confidence
    bounds ``mean - kappa * std``, ``kappa`` falling with the iterations; the candidates polished
    along their rays towards the surrogate front; a batch picked by hypervolume improvement (of
    the means for exploitation, of the lower confidence bounds for exploration; predictions
    clipped at the objectives' floors), weighted by the probability of feasibility and at a
    minimum distance from the samples, ``n_diverse`` of it far from the samples and from the
    front (:meth:`_diverse_picks`), optionally part of it on reference directions the verified
    front does not cover yet (then from NSGA-III candidates). Kursawe (disconnected front),
    100 evaluations, seed 1: 0.58 without exploration, 0.78 with the bound candidates, 0.92
    with the diverse pick too (benchmarks/bench_sbo.py).

    With numeric constraints, exploitation sees them through the surrogate set's second
    constraint models, on the design and the objectives (``SurrogateSet.g_exploit_model``,
    :class:`~surromiss.optimize.models.ObjectiveInputs`, ``CONSTRAINT_OBJECTIVES``): a third
    NSGA-II on the means runs under them, not optimistic (``g_kappa = 0``,
    :meth:`_exploit_candidates`; its candidates join after the polish, which follows the design's
    models), and the picks by the means are weighted by their probability of feasibility; the
    other searches and picks keep the design's models. MW7 with 6 variables, 100 evaluations,
    seeds 0-5: 0.881 before, 0.919 with the weights alone, 0.927 with the candidates too (polished
    as the others: 0.927, 11.7 s CPU a run; unpolished: 0.928, 8.0 s, every piece on every seed,
    on 2 of 6 before); C2DTLZ2 0.877 -> 0.989 (seed 5 had lost two pieces, 0.338; CPU 4.0 -> 5.9
    s). Tried: the means' own search under them instead of beside it
    (optimistic, ``g_kappa``): MW7 0.925, but C2DTLZ2 lost a piece on seeds 1 and 3; the
    lower-bound or the diverse picks weighted by them too: MW7 0.903 / 0.912 (bench_sbo.py).

    Parameters
    ----------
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
    g_kappa : float, default 1.0
        Candidates are searched under optimistic constraints ``mean - g_kappa * std <= 0`` (regions
        whose feasibility is uncertain stay open); the probability of feasibility then weighs them.
    n_spread : int or None
        How many infill points per iteration go to the reference directions (Das-Dennis lattice of
        about half the evaluations made so far, from the front's ideal point) that the verified front
        does not cover yet, one per direction, nearest to the predicted front (default 0); the others
        are picked by hypervolume improvement. When > 0 (and 3+ objectives), the candidates come
        from NSGA-III rather than NSGA-II. DTLZ2 hypervolume ratio, budget 100: before polishing
        and floors 0.814 without, 0.840 with ``batch_size // 2``; with them, 0.893 without and
        0.878 with 2 of 5 (benchmarks/bench_sbo.py).
    polish : bool, default True
        With 2 or more objectives, the surrogate-optimiser's candidates are also polished along
        their rays towards the surrogate front (:func:`~surromiss.optimize.polish.polish_candidates`)
        and both versions compete for the infill. DTLZ2, budget 100: 0.872 without, 0.881 with.
    local_sigma : float, default 0.0
        If > 0, Gaussian perturbations of the verified front's designs join the candidates.
    refine : bool, default True
        Single-objective studies end with trust-region SQP steps on the surrogate
        (:func:`~surromiss.optimize.refine.trust_region_refine`), on up to 10 evaluations kept.
    pop_size, n_gen : int, default 100, 60
        NSGA-II settings on the surrogates.
    explore : bool or None
        Candidates also from a second NSGA-II on the lower confidence bounds
        ``mean - kappa_at(iteration) * std`` (optimistic where the surrogate is uncertain), so that
        the picks can reach a region the means get wrong (a piece of a disconnected front no
        sample is near yet). Default: on with two objectives.
    n_diverse : int or None
        Picks per batch chosen for distance from the samples in design space times the distance of
        their predicted means from the verified front in objective space, among the candidates
        that are probably feasible and whose lower bound the front does not dominate (default 1
        with two objectives, 0 otherwise).
    kappa_decay : float, default 4.0
        The lower-bound factor falls with the iterations, ``kappa / sqrt(1 + (it - 1) / kappa_decay)``
        (:meth:`kappa_at`; 0: constant): exploration first, exploitation later, independent of the
        budget. No reference point is needed: without one the box the picks improve is the
        objectives seen; given one (``ref_point``), it bounds the box.
    explore_tol : float, default 0.01 (``EXPLORE_TOL``)
        The lower-bound candidates and the diverse picks are used only while the surrogate's
        predictions of the last two batches were off by more than this (mean error over each
        objective's extent on the verified front, :meth:`exploring`), or while that front has a
        single point (ZDT2 with 30 variables, seed 2: stuck at 0.20 on its f1 = 0 end, its
        corner predicted exactly); once they are accurate, the batch goes to the
        means and the lower bounds of the mean candidates (the exploitation of before). Errors
        of the batches (over the objectives' range), budget 100: ZDT1 below 0.01 from about 50
        evaluations, Kursawe 0.04 - 0.4 until about 70 and 0.012 - 0.056 after. Over the range
        seen, the errors of ZDT1 with 30 variables look small early (the initial sample's
        objectives span far more than the front), hence over the front's extent. C2DTLZ2 seed 0,
        hypervolume ratio at 100: 0.964 exploring always, 0.968 with the gate over the range,
        0.976 over the front's extent, 0.983 never exploring (``explore=False, n_diverse=0``;
        half the CPU time) (bench_sbo.py).
    exploit_share : float in [0, 1], default 0.25 (``EXPLOIT_SHARE``)
        The last share of the budget only exploits (:meth:`exploiting_late`): its batches go to
        the hypervolume improvement of the means alone, no lower-bound candidates and no diverse
        pick, to fill the gaps of the verified front (0: off). Two objectives only (with three or
        more the infill exploits by its means already). Budget 100, seeds 0 1 2, without -> with
        (bench_sbo.py, benchmarks/results/sbo_s8_kursawe(_share0).json): Kursawe 0.825 -> 0.850
        (seeds 0 - 8: 0.739 -> 0.758), ZDT1 0.9859 -> 0.9865, ZDT2 0.9807 -> 0.9832, C2DTLZ2
        0.9796 -> 0.9839, ZDT1-30 0.9732 -> 0.9797, ZDT2-30 0.9730 -> 0.9770, MW7-6 0.7943 ->
        0.7934, DTLZ2 0.8877 unchanged; a last 40 % gave Kursawe the same 0.758 on seeds 0 - 8.
    lcb_patience : int, default 2
        Once the last ``lcb_patience`` lower-bound picks all missed the verified front
        (:meth:`lcb_spent`; 0: never), the picks of a batch that went to the lower bounds go to
        the means. Budget 100, seeds 0-2, 0 / 2 / 3: ZDT1 (10 variables) 0.9859 / 0.9888 /
        0.9858 (seeds 0-9: 0.9842 / 0.9879 / 0.9869), ZDT2 0.9807 / 0.9856 / 0.9850, C2DTLZ2
        0.9796 / 0.9856 / 0.9834, ZDT1-30 0.9742 / 0.9755 / 0.9717, ZDT2-30 0.9676 / 0.9747 /
        0.9727, Kursawe 0.8249 / 0.8481 / 0.8500 (every seed on every piece with 2 and 3), MW7-6
        and DTLZ2 unchanged (benchmarks/results/sbo_s8_zdt1*.json).
    stall_tol : float or None, default 0.001 (``STALL_TOL``)
        With numeric constraints: once the last two batches added at most this share of the
        verified front's hypervolume (:meth:`stalled`), a batch gives one place (a lower-bound
        one, or a mean one once those are given up) to a *probe*: the candidate of NSGA-II on
        the means with the constraint models left out (:data:`UNCONSTRAINED_G_KAPPA`) whose
        predicted means improve the front most, whatever the constraint models say of it. A
        constraint model that is confidently wrong (a piece of the feasible front it calls
        infeasible, so no weighted pick goes there) is tested this way; a feasible probe opens
        the piece. None: no probe. C2DTLZ2, budget 100, seeds 0-17 (bench_sbo.py; the
        unconstrained problems are unchanged to the last bit): 0.9322 without, 0.9830 with
        (seed 5 0.338 -> 0.975, seed 10 0.664 -> 0.948, every seed on every piece; seeds 0-2
        unchanged); MW7 with 6 variables 0.8732 without, 0.8606 with (seeds 0-2 0.8895 ->
        0.8870); a tolerance of 0.01 gave C2DTLZ2 0.9835 on seeds 0-8. With the constraint
        models on the objectives too (``CONSTRAINT_OBJECTIVES``), seeds 0-17: C2DTLZ2 0.9622
        without (three seeds had lost a piece) and 0.9881 with, MW7-6 0.9165 and 0.9211
        (benchmarks/results/sbo_s9_merged*_18seeds.json).
    probe_patience : int, default 2
        The probes are given up once the last ``probe_patience`` of them came back infeasible
        (0: never).

    Attributes
    ----------
    n_exploit_, n_spread_, n_diverse_ : int
        The resolved counts.
    explore_ : bool
    explored_ : list of (bool, float or None)
        Per iteration, whether it explored and the error that decided it (:meth:`exploring`).
    lcb_patience_ : int
    lcb_hits_ : list of bool
        Per lower-bound pick (checked at the next iteration, only with ``lcb_patience > 0``),
        whether it was a hit (not feasible and dominated, :meth:`lcb_spent`).
    stall_tol_ : float or None
    probe_patience_ : int
    probed_ : list of bool
        Per iteration, whether the batch had a probe (:meth:`probing`).
    probe_hits_ : list of bool
        Per probe (checked at the next stall), whether its true evaluation was feasible.
    ref_dirs_ : array
        Reference directions of the last spread pick (only with ``n_spread > 0``).
    refine_steps_ : list of dict
        Trust-region steps of the final refinement.
    """

    def __init__(self, batch_size=5, n_exploit=None, kappa=2.0, min_dist=1e-3, g_kappa=1.0, n_spread=None,
                 polish=True, local_sigma=0.0, refine=True, pop_size=100, n_gen=60, explore=None, n_diverse=None,
                 kappa_decay=4.0, explore_tol=EXPLORE_TOL, exploit_share=EXPLOIT_SHARE, lcb_patience=2,
                 stall_tol=STALL_TOL, probe_patience=2):
        super().__init__(batch_size, pop_size, n_gen)
        self.lcb_patience, self.stall_tol, self.probe_patience = lcb_patience, stall_tol, probe_patience
        self.n_exploit, self.kappa, self.min_dist, self.g_kappa = n_exploit, kappa, min_dist, g_kappa
        self.n_spread, self.polish, self.local_sigma, self.refine = n_spread, polish, local_sigma, refine
        self.explore, self.n_diverse, self.kappa_decay = explore, n_diverse, kappa_decay
        self.explore_tol, self.exploit_share = explore_tol, exploit_share

    def setup(self, study):
        super().setup(study)
        o = type(self).__name__
        many = study.spec_.n_obj >= 3
        if self.n_exploit is None:
            self.n_exploit_ = self.batch_size_ if many else max(1, self.batch_size_ - 2)
        else:
            self.n_exploit_ = _int("n_exploit", self.n_exploit, 0, o)
        self.n_spread_ = 0 if self.n_spread is None else _int("n_spread", self.n_spread, 0, o)
        two = study.spec_.n_obj == 2
        self.explore_ = two if self.explore is None else bool(self.explore)
        self.n_diverse_ = (1 if two else 0) if self.n_diverse is None else _int("n_diverse", self.n_diverse, 0, o)
        self.lcb_patience_ = _int("lcb_patience", self.lcb_patience, 0, o)
        for key in ("kappa", "min_dist", "g_kappa", "local_sigma", "kappa_decay", "explore_tol"):
            _float(key, getattr(self, key), o)
        share = self.exploit_share
        if isinstance(share, bool) or not isinstance(share, (int, float)) or not 0 <= share <= 1:
            raise ConfigError(f"The 'exploit_share' parameter of {o} must be a float in [0, 1], got {share!r}.")
        for attr in ("ref_dirs_", "refine_steps_"):
            self.__dict__.pop(attr, None)
        self.explored_ = []
        self.lcb_hits_ = []
        self.stall_tol_ = None if self.stall_tol is None else _float("stall_tol", self.stall_tol, o)
        self.probe_patience_ = _int("probe_patience", self.probe_patience, 0, o)
        self.probed_, self.probe_hits_ = [], []
        self._probe_pending = np.zeros((0, study.space_.n_var))
        self._lcb_pending = np.zeros((0, study.space_.n_var))

    def reserve(self, study):
        if study.spec_.n_obj != 1 or not self.refine:
            return 0
        return int(min(10, max(0, (study.budget_ - study.n_init_) // 5)))

    def finish(self, study, iteration):
        if self.reserve(study):
            from surromiss.optimize.refine import trust_region_refine

            self.refine_steps_ = trust_region_refine(study, iteration)
            study.fit_surrogates()

    def kappa_at(self, iteration):
        """The lower-confidence-bound factor of ``iteration``: ``kappa / sqrt(1 + (iteration - 1) / kappa_decay)``.

        It falls as evaluations are spent (from ``kappa`` at the first infill to half of it after
        ``3 kappa_decay`` more iterations), so the study explores first and exploits later; it
        depends on the iteration, not on the budget, so a larger budget does not change the
        first evaluations.
        """
        if not self.kappa_decay:
            return self.kappa
        return self.kappa / np.sqrt(1.0 + max(iteration - 1, 0) / self.kappa_decay)

    def exploiting_late(self, study):
        """Whether the study is in the last ``exploit_share`` of its budget (then it only exploits).

        ``spent >= budget - round(exploit_share * budget)``; the batches of that last share go to
        the hypervolume improvement of the means alone (no lower-bound candidates, no diverse
        pick), to fill the verified front's gaps. The evaluations before it do not depend on the
        budget. With three or more objectives the infill exploits by its means already.
        """
        return bool(self.exploit_share) and study.spent() >= study.budget_ - round(self.exploit_share * study.budget_)

    def lcb_spent(self, study):
        """Whether the lower-bound picks are given up: the last ``lcb_patience`` of them all missed the front.

        Each lower-bound pick of a batch (:meth:`propose`, the picks after those of the means,
        the spread and the diverse ones) is checked at the next iteration: a miss if its true
        evaluation is feasible and dominated by the verified front, else a hit (``lcb_hits_``;
        an infeasible or failed one explored the edge of the feasible region: with misses
        counted infeasible too, MW7 with 6 variables, seeds 0-2, fell from 0.7943 to 0.7735). Once the last
        ``lcb_patience`` picks (``0``: never) all missed, the remaining picks of every batch go to
        hypervolume improvement of the means: on a front the means predict well, the lower
        bounds point where the surrogate is uncertain, off the front (ZDT1, 10 variables, budget
        100, seeds 0-2: 0 to 8 of the 31 lower-bound and diverse picks of a run on its final
        front, against 11 to 15 of 16 for each of the three picks by the means; the first
        lower-bound picks hit while the front is still poor).
        """
        k = self.lcb_patience_
        if not k:
            return False
        if len(self._lcb_pending):
            F, _, valid, _ = archive_arrays(study.spec_, study.archive_)
            U = study.unit_X()
            on_front = ~valid  # an infeasible (or failed) pick learnt the feasible region's edge: not a miss
            on_front[np.flatnonzero(valid)[nondominated_mask(F[valid])]] = True
            self.lcb_hits_ += _outcomes_at(self._lcb_pending, U, on_front)
            self._lcb_pending = self._lcb_pending[:0]
        return len(self.lcb_hits_) >= k and not any(self.lcb_hits_[-k:])

    def exploring(self, history, span=None):
        """Whether this iteration explores: the last batches' predictions were off by more than ``explore_tol``.

        The error of a batch is the mean absolute error of its predicted objectives (the
        history's ``infill_abs_error``) over ``span``, each objective's extent on the verified
        front (without it: over the objectives' range seen, ``infill_rel_error_mean``), the
        larger of the last two batches (one accurate batch after a poor one is not enough);
        before the first infill batch, or without a measured error, the study explores.
        ``explore_tol = 0`` explores always.
        """
        return self._explores(self.batch_error(history, span))

    def _explores(self, err):
        return err is None or err > self.explore_tol

    @staticmethod
    def batch_error(history, span=None):
        """The larger error of the last two infill batches (see :meth:`exploring`), None before any."""
        errors = []
        for h in history:
            if h.get("iteration", 0) < 1:
                continue
            if span is not None and h.get("infill_abs_error") is not None:
                errors.append(float(np.mean(np.asarray(h["infill_abs_error"], dtype=float) / span)))
            elif h.get("infill_rel_error_mean") is not None:
                errors.append(float(h["infill_rel_error_mean"]))
        return max(errors[-2:]) if errors else None

    @staticmethod
    def front_span(F, valid):
        """Each objective's extent on the verified front (the range of all finite values where it is 0)."""
        Fin = F[np.all(np.isfinite(F), axis=1)]
        if not len(Fin):
            return None
        wide = np.ptp(Fin, axis=0)
        span = np.ptp(F[valid][nondominated_mask(F[valid])], axis=0) if valid.any() else wide
        span = np.where(span > 1e-12, span, wide)
        return np.where(span > 1e-12, span, 1.0)

    def propose(self, study, iteration, q):
        spec, sur = study.spec_, study.surrogates_
        kappa = self.kappa_at(iteration)
        F, _, valid, _ = archive_arrays(spec, study.archive_)
        if valid.any():
            front = F[valid][nondominated_mask(F[valid])]
        else:  # nothing feasible yet: aim at feasibility, measured from the best objectives seen
            front = np.full((1, F.shape[1]), np.inf)
        err = self.batch_error(study.history_, self.front_span(F, valid))
        # a verified front of one point (a ZDT2 run collapsed to its f1 = 0 end) has no extent to
        # measure the errors against: predicting that one corner well is no reason to stop exploring
        late = self.exploiting_late(study)
        explore = (len(front) < 2 or self._explores(err)) and not late
        self.explored_.append((explore, err))
        U_cand = self.candidates(study, iteration, g_kappa=self.g_kappa, nsga3=self.n_spread_ > 0)
        if self.explore_ and explore and kappa > 0:  # where the means may be wrong: NSGA-II on the lower bounds
            U_cand = np.vstack([U_cand, self.candidates(study, iteration, kappa=kappa, g_kappa=self.g_kappa,
                                                        slot="lcb")])
        if self.local_sigma:
            U_cand = np.vstack([U_cand, self._local_candidates(study, iteration)])
        probe = self.probing(study, F, valid)
        self.probed_.append(probe)
        n_free0 = len(U_cand)
        if probe:  # the means' front with the constraint models left out: a test of what they call infeasible
            U_cand = np.vstack([U_cand, self.candidates(study, iteration, g_kappa=UNCONSTRAINED_G_KAPPA, slot="free")])
        n_free1 = len(U_cand)
        Fin = F[np.all(np.isfinite(F), axis=1)]
        lo = front.min(axis=0) if np.isfinite(front).all() else Fin.min(axis=0)
        # without a reference point the box is set by everything seen, not by the front alone: a
        # front that covers a corner of the objective space must still gain by growing towards the
        # other corners (infeasible samples included: they tell how wide the objective space is)
        hi = Fin.max(axis=0)
        if study.ref_point is not None:  # the user's reference point bounds the box the infill improves
            hi = lo + (study.ref_point_min() - lo) / 1.1
        span = np.where(hi - lo > 1e-12, hi - lo, np.maximum(np.abs(hi), 1.0))
        if self.polish and spec.n_obj > 1:
            U_pol, improved = polish_candidates(sur, U_cand, ideal=lo, span=span, g_kappa=self.g_kappa)
            U_cand = np.vstack([U_cand, U_pol[improved]])
        U_cand = np.vstack([U_cand, self._exploit_candidates(study, iteration)])  # constraints seen with the objectives
        p = sur.predict(U_cand)
        mu, sd = p["F"], p["F_std"]
        U_all = study.unit_X()
        mu = np.maximum(mu, objective_floors(F, U_all))  # an overshoot below a floor is no gain
        scale = lambda A: (A - lo) / span  # noqa: E731
        ref = np.full(F.shape[1], 1.1)
        pof = probability_of_feasibility(p)
        front_n = scale(front) if np.isfinite(front).all() else np.zeros((0, F.shape[1]))
        n_spread = min(self.n_spread_, q) if spec.n_obj > 1 and np.isfinite(front).all() else 0
        n_diverse = min(self.n_diverse_, max(q - 1, 0)) if spec.n_obj > 1 and explore else 0
        # the last share of the budget, or lower-bound picks that missed the front lcb_patience times in a
        # row: the means take the places of the lower-bound picks
        given_up = self.lcb_spent(study)
        n_probe = min(1, max(q - n_spread - n_diverse - 1, 0)) if probe else 0
        n_mean = q - n_spread - n_diverse - n_probe if (late or given_up) else \
            min(self.n_exploit_, q - n_spread - n_diverse - n_probe)
        picked = []
        if n_probe:  # by the means' hypervolume improvement alone (the failure classifier still weighs it)
            fc = np.arange(n_free0, n_free1)
            more = greedy_hvi(scale(mu[fc]), front_n, ref, n_probe,
                              weights=np.asarray(p["p_feasible"], dtype=float)[fc],
                              X_cand=U_cand[fc], X_taken=U_all, min_dist=self.min_dist)
            picked = [int(fc[i]) for i in more]
            self._probe_pending = U_cand[picked]
        taken0 = np.vstack([U_all, U_cand[picked]]) if picked else U_all
        believed0 = np.vstack([front_n, scale(mu[picked])]) if picked else front_n
        # constraint models that also see the objectives weigh the picks by the means (CONSTRAINT_OBJECTIVES)
        pof_mean = probability_of_feasibility(p, exploit=True)
        picked += greedy_hvi(scale(mu), believed0, ref, n_mean, weights=pof_mean,
                             X_cand=U_cand, X_taken=taken0, min_dist=self.min_dist)
        if n_spread:
            picked += self._spread_picks(study, mu, pof, U_cand, picked, front, lo, n_spread)
        lcb = mu - kappa * sd
        if n_diverse:
            picked += self._diverse_picks(scale(mu), scale(lcb), pof, U_cand, U_all, front_n, picked, n_diverse)
        if len(picked) < q and kappa > 0:
            taken = np.vstack([U_all, U_cand[picked]]) if picked else U_all
            believed = np.vstack([front_n, scale(mu[picked])]) if picked else front_n
            believed = believed[nondominated_mask(believed)] if len(believed) else believed
            cand = np.setdiff1d(np.arange(len(U_cand)), picked)
            more = greedy_hvi(scale(lcb[cand]), believed, ref, q - len(picked), weights=pof[cand],
                              X_cand=U_cand[cand], X_taken=taken, min_dist=self.min_dist)
            picked += [int(cand[i]) for i in more]
            self._lcb_pending = U_cand[cand[more]] if more else self._lcb_pending
        U_new = U_cand[picked] if picked else np.zeros((0, study.space_.n_var))
        pF, pS = mu[picked], sd[picked]
        if len(picked) < q:  # nothing improves: fill with space-filling points, predicted too
            U_fill = self._space_fill(study, q - len(picked), np.vstack([U_all, U_new]), iteration)
            pf = sur.predict(U_fill)
            U_new = np.vstack([U_new, U_fill])
            pF, pS = np.vstack([pF, pf["F"]]), np.vstack([pS, pf["F_std"]])
        return U_new, (pF, pS)

    def probing(self, study, F, valid):
        """Whether this batch has a probe: constraints, a stalled front (:meth:`stalled`), probes not given up.

        Only with two or more objectives and numeric constraints (without constraints the probe
        would be a pick by the means like the others) and with ``stall_tol`` not None. Each
        probe is checked when the next stall is: a hit if its true evaluation is feasible
        (``probe_hits_``); once the last ``probe_patience`` probes were all infeasible, there
        are no more (0: never given up).
        """
        if self.stall_tol_ is None or study.spec_.n_obj < 2 or not study.spec_.numeric_constraints:
            return False
        if not self.stalled(study, F, valid):
            return False
        if len(self._probe_pending):
            self.probe_hits_ += _outcomes_at(self._probe_pending, study.unit_X(), valid)
            self._probe_pending = self._probe_pending[:0]
        k = self.probe_patience_
        return not (k and len(self.probe_hits_) >= k and not any(self.probe_hits_[-k:]))

    def stalled(self, study, F, valid):
        """Whether the last two batches added at most ``stall_tol`` of the verified front's hypervolume.

        Hypervolume of the feasible non-dominated points, objectives normalised by the range of
        all finite objectives seen (infeasible ones included), reference 1.1; the front now
        against the front without the last ``2 batch_size`` evaluations (False while those
        would reach into the initial sample or leave no feasible point).
        """
        k = 2 * self.batch_size_
        n = len(F)
        if n - k < study.n_init_ or not valid[: n - k].any():
            return False
        Fin = F[np.all(np.isfinite(F), axis=1)]
        lo, hi = Fin.min(axis=0), Fin.max(axis=0)
        span = np.where(hi - lo > 1e-12, hi - lo, 1.0)
        ref = np.full(F.shape[1], 1.1)

        def hv(rows):
            Fv = (F[rows] - lo) / span
            return hypervolume(Fv[nondominated_mask(Fv)], ref)
        idx = np.flatnonzero(valid)
        now, before = hv(idx), hv(idx[idx < n - k])
        return bool(now - before <= self.stall_tol_ * max(now, 1e-12))

    def _exploit_candidates(self, study, iteration):
        """NSGA-II on the means under the constraint models on the design and the objectives, not optimistic.

        Only when the surrogate set has them (``SurrogateSet.g_exploit_model``, numeric constraints
        and ``CONSTRAINT_OBJECTIVES``): a population of its own (slot ``"exploit"``), searched
        with ``g_kappa = 0`` (exploitation should be safe; the optimistic searches explore).
        """
        sur = study.surrogates_
        if getattr(sur, "g_exploit_model", None) is None:
            return np.zeros((0, study.space_.n_var))
        with sur.exploiting():
            return self.candidates(study, iteration, slot="exploit")

    def _diverse_picks(self, mu_n, lcb_n, pof, U_cand, U_all, front_n, picked, n):
        """Candidates far from the samples in design space and from the front in objective space.

        Eligible: probably feasible (``pof >= 0.5``) and with a lower bound the front (and the
        picks so far) does not dominate; the score is the distance (unit cube, over ``sqrt(d)``)
        to the nearest sample or pick times the distance (normalised objectives) of the
        predicted mean to the nearest front point or pick. A region the means get wrong (a
        piece of a disconnected front no sample is near) is reached this way.
        """
        out = []
        taken_U = np.vstack([U_all, U_cand[picked]]) if picked else U_all
        taken_F = np.vstack([front_n, mu_n[picked]]) if picked else front_n
        for _ in range(n):
            ok = pof >= 0.5
            if len(taken_F):
                dom = np.all(taken_F[None, :, :] <= lcb_n[:, None, :], axis=2) & \
                    np.any(taken_F[None, :, :] < lcb_n[:, None, :], axis=2)
                ok &= ~dom.any(axis=1)
            dX = min_distance(U_cand, taken_U) / np.sqrt(U_cand.shape[1])
            ok &= dX > self.min_dist
            if picked or out:
                ok[np.asarray(picked + out, dtype=int)] = False
            if not ok.any():
                break
            dF = min_distance(mu_n, taken_F) if len(taken_F) else np.ones(len(mu_n))
            score = np.where(ok, dX * dF, -np.inf)
            i = int(np.argmax(score))
            out.append(i)
            taken_U = np.vstack([taken_U, U_cand[i:i + 1]])
            taken_F = np.vstack([taken_F, mu_n[i:i + 1]])
        return out

    def _spread_picks(self, study, mu, pof, U_cand, picked, front, lo, n):
        """Candidates on reference directions not covered by the front (nor by ``picked``)."""
        # a lattice of about half the evaluations made so far: the study does not depend on its budget,
        # so its front after 100 evaluations is the same whether the budget is 100 or 200
        m = study.spec_.n_obj
        self.ref_dirs_ = reference_directions(m, max((study.spent() + n) // 2, m))
        nadir = front.max(axis=0)
        span = np.where(nadir - lo > 1e-12, nadir - lo, 1.0)
        covered = np.vstack([front, mu[picked]]) if picked else front
        rest = np.setdiff1d(np.arange(len(U_cand)), picked)
        taken = np.vstack([study.unit_X(), U_cand[picked]]) if picked else study.unit_X()
        more = spread_pick((mu[rest] - lo) / span, (covered - lo) / span, self.ref_dirs_, n, weights=pof[rest],
                           X_cand=U_cand[rest], X_taken=taken, min_dist=self.min_dist)
        return [int(rest[i]) for i in more]

    def _local_candidates(self, study, it, per_point=8):
        """Gaussian perturbations (``local_sigma``, unit cube) of the verified front's designs."""
        F, _, valid, _ = archive_arrays(study.spec_, study.archive_)
        if not valid.any():
            return np.zeros((0, study.space_.n_var))
        U = study.unit_X()[valid][nondominated_mask(F[valid])]
        rng = np.random.default_rng(study.seed_for(7000 + it))
        U = U[rng.permutation(len(U))[:30]]
        C = np.repeat(U, per_point, axis=0) + self.local_sigma * rng.standard_normal((len(U) * per_point, U.shape[1]))
        return np.clip(C, 0.0, 1.0)

    def _space_fill(self, study, n, U_taken, it):
        C = study.lhs(max(50 * n, 200), k=5000 + it)
        out = []
        for _ in range(n):
            dist = min_distance(C, np.vstack([U_taken] + out) if out else U_taken)
            i = int(np.argmax(dist))
            out.append(C[i:i + 1])
            C = np.delete(C, i, axis=0)
        return np.vstack(out)


def _outcomes_at(picks, U, outcome):
    """Per pick (unit cube), ``outcome`` of the archived design ``U`` nearest to it: the pick's own evaluation."""
    near = np.argmin(np.linalg.norm(picks[:, None, :] - U[None, :, :], axis=2), axis=1)
    return [bool(h) for h in outcome[near]]


def probability_of_feasibility(p, exploit=False):
    """Probability of feasibility: numeric-constraint surrogates times the classifier.

    ``p`` is a :meth:`~surromiss.optimize.problems.SurrogateSet.predict` dict; with ``exploit=True``
    the constraint models on the design and the objectives (``G_exploit``, ``G_exploit_std``) are
    used where ``p`` has them (:class:`~surromiss.optimize.models.ObjectiveInputs`), else ``G``.
    """
    pof = np.asarray(p["p_feasible"], dtype=float).copy()
    key = "G_exploit" if exploit and "G_exploit" in p else "G"
    if p[key].shape[1]:
        pof *= np.prod(norm.cdf(-p[key] / np.maximum(p[key + "_std"], 1e-12)), axis=1)
    return pof


class StaticInfill(_SurrogateSearch):
    """The static study's single batch: designs spread along the predicted Pareto front.

    NSGA-II on the surrogates gives the predicted front (predicted-feasible candidates,
    non-dominated by their means); ``n_verify`` of its designs, spread by greedy hypervolume
    improvement of the predictions, go to the true function.

    Parameters
    ----------
    n_verify : int, default 10
        Designs of the predicted front evaluated on the true function (taken from the budget).
    pop_size, n_gen : int, default 100, 100
        NSGA-II settings on the surrogates.

    Attributes
    ----------
    front_ : (U, mu)
        The predicted front (unit cube, predicted objectives in the minimised sign).
    """

    def __init__(self, n_verify=10, pop_size=100, n_gen=100):  # batch_size is n_verify (a property)
        self.n_verify, self.pop_size, self.n_gen = n_verify, pop_size, n_gen

    @property
    def batch_size(self):
        return self.n_verify

    def setup(self, study):
        _int("n_verify", self.n_verify, 1, type(self).__name__)
        super().setup(study)

    def propose(self, study, iteration, q):
        U_cand = self.candidates(study, iteration)
        p = study.surrogates_.predict(U_cand)
        mu, sd = p["F"], p["F_std"]
        feas = p["p_feasible"] >= 0.5
        if p["G"].shape[1]:
            feas &= np.all(p["G"] <= 0, axis=1)
        pool = np.flatnonzero(feas) if feas.any() else np.arange(len(U_cand))
        pool = pool[nondominated_mask(mu[pool])]
        U_front, mu_front = U_cand[pool], mu[pool]
        self.front_ = (U_front, mu_front)
        lo, hi = mu_front.min(axis=0), mu_front.max(axis=0)
        span = np.where(hi > lo, hi - lo, 1.0)
        picked = greedy_hvi((mu_front - lo) / span, np.zeros((0, mu.shape[1])), np.full(mu.shape[1], 1.1), q,
                            X_cand=U_front, X_taken=study.unit_X(), min_dist=1e-6)
        if len(picked) < q:
            rest = [i for i in range(len(pool)) if i not in picked]
            picked += rest[: q - len(picked)]
        sel = pool[picked]
        return U_cand[sel], (mu[sel], sd[sel])
