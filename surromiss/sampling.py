"""Sampling plans (design of experiments) over a box of optimization parameters.

One entry point, :func:`sample`, returns an ``(n, d)`` array of design points inside
``bounds``. Every plan is seeded and reproducible: the same ``(plan, bounds, n, seed,
options)`` always gives the same points.

Plans
-----
``lhs``
    Latin hypercube optimised for the maximin distance: the best of several random
    Latin hypercubes, then improved by swapping coordinates within a column
    (Morris-Mitchell ``phi_p`` criterion, which keeps every column a permutation of the
    ``n`` strata). Options: ``n_candidates`` (10), ``n_iter`` (None: ``min(50 n, 10000)`` swaps),
    ``p`` (50). ``n_candidates=1, n_iter=0`` is a plain Latin hypercube, the points of
    ``scipy.stats.qmc.LatinHypercube(d, seed=seed)`` (for ``n >= 2``).
``sobol``, ``halton``
    Scrambled low-discrepancy sequences from :mod:`scipy.stats.qmc`. Sobol keeps its
    balance properties only for ``n`` a power of two (others are accepted).
``random``
    Independent uniform points.
``factorial``
    Full factorial grid. Option ``levels`` (int or one int per parameter); without it,
    ``n`` must be a perfect ``d``-th power and each parameter gets ``n ** (1/d)`` levels.
``ccd``
    Central composite design: ``2**d`` cube corners, ``2 d`` axial points and centre
    points. Option ``ccd_type``: ``"face"`` (face-centred, alpha = 1, the default) or
    ``"inscribed"`` (rotatable, axial points on the bounds and the cube shrunk by
    ``1 / (2**d) ** 0.25``). ``n`` (or None) sets the total; points beyond the core are
    centre points (at least one).
``box-behnken``
    Box-Behnken design (d >= 3): for each pair of parameters the four ``(+-1, +-1)``
    points with the others at the centre, plus centre points as for ``ccd``.

Variant parameters of a mission expand the plan into mission cases with
:func:`expand_cases` (every design point evaluated for every case).
"""

from __future__ import annotations

import itertools
import logging
import math
import warnings
from numbers import Integral

import numpy as np
from scipy.spatial.distance import cdist, pdist
from scipy.stats import qmc

from surromiss.errors import ConfigError

log = logging.getLogger(__name__)

PLANS = ("lhs", "sobol", "halton", "factorial", "ccd", "box-behnken", "random")
_ALIASES = {"bbd": "box-behnken", "boxbehnken": "box-behnken", "box_behnken": "box-behnken",
            "full-factorial": "factorial", "fullfact": "factorial", "uniform": "random"}
_OPTIONS = {
    "lhs": {"n_candidates", "n_iter", "p"},
    "sobol": set(),
    "halton": set(),
    "random": set(),
    "factorial": {"levels"},
    "ccd": {"ccd_type"},
    "box-behnken": set(),
}

__all__ = ["PLANS", "sample", "unit_sample", "expand_cases", "check_bounds",
           "min_distance", "phi_p", "discrepancy", "is_latin_hypercube"]


