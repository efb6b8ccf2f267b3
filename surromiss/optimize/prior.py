"""True evaluations made before a study (a DOE sample set, an earlier study) as study input.

A study given ``initial=`` starts from them instead of its own Latin hypercube: they join the
archive (source ``"prior"``), the surrogates are fitted on them, the verified front may contain
them, and they are not counted in the budget of new true evaluations.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from surromiss.errors import ConfigError
from surromiss.repository.samples import META_COLUMNS


def prior_evaluations(initial, space, owner="Study"):
    """``(X, values, errors)`` of the prior evaluations ``initial`` over ``space``.

    Parameters
    ----------
    initial : SampleSet, pandas.DataFrame or tuple
        A :class:`~surromiss.repository.SampleSet` (or anything with ``frame()``), a DataFrame with
        one column per design variable and per output (an optional ``status`` column marks
        failures: any value but ``"ok"``), or ``(X, values)`` / ``(X, values, errors)`` with ``X``
        of shape ``(n, n_var)`` in the design space's units and ``values`` a dict of ``(n,)`` arrays.
    space : DesignSpace
    owner : str
        Name used in error messages.

    Returns
    -------
    X : (n, n_var) array
    values : dict of (n,) float arrays
    errors : list of (str or None)

    Raises
    ------
    ConfigError
        A design variable missing, a design outside the bounds, arrays of different lengths, or a
        sample set of several mission cases.
    """
    if hasattr(initial, "frame") and callable(initial.frame):
        initial = initial.frame(include_failed=True)
    if isinstance(initial, pd.DataFrame):
        return _from_frame(initial, space, owner)
    if isinstance(initial, tuple) and len(initial) in (2, 3):
        X = np.atleast_2d(np.asarray(initial[0], dtype=float))
        values = initial[1]
        errors = list(initial[2]) if len(initial) == 3 else [None] * len(X)
        if not isinstance(values, dict):
            raise ConfigError(f"'initial' of {owner}: the second item must be a dict of output arrays, "
                              f"got {type(values).__name__}.")
        return _checked(X, values, errors, space, owner)
    raise ConfigError(f"'initial' of {owner} must be a SampleSet, a pandas DataFrame or a tuple (X, values), "
                      f"got {type(initial).__name__}.")


def _from_frame(df, space, owner):
    if "case" in df.columns and df["case"].nunique() > 1:
        raise ConfigError(f"'initial' of {owner}: the sample set has {df['case'].nunique()} mission cases; "
                          f"a study over one function takes the samples of one case (select df[df.case == k]).")
    missing = [n for n in space.names if n not in df.columns]
    if missing:
        raise ConfigError(f"'initial' of {owner}: no column for design variable(s) {missing}; "
                          f"columns are {list(df.columns)}.")
    X = df[list(space.names)].to_numpy(dtype=float)
    if "status" in df.columns:
        ok = (df["status"] == "ok").to_numpy()
        msg = df["error_message"] if "error_message" in df.columns else pd.Series([""] * len(df))
        errors = [None if good else f"prior evaluation failed: {m}" for good, m in zip(ok, msg.fillna(""))]
    else:
        errors = [None] * len(df)
    values = {}
    for col in df.columns:
        if col in META_COLUMNS or col in space.names:
            continue
        try:
            values[col] = pd.to_numeric(df[col], errors="raise").to_numpy(dtype=float)
        except (TypeError, ValueError):
            continue  # text columns are not outputs
    return _checked(X, values, errors, space, owner)


def _checked(X, values, errors, space, owner):
    n = len(X)
    if X.ndim != 2 or X.shape[1] != space.n_var:
        raise ConfigError(f"'initial' of {owner}: designs must have shape (n, {space.n_var}), got {X.shape}.")
    if not np.all(np.isfinite(X)):
        raise ConfigError(f"'initial' of {owner}: designs contain NaN or infinite values.")
    tol = 1e-9 * (space.xu - space.xl)
    bad = np.flatnonzero(np.any((X < space.xl - tol) | (X > space.xu + tol), axis=1))
    if len(bad):
        i = int(bad[0])
        j = int(np.flatnonzero((X[i] < space.xl - tol) | (X[i] > space.xu + tol))[0])
        raise ConfigError(f"'initial' of {owner}: {len(bad)} design(s) outside the design space, first row {i}: "
                          f"{space.names[j]} = {float(X[i, j])!r}, expected within [{float(space.xl[j])!r}, "
                          f"{float(space.xu[j])!r}].")
    out = {}
    for k, v in values.items():
        arr = np.asarray(v, dtype=float).reshape(-1)
        if len(arr) != n:
            raise ConfigError(f"'initial' of {owner}: output {k!r} has {len(arr)} values for {n} designs.")
        out[k] = arr
    if len(errors) != n:
        raise ConfigError(f"'initial' of {owner}: {len(errors)} error entries for {n} designs.")
    return np.clip(X, space.xl, space.xu), out, list(errors)
