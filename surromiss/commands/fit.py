"""``surromiss fit SAMPLES``: cross-validate surrogate families, store each model in the repository,
write the accuracy report.

SAMPLES is a sample-set folder of a repository (``REPO/doe/<id>``), a sample-set id of ``--repo``,
or a CSV / Parquet table. Inputs: ``--inputs``; else the sample set's design variables (or a sidecar
``manifest.json`` naming ``inputs`` / ``outputs``); else the columns prefixed ``x.`` / ``y.``; else
all columns but the last. Outputs: ``--outputs``; else every figure of merit, i.e. every numeric
column that is not an input, a flag (``flag.*``, ``feasible``, booleans), a timing (``time.*``),
an error text, a sample-set bookkeeping column or ``mda_iterations``/``mda_converged``, is finite
in at least half of the samples (and in at least as many as there are folds), is not constant and
is not a copy of an input.

Every fitted family is stored in the repository (``--repo``, default: the repository holding the
sample set, else ``$SURROMISS_REPO`` or the current folder) with the sample set as parent; the ids
are printed, the best family overall (lowest mean nRMSE over the outputs) marked.
"""

from __future__ import annotations

import json
import logging
import math
from pathlib import Path

import numpy as np

from surromiss.commands._common import print_json, print_table
from surromiss.errors import ConfigError

log = logging.getLogger(__name__)

_BOOKKEEPING = {"feasible", "reasons", "spec_hash", "mda_iterations", "mda_converged"}
_NOT_OUTPUTS = ("flag.", "time.", "error.")


def register(sub):
    p = sub.add_parser("fit", help="fit and cross-validate surrogates on a sample set, store them in the repository")
    p.add_argument("samples", help="sample-set folder (REPO/doe/<id>), sample-set id of --repo, or a CSV/Parquet file")
    p.add_argument("--models", default="kriging,rbf,mars,svr,ffnn,rsm",
                   help="comma-separated families (kriging,rbf,mars,svr,ffnn,rsm)")
    p.add_argument("--cv", default="5", help="number of folds, or 'loo' (default 5)")
    p.add_argument("--inputs", help="comma-separated input columns")
    p.add_argument("--outputs", help="comma-separated output columns (default: every figure of merit)")
    p.add_argument("--repo", default=None, metavar="DIR",
                   help="repository to store the models in (default: the sample set's, else $SURROMISS_REPO "
                        "or the current folder)")
    p.add_argument("--report", default=None, metavar="FILE",
                   help="HTML accuracy report to write (default: accuracy-<first model id>.html)")
    p.add_argument("--no-save", action="store_true", help="only cross-validate; store and write nothing")
    p.add_argument("--seed", type=int, default=0, help="seed of the folds and of the models")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=run)


# -- reading the samples ------------------------------------------------------------------------
def _repository_of(folder: Path):
    """The repository root holding sample-set folder ``folder`` (``ROOT/doe/<id>``), or None."""
    root = folder.resolve().parent.parent
    return root if folder.resolve().parent.name == "doe" and (root / "catalog.sqlite").is_file() else None


def _read_table(path: Path, repo_arg):
    """``(frame, manifest, repository root or None, sample-set id or None)``."""
    import pandas as pd

    from surromiss.repository.samples import SampleSet

    if not path.exists() and repo_arg and "/" not in str(path):
        from surromiss.repository import Repository

        with Repository(repo_arg) as repo:
            ss = repo.sample_set(str(path))
        return ss.frame(), ss.manifest, Path(repo_arg), ss.id
    if path.is_dir():
        if (path / "samples.parquet").is_file() or (path / "parts").is_dir():
            ss = SampleSet.open(path)
            return ss.frame(), ss.manifest, _repository_of(path), ss.id
        raise ConfigError("is a folder but not a sample set (no samples.parquet)", path=path)
    if not path.is_file():
        raise ConfigError("no such file" + (" (nor a sample-set id of --repo)" if repo_arg else ""), path=path)
    suffix = path.suffix.lower()
    if suffix not in (".parquet", ".pq", ".csv", ".txt"):
        raise ConfigError(f"unknown table format {suffix!r}; expected .csv or .parquet", path=path)
    try:
        df = pd.read_parquet(path) if suffix in (".parquet", ".pq") else pd.read_csv(path)
    except (OSError, ValueError) as exc:
        raise ConfigError(f"cannot read the table ({exc})", path=path) from None
    manifest = None
    side = path.parent / "manifest.json"
    if side.is_file():
        try:
            manifest = json.loads(side.read_text())
        except json.JSONDecodeError as exc:
            raise ConfigError(f"corrupt manifest ({exc})", path=side) from None
    return df, manifest, None, None


def _split_names(value):
    return [v.strip() for v in value.split(",") if v.strip()] if value else None


def _numeric(series) -> bool:
    from pandas.api.types import is_bool_dtype, is_numeric_dtype

    return is_numeric_dtype(series.dtype) and not is_bool_dtype(series.dtype)


