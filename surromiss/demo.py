"""The end-to-end missionisation chain on a mission (HORUS-2B by default), ending in an HTML report.

1. the MDA of the nominal design (figures of merit, discipline plots, DSM);
2. a DOE of the full MDA through a :class:`~surromiss.evaluate.ProcessRunner`, stored as a
   sample set in the repository;
3. surrogates fitted and cross-validated on it (accuracy report and the best model stored);
4. a dynamic NSGA-II study on surrogates with infill points evaluated on the true MDA;
5. verification of the returned front on the true MDA (every front point is a true evaluation,
   with the prediction made before it was evaluated);
6. the study stored in the repository and the HTML report written from the repository.

Progress goes to stderr; :func:`run_demo` returns where everything went.
"""

from __future__ import annotations

import io
import json
import logging
import math
import sys
import time
import warnings
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

import numpy as np

from surromiss.errors import ConfigError

log = logging.getLogger(__name__)

__all__ = ["DemoSettings", "DemoResult", "run_demo", "example_mission"]

_FALLBACK_OBJECTIVES = ("maximize corridor_mean_width", "maximize stable_fraction", "maximize max_lift_to_drag",
                        "minimize mass")


def example_mission(name: str = "horus2b") -> Path:
    """The path of a shipped example mission: the repository's ``examples/`` when present
    (a source checkout), else the package's ``surromiss/data/missions/``."""
    here = Path(__file__).resolve().parent
    for candidate in (here.parent / "examples" / f"{name}.toml", here / "data" / "missions" / f"{name}.toml"):
        if candidate.is_file():
            return candidate
    raise ConfigError(f"the example mission {name!r} is not shipped with this installation "
                      f"(looked in examples/ and surromiss/data/missions/)")


@dataclass(frozen=True)
class DemoSettings:
    """Sizes of the demo chain (None: the mission's ``configuration`` values).

    Parameters
    ----------
    n_doe : int or None
        DOE samples (default ``configuration.doe.n``).
    budget : int or None
        True MDA evaluations of the dynamic study (default ``configuration.optimization.budget``).
    n_init, batch_size : int
        Latin hypercube points the dynamic study adds to the DOE it starts from (default 0),
        and its infill batch.
    models : str or None
        Surrogate families cross-validated (default ``configuration.surrogates.models``).
    cv : int or None
        Folds (default ``configuration.surrogates.cv``).
    pop_size, n_gen : int
        NSGA-II on the surrogates.
    workers : int
        Processes of the runner.
    seed : int or None
        Default ``configuration.doe.seed``.
    """

    n_doe: int | None = None
    budget: int | None = None
    n_init: int = 0
    batch_size: int = 8
    models: str | None = None
    cv: int | None = None
    pop_size: int = 60
    n_gen: int = 50
    workers: int = 2
    seed: int | None = None

    @classmethod
    def quick(cls, **changes) -> "DemoSettings":
        """The reduced size of the test suite (under two minutes on two cores)."""
        base = cls(n_doe=10, budget=12, n_init=0, batch_size=3, models="kriging,rsm", cv=3, pop_size=24, n_gen=15)
        return replace(base, **changes)

    def validate(self):
        for key, low in (("n_doe", 4), ("budget", 4), ("n_init", 0), ("batch_size", 1), ("cv", 2),
                         ("pop_size", 4), ("n_gen", 1), ("workers", 1)):
            v = getattr(self, key)
            if v is None and key in ("n_doe", "budget", "cv"):
                continue
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < low:
                raise ConfigError(f"The '{key}' parameter of the demo must be an int >= {low}, got {v!r}.")
        if self.budget is not None and self.n_init > self.budget:
            raise ConfigError(f"The demo's n_init ({self.n_init}) exceeds its budget ({self.budget}).")