def check_bounds(bounds) -> np.ndarray:
    """Validate ``bounds`` and return it as a float ``(d, 2)`` array.

    Raises
    ------
    ConfigError
        If the array is not ``(d, 2)`` with ``d >= 1``, not finite, or a lower bound is not
        strictly below its upper bound.
    """
    try:
        b = np.asarray(bounds, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ConfigError(f"The bounds must be a (d, 2) array of numbers, got {bounds!r}.") from exc
    if b.ndim != 2 or b.shape[1] != 2 or b.shape[0] < 1:
        raise ConfigError(f"The bounds must be a (d, 2) array with d >= 1, got shape {b.shape}.")
    if not np.all(np.isfinite(b)):
        raise ConfigError("The bounds must be finite numbers.")
    bad = np.flatnonzero(b[:, 0] >= b[:, 1])
    if bad.size:
        i = int(bad[0])
        raise ConfigError(
            f"Parameter {i}: the lower bound must be below the upper bound, got "
            f"[{b[i, 0]:g}, {b[i, 1]:g}].")
    return b


def _check_n(n, plan, allow_none=False):
    if n is None and allow_none:
        return None
    if isinstance(n, bool) or not isinstance(n, Integral) or n < 1:
        raise ConfigError(f"The 'n' parameter of the {plan!r} plan must be an int >= 1, got {n!r}.")
    return int(n)


def _check_seed(seed, plan):
    if seed is None:
        raise ConfigError(f"The 'seed' parameter of the {plan!r} plan must be an int >= 0 (plans are "
                          f"reproducible), got None.")
    if isinstance(seed, bool) or not isinstance(seed, Integral) or seed < 0:
        raise ConfigError(f"The 'seed' parameter must be an int >= 0, got {seed!r}.")
    return int(seed)


def _normalise_plan(plan) -> str:
    if not isinstance(plan, str):
        raise ConfigError(f"The plan must be one of {', '.join(PLANS)}; got {plan!r}.")
    key = plan.strip().lower()
    key = _ALIASES.get(key, key)
    if key not in PLANS:
        raise ConfigError(f"Unknown sampling plan {plan!r}; expected one of {', '.join(PLANS)}.")
    return key


def sample(plan, bounds, n, *, seed=None, **options) -> np.ndarray:
    """Draw the design points of a sampling plan inside ``bounds``.

    Parameters
    ----------
    plan : str
        One of ``lhs``, ``sobol``, ``halton``, ``factorial``, ``ccd``, ``box-behnken``,
        ``random`` (see the module documentation for each plan's options).
    bounds : array-like, shape (d, 2)
        Lower and upper bound of each parameter (lower < upper).
    n : int or None
        Number of points. ``None`` is accepted by ``factorial`` (with ``levels``), ``ccd``
        and ``box-behnken`` (one centre point).
    seed : int >= 0 or None
        Seed of the random generator; the plan is a pure function of its arguments. Required
        by the random plans (``lhs``, ``sobol``, ``halton``, ``random``): there is no generic
        default, the caller passes its own (``surromiss doe`` the mission's
        ``configuration.doe.seed``). The structured plans take none.
    **options
        Plan options (unknown ones raise :class:`ConfigError`).

    Returns
    -------
    ndarray, shape (n, d)
        The design points, in physical units.
    """
    b = check_bounds(bounds)
    unit = unit_sample(plan, b.shape[0], n, seed=seed, **options)
    return b[:, 0] + unit * (b[:, 1] - b[:, 0])


def unit_sample(plan, d, n, *, seed=None, **options) -> np.ndarray:
    """Like :func:`sample` on the unit cube ``[0, 1]**d``."""
    key = _normalise_plan(plan)
    if isinstance(d, bool) or not isinstance(d, Integral) or d < 1:
        raise ConfigError(f"The dimension must be an int >= 1, got {d!r}.")
    unknown = set(options) - _OPTIONS[key]
    if unknown:
        allowed = ", ".join(sorted(_OPTIONS[key])) or "none"
        raise ConfigError(
            f"Unknown option(s) {', '.join(sorted(unknown))} for the {key!r} plan; "
            f"allowed: {allowed}.")
    structured = key in ("factorial", "ccd", "box-behnken")
    n = _check_n(n, key, allow_none=structured)
    if not structured:
        seed = _check_seed(seed, key)
    if key == "lhs":
        return _lhs_maximin(d, n, seed, **options)
    if key == "sobol":
        eng = qmc.Sobol(d, scramble=True, seed=seed)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)  # balance warning for n != 2**m
            return eng.random(n)
    if key == "halton":
        return qmc.Halton(d, scramble=True, seed=seed).random(n)
    if key == "random":
        return np.random.default_rng(seed).random((n, d))
    if key == "factorial":
        return _factorial(d, n, options.get("levels"))
    if key == "ccd":
        return _ccd(d, n, options.get("ccd_type", "face"))
    return _box_behnken(d, n)


