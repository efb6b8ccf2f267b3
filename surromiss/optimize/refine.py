"""Gradient-based refinement of a single-objective study (the paper's GA + SQP synergy).

From the best verified design, SLSQP minimises the surrogate inside a trust region (a box of
half-width ``radius`` in the unit cube) subject to the surrogate constraints; the step is
evaluated on the true function and accepted by the ratio of actual to predicted improvement
``rho``: the radius grows when ``rho > 0.75``, shrinks when ``rho < 0.25``, and the centre moves
only when ``rho > eta``. Every step costs one true evaluation and refits the surrogates.
"""

from __future__ import annotations

import logging

import numpy as np
from scipy.optimize import minimize

from surromiss.optimize.problems import archive_arrays

log = logging.getLogger(__name__)


def _best(study):
    F, _, valid, _ = archive_arrays(study.spec_, study.archive_)
    if not valid.any():
        return None, None
    i = np.flatnonzero(valid)[np.argmin(F[valid, 0])]
    return study.unit_X()[i], float(F[i, 0])


def trust_region_refine(study, iteration, radius=0.1, eta=0.1, min_radius=1e-4):
    """Spend the rest of ``study``'s budget on trust-region SQP steps; return the step records."""
    steps = []
    sur = study.surrogates_
    while study.spent() < study.budget_:
        u0, f0 = _best(study)
        if u0 is None or radius < min_radius:
            break
        lo, hi = np.clip(u0 - radius, 0, 1), np.clip(u0 + radius, 0, 1)
        fun = lambda u: float(sur.predict(u[None, :], return_std=False)["F"][0, 0])  # noqa: E731
        cons = []
        if sur.g_model is not None:
            cons.append({"type": "ineq", "fun": lambda u: -sur.predict(u[None, :], return_std=False)["G"][0]})
        if getattr(sur, "uses_classifier_", False):
            cons.append({"type": "ineq", "fun": lambda u: sur.predict(u[None, :], return_std=False)["p_feasible"] - 0.5})
        res = minimize(fun, u0, method="SLSQP", bounds=list(zip(lo, hi)), constraints=cons,
                       options={"maxiter": 100, "ftol": 1e-10})
        u1 = np.clip(res.x, 0, 1)
        m0, m1 = fun(u0), fun(u1)
        predicted = m0 - m1
        if predicted <= 1e-12 * max(1.0, abs(m0)) or np.linalg.norm(u1 - u0) < 1e-9:
            radius *= 0.5
            steps.append({"radius": radius, "rho": None, "accepted": False, "reason": "no predicted gain"})
            if radius < min_radius:
                break
            continue
        p = sur.predict(u1[None, :])
        start = len(study.archive_)
        study.evaluate(u1[None, :], "refine", iteration, pred=(p["F"], p["F_std"]))
        F, _, valid, _ = archive_arrays(study.spec_, study.archive_)
        actual = f0 - F[start, 0] if valid[start] else -np.inf
        rho = actual / predicted
        accepted = bool(valid[start] and rho > eta)
        if rho > 0.75 and accepted:
            radius = min(2 * radius, 0.5)
        elif rho < 0.25:
            radius *= 0.25
        steps.append({"radius": radius, "rho": float(rho) if np.isfinite(rho) else None, "accepted": accepted,
                      "f_true": float(F[start, 0]), "f_pred": float(m1)})
        study.record(iteration, 1, study.infill_errors(start), sqp_rho=steps[-1]["rho"], sqp_accepted=accepted)
        iteration += 1
        study.fit_surrogates()
    return steps
