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


def _penalty(G, pof, p_threshold, g_scale):
    pen = (np.maximum(G / g_scale, 0.0) ** 2).sum(axis=1)
    if pof is not None:
        pen += np.maximum(p_threshold - pof, 0.0) ** 2
    return pen


def polish_candidates(surrogates, U, *, ideal, span, g_kappa=0.0, p_threshold=0.5, tau=0.01, rho=1e-3,
                      weight=100.0, maxiter=40, step=1e-5):
    """Polish unit-cube candidates ``U`` towards the surrogate front along their rays.

    Parameters
    ----------
    surrogates : SurrogateSet
        Fitted; its ``search_values`` are what the candidates are polished on.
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
    p0 = surrogates.search_values(U, g_kappa=g_kappa)
    z = np.minimum(ideal, p0[0].min(axis=0)) - 0.05 * span
    w = (p0[0] - z) / span  # > 0 by construction of z
    has_g = surrogates.g_model is not None
    g_scale = np.maximum(np.abs(surrogates.g_model.predict(U)).max(axis=0), 1e-12) if has_g else 1.0

    def values(V, p=None, smooth=True):
        F, G, pof = surrogates.search_values(V, g_kappa=g_kappa) if p is None else p
        a = ((F - z) / span) / np.tile(w, (len(V) // n, 1))
        s = tau * logsumexp(a / tau, axis=1) if smooth else a.max(axis=1)
        return s + rho * a.sum(axis=1) + weight * _penalty(G, pof, p_threshold, g_scale)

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
