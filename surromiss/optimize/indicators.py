"""Pareto dominance, hypervolume and greedy hypervolume-improvement selection."""

from __future__ import annotations

import numpy as np
from pymoo.indicators.hv import HV


def nondominated_mask(F):
    """Boolean mask of the non-dominated rows of ``F`` (minimisation; duplicates kept once)."""
    F = np.asarray(F, dtype=float)
    n = len(F)
    mask = np.ones(n, dtype=bool)
    for i in range(n):
        if not mask[i]:
            continue
        le = np.all(F <= F[i], axis=1)
        lt = np.any(F < F[i], axis=1)
        if np.any(le & lt):
            mask[i] = False
            continue
        same = np.all(F == F[i], axis=1)
        same[: i + 1] = False
        mask[same] = False
    return mask


def hypervolume(F, ref_point):
    """Hypervolume dominated by ``F`` up to ``ref_point`` (points beyond it add nothing)."""
    F = np.asarray(F, dtype=float).reshape(-1, len(ref_point))
    F = F[np.all(np.isfinite(F), axis=1)]
    F = F[np.all(F < ref_point, axis=1)]
    if len(F) == 0:
        return 0.0
    if F.shape[1] == 1:
        return float(ref_point[0] - F.min())
    return float(HV(ref_point=np.asarray(ref_point, dtype=float))(F))


def greedy_hvi(cand_F, front_F, ref_point, q, weights=None, X_cand=None, X_taken=None, min_dist=0.0,
               believer_F=None):
    """Pick up to ``q`` candidates one by one by largest (weighted) hypervolume improvement.

    Parameters
    ----------
    cand_F : (n, m) array
        Candidate objective vectors used for the improvement (e.g. lower confidence bounds).
    front_F : (k, m) array
        Current front (normalised like ``cand_F``).
    ref_point : (m,) array
    q : int
    weights : (n,) array or None
        Multiplies each improvement (e.g. probability of feasibility).
    X_cand, X_taken : arrays or None
        Candidates' and already sampled designs (unit cube) for the distance rule.
    min_dist : float
        A candidate closer than this to a sampled or picked design is skipped.
    believer_F : (n, m) array or None
        What is added to the front once a candidate is picked (default ``cand_F``).

    Returns
    -------
    list of int
        Indices of the picked candidates (only those with a positive improvement).
    """
    cand_F = np.asarray(cand_F, dtype=float)
    n = len(cand_F)
    w = np.ones(n) if weights is None else np.asarray(weights, dtype=float)
    bel = cand_F if believer_F is None else np.asarray(believer_F, dtype=float)
    front = np.asarray(front_F, dtype=float).reshape(-1, cand_F.shape[1])
    alive = np.ones(n, dtype=bool)
    if X_cand is not None and X_taken is not None and len(X_taken) and min_dist > 0:
        alive &= _min_dist(X_cand, X_taken) > min_dist
    picked = []
    base = hypervolume(front, ref_point)
    while len(picked) < q and alive.any():
        idx = np.flatnonzero(alive)
        gains = np.array([hypervolume(np.vstack([front, cand_F[i]]), ref_point) - base for i in idx]) * w[idx]
        best = int(np.argmax(gains))
        if gains[best] <= 0:
            break
        i = int(idx[best])
        picked.append(i)
        alive[i] = False
        front = np.vstack([front, bel[i]])
        front = front[nondominated_mask(front)]
        base = hypervolume(front, ref_point)
        if X_cand is not None and min_dist > 0:
            alive &= np.linalg.norm(X_cand - X_cand[i], axis=1) > min_dist
    return picked


def _min_dist(A, B):
    A, B = np.atleast_2d(A), np.atleast_2d(B)
    d2 = (A * A).sum(1)[:, None] + (B * B).sum(1)[None, :] - 2 * A @ B.T
    return np.sqrt(np.maximum(d2.min(axis=1), 0.0))


def min_distance(A, B):
    """Distance from each row of ``A`` to its nearest row of ``B``."""
    return _min_dist(A, B)


