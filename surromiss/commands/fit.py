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
from pathlib import Path

from surromiss.commands._common import declared_default, default_help, output_dir, output_file, print_json, print_table
from surromiss.errors import ConfigError
from surromiss.pipeline import FAMILIES, choose_columns, default_outputs, fit_frame, store_models

__all__ = ["register", "run", "choose_columns", "default_outputs"]

log = logging.getLogger(__name__)

#: the largest seed numpy's legacy generators (and scikit-learn's random_state) take
_MAX_SEED = 2 ** 32 - 1


def register(sub):
    p = sub.add_parser("fit", help="fit and cross-validate surrogates on a sample set, store them in the repository")
    p.add_argument("samples", help="sample-set folder (REPO/doe/<id>), sample-set id of --repo, or a CSV/Parquet file")
    p.add_argument("--models", default=None,
                   help=default_help(f"comma-separated families ({FAMILIES})", "configuration.surrogates.models")
                   + "; the mission file is the sample set's mission version in its repository")
    p.add_argument("--cv", default=None,
                   help=default_help("number of folds, or 'loo'", "configuration.surrogates.cv"))
    p.add_argument("--inputs", help="comma-separated input columns")
    p.add_argument("--outputs", help="comma-separated output columns (default: every figure of merit)")
    p.add_argument("--repo", default=None, metavar="DIR",
                   help="repository to store the models in (default: the sample set's, else $SURROMISS_REPO "
                        "or the current folder)")
    p.add_argument("--report", default=None, metavar="FILE",
                   help="HTML accuracy report to write (default: accuracy-<first model id>.html)")
    p.add_argument("--no-save", action="store_true", help="only cross-validate; store and write nothing")
    p.add_argument("--seed", type=int, default=0, help="seed of the folds and of the models")
    p.add_argument("--workers", type=int, default=1,
                   help="worker processes evaluating the cross-validation folds in parallel (default 1: serial)")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=run)


# -- reading the samples ------------------------------------------------------------------------
def _repository_of(folder: Path):
    """The repository root holding sample-set folder ``folder`` (``ROOT/doe/<id>``), or None."""
    from surromiss.repository.store import is_repository

    root = folder.resolve().parent.parent
    return root if folder.resolve().parent.name == "doe" and is_repository(root) else None


def _read_table(path: Path, repo_arg):
    """``(frame, manifest, repository root or None, sample-set id or None)``."""
    import pandas as pd

    from surromiss.repository.samples import SampleSet

    if not path.exists() and "/" not in str(path):
        from surromiss.repository import Repository
        from surromiss.repository.store import existing_root

        root = existing_root(repo_arg)  # an id of --repo, else of the repository the command runs in
        if root is not None:
            with Repository(root) as repo:
                ss = repo.sample_set(str(path))
            return ss.frame(), ss.manifest, root, ss.id
    if path.is_dir():
        if (path / "samples.parquet").is_file() or (path / "parts").is_dir():
            ss = SampleSet.open(path)
            return ss.frame(), ss.manifest, _repository_of(path), ss.id
        raise ConfigError("is a folder but not a sample set (no samples.parquet)", path=path)
    if not path.is_file():
        raise ConfigError("no such file" + (" (nor a sample-set id of --repo)" if repo_arg else
                                            " (nor a sample set of a repository here: give --repo)"), path=path)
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


def _mission_defaults(repo_root, set_id, models, cv):
    """``--models`` and ``--cv`` as given, else the sample set's mission's configuration.surrogates
    values (the mission version it was sampled from), else the declared defaults."""
    content = {}
    if repo_root is not None and set_id is not None and (models is None or cv is None):
        from surromiss.repository import Repository

        with Repository(repo_root) as repo:
            mission = next((e for e in repo.lineage(set_id) if e["kind"] == "mission"), None)
            item = repo.catalog.get_item(mission["id"]) if mission else None
            content = (item or {}).get("content") or {}

    def value(key, given):
        if given is not None:
            return given
        entry = content.get(key)
        return declared_default(key) if not isinstance(entry, dict) or entry.get("value") is None \
            else entry["value"]

    families = value("configuration.surrogates.models", models)
    folds = value("configuration.surrogates.cv", cv)
    return (",".join(families) if isinstance(families, (list, tuple)) else str(families)), str(folds)


def _split_names(value):
    return [v.strip() for v in value.split(",") if v.strip()] if value else None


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


# -- the command --------------------------------------------------------------------------------
def run(args):
    from surromiss.report.accuracy import accuracy_summary, best_family

    if not 0 <= args.seed <= _MAX_SEED:
        raise ConfigError(f"--seed must be an integer from 0 to {_MAX_SEED}, got {args.seed}")
    if not args.no_save:  # before the work: a model stored and its report unwritable was half a result
        if args.report:
            output_file(args.report, "--report")
        if args.repo:
            output_dir(args.repo, "--repo")
    path = Path(args.samples)
    df, manifest, repo_root, set_id = _read_table(path, args.repo)
    args.models, args.cv = _mission_defaults(repo_root, set_id, args.models, args.cv)
    cv = _parse_cv(args.cv)
    if isinstance(cv, int) and cv > len(df):
        raise ConfigError(f"--cv {cv} needs at least {cv} samples, the table has {len(df)}; "
                          f"expected --cv from 2 to {len(df)}, or 'loo'")
    if not _split_names(args.models):
        raise ConfigError("--models is empty")
    if args.workers < 1:
        raise ConfigError(f"--workers must be >= 1, got {args.workers}")
    from surromiss.evaluate import make_runner

    with make_runner(workers=args.workers) as runner:
        fit = fit_frame(df, manifest, args.models, cv=cv, inputs=_split_names(args.inputs),
                        outputs=_split_names(args.outputs), seed=args.seed, path=path, runner=runner)
    res, models, inputs, outputs, skipped = fit.cv, fit.models, fit.inputs, fit.outputs, fit.skipped
    summary = accuracy_summary(res)
    summary.update(samples=str(path), sample_set=set_id, n_excluded_nan=fit.n_excluded, skipped_outputs=skipped)
    best = best_family(res)
    summary["best_family"] = best
    if not args.no_save:
        summary.update(_store(args, res, models, fit.X, fit.Y, repo_root, set_id, path, manifest))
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
        ids = store_models(repo, res, models, X, Y, parents=parents, label=label,
                           meta={} if set_id else {"samples": path.name})
        chain = repo.lineage(ids[next(iter(ids))])[:-1]
        report = Path(args.report or f"accuracy-{next(iter(ids.values()))[:12]}.html")
        write_accuracy_report(res, report, title=f"Surrogate accuracy: {label}", stored=ids, chain=chain)
        return {"repository": str(repo.root), "models": ids, "report": str(report)}
