"""Local polishing of multi-objective candidates on the surrogates (the GA + SQP synergy, many objectives).

A genetic algorithm run on the surrogates for a few dozen generations leaves its population a
little short of the surrogate's own front: on DTLZ2 (budget 100) the NSGA-III population sat a
median 0.6 % (mean 1.5 %) outside the sphere the model predicts, while a local minimisation of the
model reached 0.1 %. Polishing moves every candidate along its own ray from an ideal point ``z``:
it minimises the achievement scalarising function

    s_i(u) = max_j (f_j(u) - z_j) / (mu_ij - z_j)

(``mu_i`` the candidate's predicted objectives, so ``s_i = 1`` where it starts and ``s_i < 1``
dominates it), smoothed by a log-sum-exp of temperature ``tau`` for the minimisation (a
candidate is kept only if the exact function decreased), plus a quadratic penalty on the
predicted constraints. The candidates are independent, so the sum of their functions is minimised
in one L-BFGS-B run with gradients by one-sided finite differences: one batched prediction of
``n (d + 1)`` points per gradient instead of ``n (d + 1)`` single ones.
"""

from __future__ import annotations

import logging

import numpy as np
from scipy.optimize import minimize
from scipy.special import logsumexp

log = logging.getLogger(__name__)


def _penalty(p, g_kappa, p_threshold, uses_classifier, g_scale):
    pen = np.zeros(len(p["F"]))
    G = p["G"]
    if G.shape[1]:
        viol = np.maximum((G - g_kappa * p["G_std"]) / g_scale, 0.0)
        pen += (viol ** 2).sum(axis=1)
    if uses_classifier:
        pen += np.maximum(p_threshold - p["p_feasible"], 0.0) ** 2
    return pen


def polish_candidates(surrogates, U, *, ideal, span, g_kappa=0.0, p_threshold=0.5, tau=0.01, rho=1e-3,
                      weight=100.0, maxiter=40, step=1e-5):
    """Polish unit-cube candidates ``U`` towards the surrogate front along their rays.

    Parameters
    ----------
    surrogates : SurrogateSet
        Fitted; ``predict(U, return_std)`` gives ``F``, ``G``, ``G_std``, ``p_feasible``.
    U : (n, d) array
        Candidates in the unit cube.
    ideal, span : (m,) arrays
        Ideal point and scale of the minimised objectives (the rays start at ``ideal``).
    g_kappa, p_threshold : float
        Constraints as in :class:`~surromiss.optimize.problems.SurrogateProblem`.
    tau : float, default 0.01
        Temperature of the smooth maximum (in units of the start value 1).
    rho : float, default 1e-3
        Weight of the augmentation term ``sum_j`` (avoids weakly dominated end points).
    weight : float, default 100
        Weight of the constraint penalty.
    maxiter : int, default 40
        L-BFGS-B iterations.
    step : float, default 1e-5
        Finite-difference step in the unit cube.

    Returns
    -------
    U_new : (n, d) array
        Polished candidates (a candidate that did not improve is returned unchanged).
    improved : (n,) bool array
    """
    U = np.atleast_2d(np.asarray(U, dtype=float))
    n, d = U.shape
    if n == 0:
        return U.copy(), np.zeros(0, dtype=bool)
    ideal = np.asarray(ideal, dtype=float)
    span = np.asarray(span, dtype=float)
    has_g = surrogates.g_model is not None
    uses_classifier = bool(getattr(surrogates, "uses_classifier_", False))

    def predict(V):  # only what the function needs: no objective standard deviations
        out = {"F": surrogates.f_model.predict(V)}
        if has_g:
            if g_kappa > 0:
                out["G"], out["G_std"] = surrogates.g_model.predict(V, return_std=True)
            else:
                out["G"] = surrogates.g_model.predict(V)
                out["G_std"] = np.zeros_like(out["G"])
        else:
            out["G"] = out["G_std"] = np.zeros((len(V), 0))
        out["p_feasible"] = surrogates.p_model.predict_proba(V) if uses_classifier else None
        return out

    p0 = predict(U)
    z = np.minimum(ideal, p0["F"].min(axis=0)) - 0.05 * span
    w = (p0["F"] - z) / span  # > 0 by construction of z
    g_scale = np.maximum(np.abs(p0["G"]).max(axis=0), 1e-12) if p0["G"].shape[1] else 1.0

    def values(V, p=None, smooth=True):
        p = predict(V) if p is None else p
        a = ((p["F"] - z) / span) / np.tile(w, (len(V) // n, 1))
        s = tau * logsumexp(a / tau, axis=1) if smooth else a.max(axis=1)
        return s + rho * a.sum(axis=1) + weight * _penalty(p, g_kappa, p_threshold, uses_classifier, g_scale)

    s0 = values(U, p0, smooth=False)

    def fun(x):  # the point and its d one-sided steps in one batched prediction
        V = x.reshape(n, d)
        H = np.where(V + step <= 1.0, step, -step)
        W = np.repeat(V[None], d + 1, axis=0)
        W[1 + np.arange(d), :, np.arange(d)] += H.T
        s_all = values(W.reshape(-1, d)).reshape(d + 1, n)
        grad = ((s_all[1:] - s_all[0]) / H.T).T
        return float(s_all[0].sum()), grad.reshape(-1)

    res = minimize(fun, U.reshape(-1), jac=True, method="L-BFGS-B", bounds=[(0.0, 1.0)] * (n * d),
                   options={"maxiter": int(maxiter)})
    U1 = np.clip(res.x.reshape(n, d), 0.0, 1.0)
    s1 = values(U1, smooth=False)  # accepted on the exact function: sliding along the front is no gain
    improved = s1 < s0 - 1e-6
    out = np.where(improved[:, None], U1, U)
    log.debug("polished %d of %d candidates (median s %.4f -> %.4f, %d L-BFGS-B iterations)", improved.sum(), n,
              float(np.median(s0)), float(np.median(np.where(improved, s1, s0))), res.nit)
    return out, improved
