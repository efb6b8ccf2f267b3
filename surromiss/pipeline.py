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


def _sample_set(repo, ref, label="sample set"):
    try:
        return repo.sample_set(ref)
    except (StoreError, LookupError) as exc:
        raise ConfigError(f"{label} {ref}: {exc}") from None


# -- study ----------------------------------------------------------------------------------------
def prior_samples(repo, ref, spec, study_function, space):
    """``(frame, id)``: the sample set ``ref`` as a study's prior evaluations (worst case over the cases).

    Errors name it as ``surromiss optimize --from-doe`` does."""
    ss = _sample_set(repo, ref, "--from-doe")
    names = list(ss.manifest["design_space"]["names"])
    if names != list(space.names):
        raise ConfigError(f"--from-doe {ref}: the sample set's design variables {names} are not the mission's "
                          f"{list(space.names)}")
    frame = ss.frame(include_failed=True)
    n_cases = int(getattr(spec, "n_cases", 1))
    if n_cases > 1:
        from surromiss.optimize.mapping import worst_case_samples

        if frame["case"].nunique() != n_cases:
            raise ConfigError(f"--from-doe {ref}: the sample set has {frame['case'].nunique()} mission cases, "
                              f"the mission {n_cases}")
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
    name: str = "study"
    links: dict = field(default_factory=dict)
    family: str | None = None

    @property
    def mission_id(self):
        return self.links.get("mission_id")

    @property
    def sample_set_id(self):
        return self.links.get("sample_set_id")

    @property
    def model_id(self):
        return self.links.get("model_id")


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
               model_link=None, function=None, runner=None, name=None, save=True, **study_kw) -> StudyStep:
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
    model_link : str, optional
        A stored model recorded as the study's parent without starting from it (the study fits its
        own ``surrogate=`` of that family, as the demo does).
    function : callable, optional
        The MDA function (default :func:`mission_function`); with several mission cases the study
        runs on the worst case over them.
    runner : Runner, optional
    name : str, optional
        Study name (default the mission's).
    save : bool, default True
        Store the study now (False: later, with :func:`save_study_step`, e.g. with more files).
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
    if model_link is not None:
        links["model_id"] = repo.catalog.resolve(model_link)["id"]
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
    step = StudyStep(None, result, study, name, links, stored.family if stored is not None else None)
    if repo is not None and save:
        save_study_step(repo, step)
    return step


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


def save_study_step(repo, step, files=None, meta=None) -> str:
    """Store the study of ``step`` (``result.json``, ``history.json`` and ``files``), its links as
    parents (mission version, sample set, model) and in its metadata; set and return ``step.study_id``."""
    result, name, links = step.result, step.name, step.links
    record = result.to_dict()
    out = {"result.json": json.dumps(record, indent=1).encode(),
           "history.json": json.dumps({"name": name, "history": record["history"]}, indent=1).encode()}
    out.update(files or {})
    info = dict(links, study=result.extra.get("study"), n_evaluations=int(result.n_evaluations),
                objectives=list(result.objective_names), front_size=int(len(result.X)), n_front=int(len(result.X)))
    info.update(meta or {})
    parents = [links[k] for k in ("mission_id", "sample_set_id", "model_id") if links.get(k)]
    saved = repo.save_study(name, out, meta=info, parents=parents)
    result.extra.setdefault("saved", {})["repository"] = saved
    step.study_id = saved["id"]
    return step.study_id


# -- report ---------------------------------------------------------------------------------------
def report_step(repo, study_id, path) -> Path:
    """Write the HTML report of stored study ``study_id`` (with its chain of ids) to ``path``."""
    from surromiss.report.study import write_study_report

    return Path(write_study_report(repo, repo.catalog.resolve(study_id)["id"], Path(path)))


# -- the whole chain --------------------------------------------------------------------------------
class ConsoleProgress:
    """Progress lines of a chain on stderr: ``[LABEL k/n  t s] text`` and indented notes."""

    def __init__(self, label="chain", n_steps=6, enabled=True):
        import time

        self.label, self.n_steps, self.enabled, self.k, self._clock = label, n_steps, enabled, 0, time.perf_counter
        self.t0 = self._clock()

    def _write(self, line):
        import sys

        if self.enabled:
            sys.stderr.write(line + "\n")
            sys.stderr.flush()

    def step(self, text):
        self.k += 1
        self._write(f"[{self.label} {self.k}/{self.n_steps} {self._clock() - self.t0:6.1f} s] {text}")

    def note(self, text):
        self._write(f"    {text}")


def _computed(record, name):
    return name in record and not math.isnan(float(record[name]))


def study_goals(spec, record, fallback=()):
    """``(objectives, constraints, notes)`` of the mission that its MDA computes at the nominal design
    ``record``; an objective it cannot compute (NaN, e.g. a discipline not installed) is replaced by the
    first ``fallback`` objective it computes, and said so in ``notes``."""
    from surromiss.optimize import parse_constraint, parse_objective

    cfg = spec.nominal()
    objectives = list(cfg.get("configuration.optimization.objectives") or ())
    constraints = list(cfg.get("configuration.optimization.constraints") or ())
    notes, kept = [], []
    for text in objectives:
        if _computed(record, parse_objective(text).name):
            kept.append(text)
        else:
            notes.append(f"objective '{text}' dropped: not computed by this MDA")
    for text in fallback:
        if len(kept) >= max(len(objectives), 1):
            break
        name = parse_objective(text).name
        if all(parse_objective(k).name != name for k in kept) and _computed(record, name):
            kept.append(text)
            notes.append(f"objective '{text}' used in its place")
    good_cons = []
    for text in constraints:
        if _computed(record, parse_constraint(text).name):
            good_cons.append(text)
        else:
            notes.append(f"constraint '{text}' dropped: not computed by this MDA")
    if not kept:
        raise ConfigError("no objective of the mission can be computed by the available disciplines")
    return kept, good_cons, notes


@dataclass
class ChainResult:
    """Where :func:`run_chain` put everything."""

    report: Path
    repository: Path
    study_id: str
    mission_id: str
    sample_set_id: str
    model_id: str | None
    timings: dict = field(default_factory=dict)
    missing_disciplines: list = field(default_factory=list)

    def to_dict(self) -> dict:
        from dataclasses import asdict

        return {k: str(v) if isinstance(v, Path) else v for k, v in asdict(self).items()}


@dataclass(frozen=True)
class ChainSettings:
    """Sizes of :func:`run_chain` (None: the mission's ``configuration`` value)."""

    n_doe: int | None = None
    plan: str | None = None
    seed: int | None = None
    models: str | None = None
    cv: int | None = None
    budget: int | None = None
    n_init: int = 0
    batch_size: int = 8
    pop_size: int = 60
    n_gen: int = 50
    workers: int = 2
    fallback_objectives: tuple = ()
    name: str = "chain"


def _cfg(spec, key, given):
    if given is not None:
        return given
    value = spec.nominal().get(key)
    if value is None:
        raise ConfigError(f"the mission {spec.name!r} gives no {key} and none was given")
    return value


def _json_bytes(obj) -> bytes:
    from surromiss.optimize.result import _jsonable

    return json.dumps(_jsonable(obj), indent=1, default=str).encode("utf-8")


def _study_family(fit):
    """The dynamic study's family: the best one if it predicts a standard deviation (for its exploration
    infill), else kriging when it was cross-validated, else the study's default kriging (None)."""
    if fit is None:
        return None
    if getattr(fit.cv.estimators.get(fit.best), "_has_std", False):
        return fit.best
    return "kriging" if "kriging" in fit.cv.model_names else None


def run_chain(spec, out_dir, settings: ChainSettings, *, runner=None, progress=None) -> ChainResult:
    """Nominal MDA -> DOE -> surrogates (CV, best stored) -> dynamic study verified on the true MDA ->
    stored study -> HTML report, in ``out_dir`` (``repository/`` and ``report.html``).

    Parameters
    ----------
    spec : MissionSpec
    out_dir : path-like
    settings : ChainSettings
    runner : Runner, optional
        Default: a :class:`~surromiss.evaluate.ProcessRunner` with ``settings.workers`` processes.
    progress : ConsoleProgress, optional
        Told each step (default: silent).
    """
    import sys
    import time
    from dataclasses import asdict

    from surromiss.evaluate import ProcessRunner
    from surromiss.mda import build_available_mda
    from surromiss.optimize import make_spec
    from surromiss.report.files import figure_png
    from surromiss.report.plots import discipline_figures
    from surromiss.repository import Repository, code_version
    from surromiss.surrogates import make_model

    if spec.design_space.n_var == 0:
        raise ConfigError(f"mission {spec.name!r} has no optimization parameter: nothing to explore")
    out_dir = Path(out_dir)
    prog = progress or ConsoleProgress(enabled=False)
    timings, t_all = {}, time.perf_counter()
    repo = Repository(out_dir / "repository")
    own_runner = runner is None
    runner = runner or ProcessRunner(n_workers=settings.workers)
    try:
        t = time.perf_counter()
        mda, missing = build_available_mda(spec)
        prog.step(f"MDA of the nominal design of {spec.name} ({' -> '.join(mda.names)})")
        if missing:
            prog.note(f"not installed, skipped: {', '.join(missing)}")
        nominal = mda.run(spec.nominal())
        record = {k: v for k, v in nominal.record.items() if k != "error.traceback"}
        files = {f"{k}.png": figure_png(fig, dpi=100) for k, fig in discipline_figures(nominal, mda).items()}
        timings["nominal_mda_s"] = time.perf_counter() - t
        prog.note(f"feasible: {record['feasible']}  {record['reasons']}")
        objectives, constraints, goal_notes = study_goals(spec, record, settings.fallback_objectives)
        for note in goal_notes:
            prog.note(note)
        outputs = list(make_spec(objectives, constraints).output_names)

        t = time.perf_counter()
        n_doe = int(_cfg(spec, "configuration.doe.n", settings.n_doe))
        seed = int(_cfg(spec, "configuration.doe.seed", settings.seed))
        plan = _cfg(spec, "configuration.doe.plan", settings.plan)
        prog.step(f"DOE: {n_doe} x {spec.n_cases} MDA evaluations ({plan}, seed {seed}, {settings.workers} workers)")
        function = mission_function(spec, mda)  # workers get this MDA (26 kB pickled) instead of building theirs
        doe = run_doe_step(spec, repo, n=n_doe, plan=plan, seed=seed, runner=runner, function=function,
                           progress=prog.enabled)
        rep = doe.report
        timings["doe_s"] = time.perf_counter() - t
        prog.note(f"sample set {doe.sample_set_id}: {rep.n_ok} ok, {rep.n_failed} failed, {rep.wall_s:.1f} s")

        t = time.perf_counter()
        prog.step(f"surrogates with cross-validation on {', '.join(outputs)}")
        families = settings.models or ",".join(_cfg(spec, "configuration.surrogates.models", None))
        cv = int(_cfg(spec, "configuration.surrogates.cv", settings.cv))
        n_ok = int(np.all(np.isfinite(rep.sample_set.arrays(outputs)[1]), axis=1).sum())
        fit, model_note = None, ""
        if n_ok < max(cv, 4):
            model_note = f"only {n_ok} samples with every output computed (need {max(cv, 4)})"
        else:
            fit = fit_step(repo, doe.sample_set_id, families, cv=min(cv, n_ok), outputs=outputs, seed=seed,
                           store="best", name=f"{spec.name} surrogates")
        model_id = fit.best_id if fit else None
        study_family = _study_family(fit)
        timings["surrogates_s"] = time.perf_counter() - t
        prog.note(f"model {model_id}: best family {fit.best}" if fit else f"surrogates not fitted: {model_note}")

        t = time.perf_counter()
        budget = int(_cfg(spec, "configuration.optimization.budget", settings.budget))
        prog.step(f"dynamic NSGA-II study on {study_family or 'GP'} surrogates, from the {rep.n_ok} DOE samples: "
                  f"{budget} more true MDA evaluations, batches of {settings.batch_size}")
        step = study_step(repo, spec, objectives=objectives, constraints=constraints, sample_set=doe.sample_set_id,
                          model_link=model_id, function=function, runner=runner, name=f"{spec.name} {settings.name}",
                          save=False, budget=budget, n_init=min(settings.n_init, budget),
                          batch_size=settings.batch_size, surrogate=make_model(study_family) if study_family else None,
                          pop_size=settings.pop_size, n_gen=settings.n_gen, seed=seed)
        result = step.result
        timings["study_s"] = time.perf_counter() - t
        timings["total_s"] = time.perf_counter() - t_all
        provenance = {
            "mission": {"name": spec.name, "version": doe.mission_version, "id": doe.mission_id,
                        "file": str(spec.path) if spec.path else None},
            "sample_set": {"id": doe.sample_set_id, "plan": plan, "n": n_doe, "seed": seed, "n_ok": rep.n_ok,
                           "n_failed": rep.n_failed},
            "model": model_id, "model_note": model_note, "study_surrogate": study_family or "kriging (default)",
            "code_version": code_version(), "python": sys.version.split()[0], "numpy": np.__version__,
            "runner": runner.describe() if hasattr(runner, "describe") else type(runner).__name__,
            "settings": asdict(settings), "timings": timings, "disciplines": mda.names,
            "missing_disciplines": missing, "goal_notes": goal_notes, "objectives": objectives,
            "constraints": constraints, "study": "dynamic", "created": time.strftime("%Y-%m-%dT%H:%M:%S%z")}
        files.update({"nominal.json": _json_bytes(record), "provenance.json": _json_bytes(provenance)})
        save_study_step(repo, step, files, meta={"mission_name": spec.name, "constraints": constraints})
        prog.step(f"verification on the true MDA: {len(result.X)} front points, "
                  f"{int(np.sum(result.trusted))} inside the cross-validated error band")
        report = report_step(repo, step.study_id, out_dir / "report.html")
        prog.step(f"report written: {report}")
    finally:
        if own_runner:
            runner.close()
        repo.close()
    return ChainResult(report=report, repository=repo.root, study_id=step.study_id, mission_id=doe.mission_id,
                       sample_set_id=doe.sample_set_id, model_id=model_id, timings=timings,
                       missing_disciplines=missing)
