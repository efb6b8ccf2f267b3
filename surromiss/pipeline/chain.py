"""The whole chain in one call (the demo's): nominal MDA -> DOE -> surrogates -> dynamic study ->
verification -> stored study -> HTML report."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from surromiss.errors import ConfigError
from surromiss.pipeline.doe import mission_function, mission_value, run_doe_step
from surromiss.pipeline.fit import fit_step
from surromiss.pipeline.study import report_step, save_study_step, study_step

__all__ = ["ChainResult", "ChainSettings", "ConsoleProgress", "run_chain", "study_goals"]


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
        n_doe = int(mission_value(spec, "configuration.doe.n", settings.n_doe))
        seed = int(mission_value(spec, "configuration.doe.seed", settings.seed))
        plan = mission_value(spec, "configuration.doe.plan", settings.plan)
        prog.step(f"DOE: {n_doe} x {spec.n_cases} MDA evaluations ({plan}, seed {seed}, {settings.workers} workers)")
        function = mission_function(spec, mda)  # workers get this MDA (26 kB pickled) instead of building theirs
        doe = run_doe_step(spec, repo, n=n_doe, plan=plan, seed=seed, runner=runner, function=function,
                           progress=prog.enabled)
        rep = doe.report
        timings["doe_s"] = time.perf_counter() - t
        prog.note(f"sample set {doe.sample_set_id}: {rep.n_ok} ok, {rep.n_failed} failed, {rep.wall_s:.1f} s")

        t = time.perf_counter()
        prog.step(f"surrogates with cross-validation on {', '.join(outputs)}")
        families = settings.models or ",".join(mission_value(spec, "configuration.surrogates.models", None))
        cv = int(mission_value(spec, "configuration.surrogates.cv", settings.cv))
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
        budget = int(mission_value(spec, "configuration.optimization.budget", settings.budget))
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