@dataclass
class DemoResult:
    """Where the demo put everything."""

    report: Path
    repository: Path
    study_id: str
    mission_id: str
    sample_set_id: str
    model_id: str | None
    timings: dict = field(default_factory=dict)
    missing_disciplines: list = field(default_factory=list)

    def to_dict(self) -> dict:
        d = asdict(self)
        return {k: str(v) if isinstance(v, Path) else v for k, v in d.items()}


class _Progress:
    def __init__(self, enabled, n_steps):
        self.enabled, self.n_steps, self.k, self.t0 = enabled, n_steps, 0, time.perf_counter()

    def step(self, text):
        self.k += 1
        if self.enabled:
            print(f"[demo {self.k}/{self.n_steps} {time.perf_counter() - self.t0:6.1f} s] {text}", file=sys.stderr,
                  flush=True)

    def note(self, text):
        if self.enabled:
            print(f"    {text}", file=sys.stderr, flush=True)


def _cfg(spec, key):
    """The mission's ``configuration`` value (the validated spec holds the schema default when
    the file is silent): the demo has no default of its own but :meth:`DemoSettings.quick`'s."""
    return spec.nominal().get(key)


def _study_goals(spec, nominal_record):
    """Objectives and constraints of the mission; objectives this MDA cannot compute (NaN at the
    nominal design, e.g. a discipline not installed) are replaced, and said so."""
    objectives = list(_cfg(spec, "configuration.optimization.objectives") or ())
    constraints = list(_cfg(spec, "configuration.optimization.constraints") or ())
    from surromiss.optimize import parse_constraint, parse_objective

    notes, kept = [], []
    for text in objectives:
        name = parse_objective(text).name
        if name in nominal_record and not math.isnan(float(nominal_record[name])):
            kept.append(text)
        else:
            notes.append(f"objective '{text}' dropped: not computed by this MDA")
    for text in _FALLBACK_OBJECTIVES:
        if len(kept) >= max(len(objectives), 1):
            break
        name = parse_objective(text).name
        if text not in kept and all(parse_objective(k).name != name for k in kept) \
                and not math.isnan(float(nominal_record.get(name, math.nan))):
            kept.append(text)
            notes.append(f"objective '{text}' used in its place")
    good_cons = []
    for text in constraints:
        name = parse_constraint(text).name
        if name in nominal_record and not math.isnan(float(nominal_record[name])):
            good_cons.append(text)
        else:
            notes.append(f"constraint '{text}' dropped: not computed by this MDA")
    if not kept:
        raise ConfigError("no objective of the mission can be computed by the available disciplines")
    return kept, good_cons, notes


def _png(fig):
    from surromiss.report.files import figure_png

    return figure_png(fig, dpi=100)


def _fit_surrogates(repo, sample_set, outputs, names, settings, spec, parents):
    """Cross-validate the surrogate families and store the best one (with the CV run) in the repository."""
    from surromiss.report.accuracy import best_family
    from surromiss.surrogates import NaNTargetWarning, cross_validate_models, make_model

    X, Y = sample_set.arrays(outputs)
    ok = np.all(np.isfinite(Y), axis=1)
    models = settings.models or ",".join(_cfg(spec, "configuration.surrogates.models"))
    cv = settings.cv or int(_cfg(spec, "configuration.surrogates.cv"))
    if ok.sum() < max(cv, 4):
        return None, None, None, f"only {int(ok.sum())} samples with every output computed (need {max(cv, 4)})"
    cv = min(cv, int(ok.sum()))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", NaNTargetWarning)
        res = cross_validate_models(models, X, Y, cv=cv, input_names=names, output_names=outputs)
    family = best_family(res)
    model = make_model(family).fit(X[ok], Y[ok])
    saved = repo.save_model(model, cv_result=res, family=family, name=f"{spec.name} surrogates", parents=parents,
                            meta={"families": list(res.model_names)})
    # the dynamic study needs a predictive uncertainty for its exploration infill: the best family
    # if it has one, else kriging when it was cross-validated, else the study's default GP
    study_family = family if getattr(model, "_has_std", False) else (
        "kriging" if "kriging" in res.model_names else None)
    return saved["id"], family, study_family, ""


