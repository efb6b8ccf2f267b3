"""Study step: a static or dynamic study from a new design, a stored sample set or a stored model,
stored with its chain of parents; and the report of a stored study."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from surromiss.errors import ConfigError, StoreError
from surromiss.pipeline.doe import mission_function, mission_value
from surromiss.pipeline.fit import _sample_set

__all__ = ["StudyStep", "prior_samples", "report_step", "save_study_step", "study_step", "warm_start_surrogate"]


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
        ``budget`` and ``seed`` default to the mission's ``configuration.optimization`` values (a
        static study on a stored model spends ``n_verify`` evaluations); the rest is passed to
        :class:`~surromiss.optimize.StaticStudy` / :class:`~surromiss.optimize.DynamicStudy`.
    """
    from surromiss.optimize import DynamicStudy, StaticStudy, WorstCaseFunction, make_spec

    space = spec.design_space
    if space.n_var == 0:
        raise ConfigError(f"mission {spec.name!r} has no optimization parameter: nothing to optimise")
    if (model or sample_set) and repo is None:
        raise ConfigError("a study from a stored model or sample set needs the repository that holds it")
    problem = make_spec(objectives, constraints)
    study_kw = dict(study_kw)
    for key in ("budget", "seed"):
        study_kw[key] = mission_value(spec, f"configuration.optimization.{key}", study_kw.get(key))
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
    from surromiss.optimize.infill import StaticInfill
    from surromiss.optimize.stored import StoredSurrogates, check_stored_model

    check_stored_model(stored, space, problem)
    kw = dict(study_kw, n_init=0)
    if static:
        n_verify = int(kw["n_verify"]) if "n_verify" in kw else StaticInfill().n_verify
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


def report_step(repo, study_id, path) -> Path:
    """Write the HTML report of stored study ``study_id`` (with its chain of ids) to ``path``."""
    from surromiss.report.study import write_study_report

    return Path(write_study_report(repo, repo.catalog.resolve(study_id)["id"], Path(path)))
