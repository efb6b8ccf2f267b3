"""The chain DOE -> fit -> study -> verification -> report, as functions on stored artefacts.

Each step takes a :class:`~surromiss.repository.Repository` and catalogue ids, stores what it
makes, and returns its ids in a small dataclass, so that the chain can be cut anywhere and resumed
from the store (``surromiss doe``, ``fit``, ``optimize``, ``report``, the demo and the examples all
call these functions):

- :func:`run_doe_step`: the mission version, then a sample set of the MDA (parent: the version);
- :func:`fit_step`: surrogate families cross-validated on a sample set, stored (parent: the set);
- :func:`study_step`: a static or dynamic study, from a new design, a stored sample set or a
  stored model (parents: mission version, sample set, model), its front verified on the true MDA;
- :func:`report_step`: the study's HTML report with the chain of ids.

Generic over missions: the mission's MDA is only reached through :func:`mission_function`.
"""

from __future__ import annotations

import json
import logging
import math
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from surromiss.errors import ConfigError, StoreError

log = logging.getLogger(__name__)

__all__ = ["DoeStep", "FitStep", "StudyStep", "mission_function", "run_doe_step", "fit_step", "fit_models",
           "store_models", "study_step", "report_step", "prior_samples", "default_outputs", "choose_columns",
           "FAMILIES"]

#: every surrogate family of the catalogue, in the order ``surromiss fit`` lists them
FAMILIES = "kriging,rbf,mars,svr,ffnn,rsm"
_BOOKKEEPING = {"feasible", "reasons", "spec_hash", "mda_iterations", "mda_converged"}
_NOT_OUTPUTS = ("flag.", "time.", "error.")


def mission_function(spec, mda=None):
    """The mission's MDA as a picklable function (:meth:`surromiss.mda.MDA.as_function`).

    ``mda``: an MDA already built (default: the disciplines installed, missing ones skipped).
    """
    try:
        from surromiss.mda import MissionFunction
    except ImportError as exc:
        raise ConfigError(f"the MDA (surromiss.mda) is not available in this installation: {exc}") from None
    return mda.as_function() if mda is not None else MissionFunction(spec, allow_missing=True)


# -- DOE ------------------------------------------------------------------------------------------
@dataclass
class DoeStep:
    """What :func:`run_doe_step` stored: the mission version and the sample set (with its run report)."""

    mission_id: str
    mission_version: int
    sample_set_id: str
    report: object = field(repr=False)


def run_doe_step(spec, repo, *, n, plan="lhs", seed=0, runner=None, function=None, progress=None,
                 retry_failed=False) -> DoeStep:
    """Store the mission version, then a DOE of its MDA as a sample set whose parent is that version.

    Parameters
    ----------
    spec : MissionSpec
    repo : Repository
    n, plan, seed
        The sampling plan (:func:`surromiss.sampling.sample`).
    runner : Runner, optional
        Default: :func:`surromiss.evaluate.run_doe`'s.
    function : callable, optional
        The MDA function (default :func:`mission_function`).
    progress, retry_failed
        As :func:`surromiss.evaluate.run_doe`.
    """
    from surromiss.evaluate import run_doe

    version = repo.save_mission(spec)
    function = function if function is not None else mission_function(spec)
    report = run_doe(function, plan=plan, n=n, seed=seed, runner=runner, store=repo, parents=[version["id"]],
                     retry_failed=retry_failed, progress=progress)
    return DoeStep(version["id"], int(version["version"]), report.set_id, report)


# -- fit ------------------------------------------------------------------------------------------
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


def make_families(families, seed=0) -> dict:
    """``{family: unfitted surrogate}`` from ``"kriging,rbf"`` (or a list), seeded where a family takes one."""
    from surromiss.surrogates import MODELS, make_model

    names = [v.strip() for v in families.split(",") if v.strip()] if isinstance(families, str) else list(families)
    if not names:
        raise ConfigError("no surrogate family given; expected some of " + ", ".join(MODELS))
    out = {}
    for n in names:
        key = n.lower()
        if key not in MODELS:
            raise ConfigError(f"unknown surrogate {n!r}; expected some of {', '.join(MODELS)}")
        if key == "ffnn":
            try:
                import torch  # noqa: F401
            except ImportError:
                raise ConfigError("the ffnn surrogate needs torch: pip install 'surromiss[nn]'") from None
        params = {"random_state": seed} if "random_state" in MODELS[key]().get_params() else {}
        out[key] = make_model(key, **params)
    return out