def reference_directions(n_obj, n_max):
    """Das-Dennis reference directions: the finest lattice with at most ``n_max`` directions."""
    from math import comb

    from pymoo.util.ref_dirs import get_reference_directions

    p = 1
    while comb(p + 1 + n_obj - 1, n_obj - 1) <= max(n_max, n_obj):
        p += 1
    return get_reference_directions("das-dennis", n_obj, n_partitions=p)


def associate(F_n, W):
    """Nearest reference direction of each normalised row, the distance along it and the one off it."""
    F_n = np.atleast_2d(F_n)
    Wn = W / np.linalg.norm(W, axis=1, keepdims=True)
    along = F_n @ Wn.T
    perp = np.sqrt(np.maximum((F_n * F_n).sum(1)[:, None] - along ** 2, 0.0))
    j = np.argmin(perp, axis=1)
    r = np.arange(len(F_n))
    return j, along[r, j], perp[r, j]


def spread_pick(cand_F, front_F, W, q, weights=None, X_cand=None, X_taken=None, min_dist=0.0):
    """Pick up to ``q`` candidates, one per reference direction that the front does not cover yet.

    Objectives must be normalised so that the front's ideal point is the origin. A direction is
    covered when a point of ``front_F`` (or an already picked candidate) is associated with it.
    Among the candidates associated with an uncovered direction and not dominated by the front,
    the one nearest to the origin along the direction (divided by ``weights``) is taken;
    directions are served in order of that distance.

    Returns
    -------
    list of int
    """
    cand_F = np.asarray(cand_F, dtype=float)
    n = len(cand_F)
    if n == 0 or q <= 0:
        return []
    w = np.ones(n) if weights is None else np.asarray(weights, dtype=float)
    front = np.asarray(front_F, dtype=float).reshape(-1, cand_F.shape[1])
    covered = np.zeros(len(W), dtype=bool)
    if len(front):
        covered[associate(front, W)[0]] = True
    alive = (w > 1e-3) & nondominated_mask(cand_F)  # a dominated candidate is short of the predicted front
    if len(front):  # candidates dominated by a verified point promise nothing
        dom = np.array([np.any(np.all(front <= c, axis=1) & np.any(front < c, axis=1)) for c in cand_F])
        alive &= ~dom
    if X_cand is not None and X_taken is not None and len(X_taken) and min_dist > 0:
        alive &= _min_dist(X_cand, X_taken) > min_dist
    j, d1, _ = associate(cand_F, W)
    score = d1 / np.maximum(w, 1e-3)
    picked = []
    while len(picked) < q:
        ok = alive & ~covered[j]
        if not ok.any():
            break
        i = int(np.flatnonzero(ok)[np.argmin(score[ok])])
        picked.append(i)
        covered[j[i]] = True
        alive[i] = False
        if X_cand is not None and min_dist > 0:
            alive &= np.linalg.norm(X_cand - X_cand[i], axis=1) > min_dist
    return picked


def objective_floors(F, X, k=3):
    """Per objective: the smallest value seen if at least ``k`` distinct designs attain it, else -inf.

    A minimum attained by several designs is a floor: the function is flat there (DTLZ2's f1 is 0
    on two faces of the design box). Kriging overshoots below it between the samples, and the
    hypervolume gain of such a prediction drew picks to the front's corners (9 of 65 infill
    points on DTLZ2, budget 100), so the studies clip their predictions at the floors.

    Parameters
    ----------
    F : (n, m) array
        Objectives (NaN where not available).
    X : (n, d) array
        The designs.
    k : int, default 3
    """
    F = np.asarray(F, dtype=float)
    X = np.asarray(X, dtype=float)
    out = np.full(F.shape[1], -np.inf)
    for j in range(F.shape[1]):
        ok = np.isfinite(F[:, j])
        if ok.sum() < k:
            continue
        fj = F[ok, j]
        m = fj.min()
        at = X[ok][fj <= m + 1e-9 * max(np.ptp(fj), np.abs(m), 1e-300)]
        if len(np.unique(np.round(at, 9), axis=0)) >= k:
            out[j] = m
    return out
