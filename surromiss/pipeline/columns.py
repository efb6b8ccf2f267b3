"""Which columns of a sample table a fit takes: its inputs and its figures of merit."""

from __future__ import annotations

import math

import numpy as np

from surromiss.errors import ConfigError

__all__ = ["default_outputs", "choose_columns"]

_BOOKKEEPING = {"feasible", "reasons", "spec_hash", "mda_iterations", "mda_converged"}
_NOT_OUTPUTS = ("flag.", "time.", "error.")


def _numeric(series) -> bool:
    from pandas.api.types import is_bool_dtype, is_numeric_dtype

    return is_numeric_dtype(series.dtype) and not is_bool_dtype(series.dtype)


def default_outputs(df, inputs, min_finite=4):
    """The figures of merit of a sample table and why other numeric columns are not fitted.

    A figure of merit is a numeric column that is not an input, a flag (``flag.*``, booleans), a
    timing (``time.*``), an error text, a sample-set bookkeeping column or ``mda_iterations`` /
    ``mda_converged``, is finite in at least half of the samples (and in at least ``min_finite``),
    is not constant and is not a copy of an input.

    Returns
    -------
    outputs : list of str
    skipped : dict
        column -> reason, for numeric columns that were candidates but are not fitted.
    """
    from surromiss.repository.samples import META_COLUMNS

    need = max(int(min_finite), math.ceil(0.5 * len(df)))
    outputs, skipped = [], {}
    for c in df.columns:
        name = str(c)
        if c in META_COLUMNS or c in inputs or name in _BOOKKEEPING or name.startswith(_NOT_OUTPUTS) \
                or not _numeric(df[c]):
            continue
        v = df[c].to_numpy(dtype=float)
        ok = np.isfinite(v)
        if ok.sum() < need:
            skipped[name] = f"finite in {int(ok.sum())} of {len(v)} samples (need {need})"
        elif np.ptp(v[ok]) == 0.0:
            skipped[name] = f"constant ({v[ok][0]:.6g})"
        elif any(np.array_equal(v, df[i].to_numpy(dtype=float), equal_nan=True) for i in inputs):
            skipped[name] = "a copy of an input"
        else:
            outputs.append(c)
    return outputs, skipped


def choose_columns(df, manifest=None, inputs=None, outputs=None, min_finite=4):
    """``(inputs, outputs, skipped)`` of a sample table.

    Inputs: ``inputs``; else the manifest's ``inputs`` or design variables; else the columns
    prefixed ``x.``; else all columns but the last. Outputs: ``outputs``; else the manifest's;
    else ``y.*``; else :func:`default_outputs`.
    """
    from surromiss.repository.samples import META_COLUMNS

    cols = [c for c in df.columns if c not in META_COLUMNS]
    man = manifest or {}
    skipped = {}
    if inputs is None:
        inputs = man.get("inputs") or (man.get("design_space") or {}).get("names")
    if outputs is None:
        outputs = man.get("outputs")
    if inputs is None and outputs is None:
        xs = [c for c in cols if str(c).startswith("x.")]
        ys = [c for c in cols if str(c).startswith("y.")]
        if xs and ys:
            inputs, outputs = xs, ys
        elif len(cols) < 2:
            raise ConfigError("the table needs at least two columns (inputs and an output)")
        else:
            inputs, outputs = cols[:-1], cols[-1:]
    elif inputs is None:
        inputs = [c for c in cols if c not in outputs]
    for what, names in (("inputs", inputs), ("outputs", outputs or [])):
        twice = sorted({str(c) for c in names if list(names).count(c) > 1})
        if twice:
            raise ConfigError(f"column(s) {', '.join(map(repr, twice))} given twice in the {what}; "
                              f"expected each column once")
    missing = [c for c in list(inputs) + list(outputs or []) if c not in df.columns]
    if missing:
        raise ConfigError(f"unknown column(s) {', '.join(map(str, missing))}; the table has "
                          f"{', '.join(map(str, df.columns))}")
    both = [c for c in (outputs or []) if c in set(inputs)]
    if both:
        raise ConfigError(f"column(s) {', '.join(map(repr, both))} given as both an input and an output; "
                          f"a surrogate of an input is the identity")
    if outputs is None:
        outputs, skipped = default_outputs(df, inputs, min_finite)
    if not inputs or not outputs:
        why = "; ".join(f"{c}: {r}" for c, r in skipped.items())
        raise ConfigError("need at least one input and one output column" + (f" (skipped {why})" if why else ""))
    for c in list(inputs) + list(outputs):
        if not _numeric(df[c]):
            raise ConfigError(f"column {c!r} is not numeric (dtype {df[c].dtype})")
    return list(inputs), list(outputs), skipped