def fit_models(X, Y, models, *, cv=5, seed=0, input_names=None, output_names=None):
    """Cross-validate ``models`` (``{family: surrogate}``) on the rows of ``Y`` finite everywhere.

    Returns
    -------
    CVResult
        Of :func:`surromiss.surrogates.cross_validate_models` (with every family fitted on all rows).
    ok : (n,) bool
        The rows used.
    """
    from surromiss.surrogates import NaNTargetWarning, cross_validate_models

    ok = np.all(np.isfinite(Y), axis=1)
    n_ok = int(ok.sum())
    if n_ok == 0:
        raise ConfigError("every sample has a missing (NaN) output: nothing to fit")
    if cv != "loo" and cv > n_ok:
        raise ConfigError(f"{cv}-fold cross-validation needs at least {cv} samples with every output finite, "
                          f"got {n_ok}")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", NaNTargetWarning)
        res = cross_validate_models(models, X[ok], Y[ok], cv=cv, random_state=seed, input_names=input_names,
                                    output_names=output_names)
    return res, ok


def store_models(repo, res, models, X, Y, *, parents=(), label="samples", meta=None, only=None) -> dict:
    """Store every family of ``res`` (or those in ``only``) fitted on all ``X, Y``; ``{family: id}``."""
    from sklearn.base import clone

    ids = {}
    for fam, model in models.items():
        if only is not None and fam not in only:
            continue
        full = res.estimators.get(fam)
        full = clone(model).fit(X, Y) if full is None else full
        ids[fam] = repo.save_model(full, cv_result=res, family=fam, name=f"{label}: {fam}", parents=list(parents),
                                   meta=dict(meta or {}))["id"]
    return ids


@dataclass
class FitStep:
    """What :func:`fit_step` stored: ``models`` (family -> id), the best family and the CV run."""

    sample_set_id: str
    models: dict
    best: str
    cv: object = field(repr=False)
    inputs: list = field(default_factory=list)
    outputs: list = field(default_factory=list)
    skipped: dict = field(default_factory=dict)
    n_excluded: int = 0

    @property
    def best_id(self):
        return self.models.get(self.best)


def fit_step(repo, sample_set_ref, families=FAMILIES, *, cv=5, outputs=None, inputs=None, seed=0,
             store="all", name=None) -> FitStep:
    """Cross-validate surrogate families on a stored sample set and store them (parent: the set).

    Parameters
    ----------
    repo : Repository
    sample_set_ref : str
        Sample-set id (or unique prefix).
    families : str or list of str
        Comma-separated families (default every one).
    cv : int or "loo"
    outputs, inputs : list of str, optional
        Default: the set's design variables and every figure of merit (:func:`default_outputs`).
    seed : int
        Of the folds and the models.
    store : "all", "best" or "none"
        Which fitted families go into the store.
    name : str, optional
        Label of the stored models (default the sample set's name).
    """
    from surromiss.report.accuracy import best_family

    if store not in ("all", "best", "none"):
        raise ConfigError(f"store must be 'all', 'best' or 'none', got {store!r}")
    ss = _sample_set(repo, sample_set_ref)
    df = ss.frame()
    inputs, outputs, skipped = choose_columns(df, ss.manifest, inputs, outputs,
                                              min_finite=2 if cv == "loo" else cv)
    models = make_families(families, seed)
    X, Y = df[inputs].to_numpy(dtype=float), df[outputs].to_numpy(dtype=float)
    res, ok = fit_models(X, Y, models, cv=cv, seed=seed, input_names=inputs, output_names=outputs)
    best = best_family(res)
    ids = {} if store == "none" else store_models(
        repo, res, models, X[ok], Y[ok], parents=[ss.id], label=name or ss.manifest.get("name") or ss.id[:12],
        only={best} if store == "best" else None)
    return FitStep(ss.id, ids, best, res, inputs, outputs, skipped, int(len(Y) - ok.sum()))