def default_outputs(df, inputs, min_finite=4):
    """The figures of merit of a sample table (see the module docstring) and why others were skipped.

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
    """``(inputs, outputs, skipped)`` following the rules of the module docstring."""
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
    missing = [c for c in list(inputs) + list(outputs or []) if c not in df.columns]
    if missing:
        raise ConfigError(f"unknown column(s) {', '.join(map(str, missing))}; the table has "
                          f"{', '.join(map(str, df.columns))}")
    if outputs is None:
        outputs, skipped = default_outputs(df, inputs, min_finite)
    if not inputs or not outputs:
        why = "; ".join(f"{c}: {r}" for c, r in skipped.items())
        raise ConfigError("need at least one input and one output column" + (f" (skipped {why})" if why else ""))
    for c in list(inputs) + list(outputs):
        if not _numeric(df[c]):
            raise ConfigError(f"column {c!r} is not numeric (dtype {df[c].dtype})")
    return list(inputs), list(outputs), skipped


def _parse_cv(text):
    if str(text).lower() in ("loo", "leave-one-out"):
        return "loo"
    try:
        k = int(text)
    except ValueError:
        raise ConfigError(f"--cv must be an integer >= 2 or 'loo', got {text!r}") from None
    if k < 2:
        raise ConfigError(f"--cv must be an integer >= 2 or 'loo', got {text!r}")
    return k


def _models(text, seed):
    from surromiss.surrogates import MODELS, make_model

    names = _split_names(text) or []
    if not names:
        raise ConfigError("--models is empty")
    out = {}
    for n in names:
        key = n.lower()
        if key not in MODELS:
            raise ConfigError(f"unknown surrogate {n!r} in --models; expected some of {', '.join(MODELS)}")
        if key == "ffnn":
            try:
                import torch  # noqa: F401
            except ImportError:
                raise ConfigError("the ffnn surrogate needs torch: pip install 'surromiss[nn]'") from None
        params = {"random_state": seed} if "random_state" in MODELS[key]().get_params() else {}
        out[key] = make_model(key, **params)
    return out


# -- the command --------------------------------------------------------------------------------
def run(args):
    import warnings

    from surromiss.report.accuracy import accuracy_summary, best_family
    from surromiss.surrogates import NaNTargetWarning, cross_validate_models

    path = Path(args.samples)
    cv = _parse_cv(args.cv)
    df, manifest, repo_root, set_id = _read_table(path, args.repo)
    inputs, outputs, skipped = choose_columns(df, manifest, _split_names(args.inputs), _split_names(args.outputs),
                                              min_finite=2 if cv == "loo" else cv)
    models = _models(args.models, args.seed)
    X = df[inputs].to_numpy(dtype=float)
    Y = df[outputs].to_numpy(dtype=float)
    if np.isnan(X).any():
        bad = int(np.isnan(X).any(axis=1).sum())
        raise ConfigError(f"{bad} rows have missing inputs; remove them first", path=path)
    ok = np.isfinite(Y).all(axis=1)
    n_ok = int(ok.sum())
    if n_ok == 0:
        raise ConfigError("every sample has a missing (NaN) output: nothing to fit", path=path)
    if cv != "loo" and cv > n_ok:
        raise ConfigError(f"--cv {cv} needs at least {cv} samples with every output finite, got {n_ok}")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", NaNTargetWarning)
        res = cross_validate_models(models, X[ok], Y[ok], cv=cv, random_state=args.seed,
                                    input_names=inputs, output_names=outputs)
    summary = accuracy_summary(res)
    summary.update(samples=str(path), sample_set=set_id, n_excluded_nan=int(len(Y) - n_ok), skipped_outputs=skipped)
    best = best_family(res)
    summary["best_family"] = best
    if not args.no_save:
        summary.update(_store(args, res, models, X[ok], Y[ok], repo_root, set_id, path, manifest))
    if args.json:
        print_json(summary)
        return 0
    print(f"{res.cv} cross-validation of {len(models)} surrogates on {res.X.shape[0]} samples "
          f"({len(inputs)} inputs, {len(outputs)} outputs"
          + (f"; {summary['n_excluded_nan']} samples with NaN outputs excluded" if summary["n_excluded_nan"] else "")
          + ")")
    if skipped:
        print("outputs not fitted: " + "; ".join(f"{c} ({r})" for c, r in skipped.items()))
    print_table(res.long_table().to_dict("records"), ["model", "output", "r2", "nrmse", "rmse", "max_abs_error",
                                                      "cv_time_s"])
    print("best per output (nrmse): " + ", ".join(f"{o}: {m}" for o, m in summary["best"].items()))
    for fam, mid in summary.get("models", {}).items():
        print(f"model {fam:8s} {mid}" + ("   <- best overall (lowest mean nRMSE)" if fam == best else ""))
    if "report" in summary:
        print(f"accuracy report: {summary['report']}")
    return 0


def _store(args, res, models, X, Y, repo_root, set_id, path, manifest):
    """Fit every family on all the samples, store it, write the accuracy report."""
    from sklearn.base import clone

    from surromiss.report.accuracy import write_accuracy_report
    from surromiss.repository import Repository

    root = args.repo or repo_root
    with Repository(root) as repo:
        parents = []
        if set_id is not None:
            if repo.catalog.get_item(set_id) is None:
                raise ConfigError(f"sample set {set_id} is not in repository {repo.root}; store the models in "
                                  f"its own repository (omit --repo or give that one)")
            parents = [set_id]
        label = (manifest or {}).get("name") or (set_id or path.stem)
        ids = {}
        for fam, model in models.items():
            full = res.estimators.get(fam)
            full = clone(model).fit(X, Y) if full is None else full
            meta = {} if set_id else {"samples": path.name}
            ids[fam] = repo.save_model(full, cv_result=res, family=fam, name=f"{label}: {fam}", parents=parents,
                                       meta=meta)["id"]
        chain = repo.lineage(ids[next(iter(ids))])[:-1]
        report = Path(args.report or f"accuracy-{next(iter(ids.values()))[:12]}.html")
        write_accuracy_report(res, report, title=f"Surrogate accuracy: {label}", stored=ids, chain=chain)
        return {"repository": str(repo.root), "models": ids, "report": str(report)}