# ----------------------------------------------------------------------------- LHS
def _lhs_maximin(d, n, seed, n_candidates=10, n_iter=None, p=50):
    if isinstance(n_candidates, bool) or not isinstance(n_candidates, Integral) or n_candidates < 1:
        raise ConfigError(
            f"The 'n_candidates' parameter of the 'lhs' plan must be an int >= 1, got {n_candidates!r}.")
    if n_iter is None:
        n_iter = min(50 * n, 10_000)
    if isinstance(n_iter, bool) or not isinstance(n_iter, Integral) or n_iter < 0:
        raise ConfigError(f"The 'n_iter' parameter of the 'lhs' plan must be an int >= 0, got {n_iter!r}.")
    if not isinstance(p, (int, float)) or isinstance(p, bool) or p < 1:
        raise ConfigError(f"The 'p' parameter of the 'lhs' plan must be a number >= 1, got {p!r}.")
    rng = np.random.default_rng(seed)
    if n == 1:
        return rng.random((1, d))
    best, best_phi = None, np.inf
    for _ in range(n_candidates):
        # a single candidate is scipy's Latin hypercube of the seed itself (qmc spawns a Generator)
        cand = qmc.LatinHypercube(d, scramble=True, seed=seed if n_candidates == 1 else rng).random(n)
        val = phi_p(cand, p)
        if val < best_phi:
            best, best_phi = cand, val
    return _swap_optimise(best, int(n_iter), float(p), rng)


def _swap_optimise(x, n_iter, p, rng):
    """Greedy coordinate swaps within one column, kept when ``phi_p`` decreases.

    ``phi_p = (sum_{i<j} d_ij ** -p) ** (1/p)``; only the two swapped rows change, so each
    trial costs O(n d). Distances are scaled by the current minimum to avoid overflow.
    """
    x = x.copy()
    n, d = x.shape
    if n < 2 or n_iter == 0:
        return x
    dist = cdist(x, x)
    np.fill_diagonal(dist, np.inf)
    scale = dist.min()
    inv = (dist / scale) ** -p  # zero on the diagonal
    for _ in range(n_iter):
        k = rng.integers(d)
        i = rng.integers(n)
        j = (i + 1 + rng.integers(n - 1)) % n  # j != i
        xi, xj = x[i].copy(), x[j].copy()
        xi[k], xj[k] = x[j, k], x[i, k]
        di = np.sqrt(((x - xi) ** 2).sum(1))
        dj = np.sqrt(((x - xj) ** 2).sum(1))
        di[i], di[j], dj[i], dj[j] = np.inf, np.inf, np.inf, np.inf
        new_i, new_j = (di / scale) ** -p, (dj / scale) ** -p
        old = inv[i].sum() + inv[j].sum() - inv[i, j]
        dij = np.sqrt(((xi - xj) ** 2).sum())
        new_ij = (dij / scale) ** -p
        new = new_i.sum() + new_j.sum() + new_ij
        if new < old:
            x[i], x[j] = xi, xj
            inv[i], inv[:, i] = new_i, new_i
            inv[j], inv[:, j] = new_j, new_j
            inv[i, j] = inv[j, i] = new_ij
            inv[i, i] = inv[j, j] = 0.0
    return x


# ----------------------------------------------------------------------------- structured
def _factorial(d, n, levels):
    if levels is None:
        if n is None:
            raise ConfigError("The 'factorial' plan needs 'n' (a perfect d-th power) or 'levels'.")
        k = round(n ** (1.0 / d))
        if k < 2 or k ** d != n:
            raise ConfigError(
                f"The 'factorial' plan over {d} parameters needs n = k**{d} points (k >= 2), "
                f"e.g. {max(2, k) ** d}; got n = {n}. Or give 'levels'.")
        levels = [k] * d
    elif isinstance(levels, Integral) and not isinstance(levels, bool):
        levels = [int(levels)] * d
    else:
        levels = list(levels)
        if len(levels) != d:
            raise ConfigError(f"The 'levels' option needs one int per parameter ({d}), got {len(levels)}.")
    for lv in levels:
        if isinstance(lv, bool) or not isinstance(lv, Integral) or lv < 2:
            raise ConfigError(f"The 'levels' option must hold ints >= 2, got {lv!r}.")
    total = math.prod(levels)
    if n is not None and n != total:
        raise ConfigError(f"The 'factorial' plan with levels {levels} has {total} points, got n = {n}.")
    axes = [np.linspace(0.0, 1.0, int(lv)) for lv in levels]
    grid = np.meshgrid(*axes, indexing="ij")
    return np.stack([g.ravel() for g in grid], axis=1)