def _sample_set(repo, ref):
    try:
        return repo.sample_set(ref)
    except (StoreError, LookupError) as exc:
        raise ConfigError(f"sample set {ref}: {exc}") from None


# -- study ----------------------------------------------------------------------------------------
def prior_samples(repo, ref, spec, study_function, space):
    """``(frame, id)``: the sample set ``ref`` as a study's prior evaluations (worst case over the cases)."""
    ss = _sample_set(repo, ref)
    names = list(ss.manifest["design_space"]["names"])
    if names != list(space.names):
        raise ConfigError(f"sample set {ref}: its design variables {names} are not the mission's {list(space.names)}")
    frame = ss.frame(include_failed=True)
    n_cases = int(getattr(spec, "n_cases", 1))
    if n_cases > 1:
        from surromiss.optimize.mapping import worst_case_samples

        if frame["case"].nunique() != n_cases:
            raise ConfigError(f"sample set {ref}: it has {frame['case'].nunique()} mission cases, the mission "
                              f"{n_cases}")
        frame = worst_case_samples(frame, study_function, names)
    elif "case" in frame.columns and len(frame):
        frame = frame[frame["case"] == frame["case"].min()]
    return frame, ss.id


@dataclass
class StudyStep:
    """What :func:`study_step` ran and stored (``study_id`` None without a repository)."""

    study_id: str | None
    result: object = field(repr=False)
    study: object = field(repr=False)
    mission_id: str | None = None
    sample_set_id: str | None = None
    model_id: str | None = None
    family: str | None = None


def _sample_set_of_model(repo, stored):
    for ref in stored.parents:
        if repo.catalog.resolve(ref)["kind"] == "sample_set":
            return repo.catalog.resolve(ref)["id"]
    raise ConfigError(f"model {stored.id[:12]} has no sample set among its parents: a study needs the samples it "
                      "was fitted on")


def warm_start_surrogate(stored, objectives):
    """The dynamic study's surrogate from a stored model: an unfitted copy of its family with its
    hyper-parameters; for kriging its fitted ``theta`` (geometric mean over the objectives) as ``theta0``
    of warm-started refits."""
    from sklearn.base import clone

    est = clone(stored.model)
    theta = getattr(stored.model, "theta_", None)
    if theta is None:
        return est
    theta = np.atleast_2d(theta)
    rows = [list(stored.output_names).index(o.name) for o in objectives] if len(theta) == len(
        stored.output_names) else list(range(len(theta)))
    lo, hi = est.get_params()["theta_bounds"]
    theta0 = np.clip(np.exp(np.log(theta[rows]).mean(axis=0)), lo, hi)
    return est.set_params(theta0=theta0, warm_start=True)