def run_demo(mission=None, out_dir="surromiss-demo", settings: DemoSettings | None = None, *,
             progress: bool = True, runner=None) -> DemoResult:
    """Run the whole chain and write the HTML report.

    Parameters
    ----------
    mission : path-like or MissionSpec, optional
        Default: the shipped HORUS-2B example (:func:`example_mission`).
    out_dir : path-like
        Holds ``repository/`` (catalog, sample sets, models, studies) and ``report.html``.
    settings : DemoSettings, optional
    progress : bool
        Progress lines on stderr (and the DOE's progress bar).
    runner : Runner, optional
        Default: a :class:`~surromiss.evaluate.ProcessRunner` with ``settings.workers`` processes.
    """
    from surromiss.evaluate import ProcessRunner, run_doe
    from surromiss.mda import build_available_mda
    from surromiss.mission import load_mission
    from surromiss.optimize import DynamicStudy, make_spec
    from surromiss.report.plots import discipline_figures
    from surromiss.report.study import write_study_report
    from surromiss.repository import Repository, code_version

    settings = settings or DemoSettings()
    settings.validate()
    spec = mission if hasattr(mission, "design_space") else load_mission(mission or example_mission())
    space = spec.design_space
    if space.n_var == 0:
        raise ConfigError(f"mission {spec.name!r} has no optimization parameter: nothing to explore")
    out_dir = Path(out_dir)
    prog = _Progress(progress, 6)
    timings, t_all = {}, time.perf_counter()
    repo = Repository(out_dir / "repository")
    mission_info = repo.save_mission(spec)
    own_runner = runner is None
    runner = runner or ProcessRunner(n_workers=settings.workers)
    try:
        # 1. nominal MDA
        t = time.perf_counter()
        mda, missing = build_available_mda(spec)
        prog.step(f"MDA of the nominal design of {spec.name} ({' -> '.join(mda.names)})")
        if missing:
            prog.note(f"not installed, skipped: {', '.join(missing)}")
        nominal = mda.run(spec.nominal())
        record = {k: v for k, v in nominal.record.items() if k != "error.traceback"}
        pngs = {f"{k}.png": _png(fig) for k, fig in discipline_figures(nominal, mda).items()}
        timings["nominal_mda_s"] = time.perf_counter() - t
        prog.note(f"feasible: {record['feasible']}  {record['reasons']}")
        objectives, constraints, goal_notes = _study_goals(spec, record)
        for note in goal_notes:
            prog.note(note)
        problem = make_spec(objectives, constraints)
        outputs = list(problem.output_names)

        # 2. DOE of the full MDA
        t = time.perf_counter()
        n_doe = settings.n_doe or int(_cfg(spec, "configuration.doe.n"))
        seed = settings.seed if settings.seed is not None else int(_cfg(spec, "configuration.doe.seed"))
        plan = _cfg(spec, "configuration.doe.plan")
        prog.step(f"DOE: {n_doe} x {spec.n_cases} MDA evaluations ({plan}, seed {seed}, {settings.workers} workers)")
        function = mda.as_function()  # workers get this MDA (26 kB pickled) instead of building theirs
        doe = run_doe(function, plan=plan, n=n_doe, seed=seed, runner=runner, store=repo,
                      parents=[mission_info["id"]], progress=progress)
        timings["doe_s"] = time.perf_counter() - t
        prog.note(f"sample set {doe.set_id}: {doe.n_ok} ok, {doe.n_failed} failed, {doe.wall_s:.1f} s")

        # 3. surrogates with cross-validation
        t = time.perf_counter()
        prog.step(f"surrogates with cross-validation on {', '.join(outputs)}")
        model_id, family, study_family, model_note = _fit_surrogates(repo, doe.sample_set, outputs, list(space.names), settings, spec,
                                               [doe.set_id])
        timings["surrogates_s"] = time.perf_counter() - t
        prog.note(f"model {model_id}: best family {family}" if model_id else f"surrogates not fitted: {model_note}")

        # 4-5. dynamic study, verified on the true MDA
        t = time.perf_counter()
        budget = settings.budget or int(_cfg(spec, "configuration.optimization.budget"))
        prog.step(f"dynamic NSGA-II study on {study_family or 'GP'} surrogates, from the {doe.n_ok} DOE samples: "
                  f"{budget} more true MDA evaluations, batches of {settings.batch_size}")
        from surromiss.surrogates import make_model
        study = DynamicStudy(function, space, objectives, constraints, budget=budget, n_init=min(settings.n_init, budget),
                             initial=_first_case(doe.sample_set),
                             batch_size=settings.batch_size, runner=runner, as_dict=True,
                             surrogate=make_model(study_family) if study_family else None,
                             pop_size=settings.pop_size, n_gen=settings.n_gen, seed=seed, name="demo")
        result = study.run()
        timings["study_s"] = time.perf_counter() - t
        prog.step(f"verification on the true MDA: {len(result.X)} front points, "
                  f"{int(np.sum(result.trusted))} inside the cross-validated error band")

        # 6. store the study, write the report
        timings["total_s"] = time.perf_counter() - t_all
        provenance = {
            "mission": {"name": spec.name, "version": mission_info["version"], "id": mission_info["id"],
                        "file": str(spec.path) if spec.path else None},
            "sample_set": {"id": doe.set_id, "plan": plan, "n": n_doe, "seed": seed, "n_ok": doe.n_ok,
                           "n_failed": doe.n_failed},
            "model": model_id, "model_note": model_note, "study_surrogate": study_family or "GPModel (default)",
            "code_version": code_version(),
            "python": sys.version.split()[0], "numpy": np.__version__,
            "runner": runner.describe() if hasattr(runner, "describe") else type(runner).__name__,
            "settings": asdict(settings), "timings": timings, "disciplines": mda.names,
            "missing_disciplines": missing, "goal_notes": goal_notes,
            "objectives": objectives, "constraints": constraints, "study": "dynamic",
            "created": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
        }
        files = dict(pngs)
        files["result.json"] = _json_bytes(result.to_dict())
        files["nominal.json"] = _json_bytes(record)
        files["provenance.json"] = _json_bytes(provenance)
        parents = [mission_info["id"], doe.set_id] + ([model_id] if model_id else [])
        meta = {"mission_id": mission_info["id"], "mission_name": spec.name, "mission_version": mission_info["version"],
                "sample_set_id": doe.set_id, "model_id": model_id, "objectives": objectives,
                "constraints": constraints, "study": "dynamic", "n_front": int(len(result.X)),
                "n_evaluations": int(result.n_evaluations)}
        saved = repo.save_study(f"{spec.name} demo", files, meta=meta, parents=parents)
        report = write_study_report(repo, saved["id"], out_dir / "report.html")
        prog.step(f"report written: {report}")
    finally:
        if own_runner:
            runner.close()
        repo.close()
    return DemoResult(report=Path(report), repository=repo.root, study_id=saved["id"], mission_id=mission_info["id"],
                      sample_set_id=doe.set_id, model_id=model_id, timings=timings, missing_disciplines=missing)


def _first_case(sample_set):
    """The DOE samples of the first mission case: the study's function evaluates that case."""
    df = sample_set.frame(include_failed=True)
    return df[df["case"] == df["case"].min()] if len(df) and "case" in df.columns else df


def _json_bytes(obj) -> bytes:
    from surromiss.optimize.result import _jsonable

    buf = io.StringIO()
    json.dump(_jsonable(obj), buf, indent=1, default=str)
    return buf.getvalue().encode("utf-8")