def _with_centres(core, d, n, plan):
    m = core.shape[0]
    if n is None:
        n = m + 1
    if n < m + 1:
        raise ConfigError(
            f"The {plan!r} plan over {d} parameters has {m} points plus at least one centre "
            f"point, so n must be >= {m + 1}; got n = {n}.")
    centres = np.zeros((n - m, d))
    return (np.vstack([core, centres]) + 1.0) / 2.0


def _ccd(d, n, ccd_type):
    if ccd_type not in ("face", "inscribed"):
        raise ConfigError(f"The 'ccd_type' option must be 'face' or 'inscribed', got {ccd_type!r}.")
    cube = np.array(list(itertools.product((-1.0, 1.0), repeat=d)))
    axial = np.vstack([np.eye(d), -np.eye(d)])
    if ccd_type == "inscribed":
        cube = cube / (2.0 ** d) ** 0.25
    return _with_centres(np.vstack([cube, axial]), d, n, "ccd")


def _box_behnken(d, n):
    if d < 3:
        raise ConfigError(f"The 'box-behnken' plan needs at least 3 parameters, got {d}.")
    rows = []
    for i, j in itertools.combinations(range(d), 2):
        for si, sj in itertools.product((-1.0, 1.0), repeat=2):
            r = np.zeros(d)
            r[i], r[j] = si, sj
            rows.append(r)
    return _with_centres(np.array(rows), d, n, "box-behnken")


# ----------------------------------------------------------------------------- cases
def expand_cases(points, n_cases):
    """Pair every design point with every mission case.

    Parameters
    ----------
    points : ndarray, shape (n, d)
    n_cases : int
        Number of mission cases (combinations of variant parameters), >= 1.

    Returns
    -------
    list of tuple (point_index, case_index)
        Point-major order: all cases of point 0, then of point 1, ...
    """
    if isinstance(n_cases, bool) or not isinstance(n_cases, Integral) or n_cases < 1:
        raise ConfigError(f"The number of mission cases must be an int >= 1, got {n_cases!r}.")
    return [(i, c) for i in range(len(points)) for c in range(int(n_cases))]


# ----------------------------------------------------------------------------- quality
def min_distance(x) -> float:
    """Smallest Euclidean distance between two points of ``x`` (the maximin criterion)."""
    x = np.asarray(x, dtype=float)
    return float(pdist(x).min()) if len(x) > 1 else math.inf


def phi_p(x, p=50) -> float:
    """Morris-Mitchell criterion ``(sum_{i<j} d_ij ** -p) ** (1/p)`` (smaller is better)."""
    dist = pdist(np.asarray(x, dtype=float))
    if dist.size == 0:
        return 0.0
    m = dist.min()
    if m == 0:
        return math.inf
    return float(((dist / m) ** -p).sum() ** (1.0 / p) / m)


def discrepancy(x_unit, method="CD") -> float:
    """Discrepancy of points on the unit cube (:func:`scipy.stats.qmc.discrepancy`)."""
    return float(qmc.discrepancy(np.asarray(x_unit, dtype=float), method=method))


def is_latin_hypercube(x_unit) -> bool:
    """True if every column of ``x_unit`` has exactly one point in each of the n strata."""
    x = np.asarray(x_unit, dtype=float)
    n = x.shape[0]
    strata = np.floor(x * n).astype(int)
    strata = np.clip(strata, 0, n - 1)
    return all(np.array_equal(np.sort(strata[:, k]), np.arange(n)) for k in range(x.shape[1]))