def study_step(repo, spec, *, objectives, constraints=(), static=False, model=None, sample_set=None,
               function=None, runner=None, name=None, files=None, meta=None, **study_kw) -> StudyStep:
    """Run a static or dynamic study of ``spec``'s MDA and store it (parents: mission version, set, model).

    Parameters
    ----------
    repo : Repository or None
        Where the study goes (None: not stored).
    spec : MissionSpec
    objectives, constraints : list of str
    static : bool
        Static (one fit, NSGA-II on it, verification) or dynamic (infill batches).
    model : str, optional
        A stored model id: the study starts from it and from its sample set. Static: NSGA-II on the
        model itself (no refit, no DOE), ``n_verify`` front designs verified on the true MDA, each
        trusted if its error is inside the model's cross-validated band. Dynamic: the set's samples
        as prior evaluations, the model's family and hyper-parameters as the warm start
        (:func:`warm_start_surrogate`).
    sample_set : str, optional
        A stored sample set as prior evaluations (not counted in the budget).
    function : callable, optional
        The MDA function (default :func:`mission_function`); with several mission cases the study
        runs on the worst case over them.
    runner : Runner, optional
    name : str, optional
        Study name (default the mission's).
    files, meta : dict, optional
        More files (name -> bytes) and metadata stored with the study.
    **study_kw
        Passed to :class:`~surromiss.optimize.StaticStudy` / :class:`~surromiss.optimize.DynamicStudy`.
    """
    from surromiss.optimize import DynamicStudy, StaticStudy, WorstCaseFunction, make_spec

    space = spec.design_space
    if space.n_var == 0:
        raise ConfigError(f"mission {spec.name!r} has no optimization parameter: nothing to optimise")
    if (model or sample_set) and repo is None:
        raise ConfigError("a study from a stored model or sample set needs the repository that holds it")
    problem = make_spec(objectives, constraints)
    function = function if function is not None else mission_function(spec)
    n_cases = int(getattr(spec, "n_cases", 1))
    study_function = function if n_cases <= 1 else WorstCaseFunction(function, list(range(n_cases)), problem)
    links, stored = {}, None
    if repo is not None:
        info = repo.save_mission(spec)
        links = {"mission_id": info["id"], "mission_name": info["name"], "mission_version": info["version"]}
    if model is not None:
        stored = _load_model(repo, model)
        sample_set = sample_set or _sample_set_of_model(repo, stored)
    initial = None
    if sample_set is not None:
        initial, links["sample_set_id"] = prior_samples(repo, sample_set, spec, study_function, space)
    if stored is not None:
        links["model_id"] = stored.id
        study_kw = _from_model(stored, space, problem, static, study_kw)
    cls = StaticStudy if static else DynamicStudy
    name = name or getattr(spec, "name", "mission")
    study = cls(study_function, space, objectives, constraints, runner=runner, as_dict=True, name=name,
                initial=initial, **study_kw)
    result = study.run()
    if stored is not None and static:
        _trust_verification(result, stored, problem)
    study_id = None
    if repo is not None:
        study_id = _save_study(repo, result, name, links, files, meta)
    return StudyStep(study_id, result, study, links.get("mission_id"), links.get("sample_set_id"),
                     links.get("model_id"), stored.family if stored is not None else None)


def _load_model(repo, ref):
    try:
        return repo.load_model(ref)
    except (StoreError, LookupError) as exc:
        raise ConfigError(f"--from-model {ref}: {exc}") from None


def _from_model(stored, space, problem, static, study_kw):
    """The study's keywords for a start from ``stored`` (checked against the design space and goals)."""
    from surromiss.optimize.stored import StoredSurrogates, check_stored_model

    check_stored_model(stored, space, problem)
    kw = dict(study_kw, n_init=0)
    if static:
        n_verify = int(kw.get("n_verify", 10))
        kw.update(surrogates=StoredSurrogates(stored, space, problem, random_state=kw.get("seed")),
                  budget=n_verify)
    else:
        kw["surrogate"] = warm_start_surrogate(stored, problem.objectives)
    return kw


def _trust_verification(result, stored, problem):
    """Each verified design's error against the stored model's cross-validated band (per objective)."""
    ver = result.extra.get("verification")
    if not ver:
        return
    band = stored.band()[[list(stored.output_names).index(o.name) for o in problem.objectives]]
    err = np.asarray(ver["error"], float).reshape(-1, len(band))
    ver["band"] = band
    ver["trusted"] = np.all(np.abs(err) <= band, axis=1)
    result.extra.update(model_family=stored.family, model_id=stored.id)


def _save_study(repo, result, name, links, files=None, meta=None):
    """Store ``result`` (``result.json``, ``history.json`` and ``files``) with its links as parents."""
    record = result.to_dict()
    out = {"result.json": json.dumps(record, indent=1).encode(),
           "history.json": json.dumps({"name": name, "history": record["history"]}, indent=1).encode()}
    out.update(files or {})
    info = dict(links, study=result.extra.get("study"), n_evaluations=int(result.n_evaluations),
                objectives=list(result.objective_names), front_size=int(len(result.X)), n_front=int(len(result.X)))
    info.update(meta or {})
    parents = [links[k] for k in ("mission_id", "sample_set_id", "model_id") if links.get(k)]
    saved = repo.save_study(name, out, meta=info, parents=parents)
    result.extra["saved"] = {"repository": saved}
    return saved["id"]


# -- report ---------------------------------------------------------------------------------------
def report_step(repo, study_id, path) -> Path:
    """Write the HTML report of stored study ``study_id`` (with its chain of ids) to ``path``."""
    from surromiss.report.study import write_study_report

    return Path(write_study_report(repo, repo.catalog.resolve(study_id)["id"], Path(path)))
