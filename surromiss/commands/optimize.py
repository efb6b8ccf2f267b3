"""``surromiss optimize FILE``: surrogate-based optimisation of a mission's MDA.

Dynamic (adaptive) by default, ``--static`` for DOE -> fit -> NSGA-II -> verification. The
returned front holds true MDA evaluations only, each with its surrogate prediction and error.
``--maps`` adds the performance maps over pairs of design variables. A mission with variant
parameters (several mission cases) is optimised on the worst case over its cases (every true
evaluation runs each case) and also gets the common feasible design space: which designs fly
every mission, which fly some but not all.

``--from-model ID --static`` runs NSGA-II on a stored, cross-validated model (no refit, no DOE) and
verifies ``--n-verify`` front designs on the true MDA, each with its prediction, error and whether
the error is inside the model's cross-validated band; without ``--static`` a dynamic study starts
from that model (its sample set as prior evaluations, its family and hyper-parameters as the warm
start). The study runs through :func:`surromiss.pipeline.study_step`; saved with ``--repo`` it is
linked to its mission version, sample set and model.
"""

from __future__ import annotations

import os
import sys


from surromiss.commands._common import default_help, output_dir, print_json, print_table
from surromiss.errors import ConfigError
from surromiss.pipeline import mission_value


def register(subparsers):
    p = subparsers.add_parser(
        "optimize", help="surrogate-based optimisation of a mission's MDA (NSGA-II on surrogates)",
        description="Fit surrogates of the MDA on a DOE, run NSGA-II on them, refine with infill points "
                    "evaluated on the true MDA (dynamic) or verify a subset (--static). The front "
                    "returned holds true evaluations only.")
    p.add_argument("file", help="mission file (TOML)")
    p.add_argument("--objectives", nargs="+", default=None, metavar="OBJ", help=default_help(
        "e.g. 'minimize dry_mass' 'maximize footprint_area'", "configuration.optimization.objectives"))
    p.add_argument("--constraints", nargs="*", default=None, metavar="CON", help=default_help(
        "e.g. 'corridor_min_width >= 0' 'not flag.untrimmable'", "configuration.optimization.constraints"))
    p.add_argument("--budget", type=int, default=None,
                   help=default_help("true MDA evaluations", "configuration.optimization.budget"))
    p.add_argument("--mode", choices=("dynamic", "static"), default=None, help=default_help(
        "dynamic: adaptive infill; static: one fit, then verification", "configuration.optimization.mode"))
    p.add_argument("--static", dest="mode", action="store_const", const="static", help="the same as --mode static")
    p.add_argument("--n-init", type=int, default=None, help="initial DOE size (dynamic)")
    p.add_argument("--batch-size", type=int, default=5, help="infill points per iteration (default 5)")
    p.add_argument("--n-verify", type=int, default=10, help="designs verified by a static study (default 10)")
    p.add_argument("--seed", type=int, default=None, help=default_help("seed", "configuration.optimization.seed"))
    p.add_argument("--maps", action="store_true", help="also write performance maps over pairs of variables")
    p.add_argument("--cases", action="store_true",
                   help="mission with several cases: also compute the common feasible design space")
    p.add_argument("--n-cases-samples", type=int, default=40,
                   help="designs evaluated for every case for the common feasible space (default 40)")
    p.add_argument("--workers", type=int, default=1, help="worker processes (default 1: serial)")
    p.add_argument("--out", default=None, metavar="DIR", help="folder for result.json, history.json, maps.json")
    p.add_argument("--repo", default=None, metavar="DIR",
                   help="also save the study in this repository, linked to the mission version (and DOE)")
    p.add_argument("--from-doe", default=None, metavar="SET",
                   help="start from this sample set of --repo (id or unique prefix) instead of a new DOE; "
                        "its evaluations are not counted in the budget")
    p.add_argument("--from-model", default=None, metavar="MODEL",
                   help="start from this stored model of --repo (id or unique prefix): with --static, NSGA-II "
                        "on the model itself and its front verified; else a dynamic study warm-started from it")
    p.add_argument("--ref-point", type=float, nargs="+", default=None, metavar="V",
                   help="hypervolume reference point, one value per objective in its own sign and SI "
                        "units (default: set from the evaluations)")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.set_defaults(func=run)


def _settings(args, spec):
    def get(key):
        return mission_value(spec, f"configuration.optimization.{key}", getattr(args, key))

    objectives = list(get("objectives") or ())
    if not objectives:
        raise ConfigError("no objectives: give --objectives or configuration.optimization.objectives")
    return objectives, list(get("constraints") or ()), int(get("budget")), int(get("seed")), get("mode")


def run(args) -> int:
    import surromiss
    from surromiss.optimize import common_feasible_space
    from surromiss.optimize.mapping import OutputModels, performance_maps
    from surromiss.optimize.problems import archive_arrays
    from surromiss.optimize.result import write_json_atomic
    from surromiss.pipeline import mission_function, study_step

    if args.out:
        output_dir(args.out, "--out")
    spec = surromiss.load_mission(args.file)
    objectives, constraints, budget, seed, mode = _settings(args, spec)
    from surromiss.uq.chance import has_chance

    if has_chance(constraints):  # "P(EVENT) >= LEVEL": surrogates over the design and uncertain parameters
        from surromiss.commands._chance import run_chance

        return run_chance(args, spec, objectives, constraints, budget, seed)
    function = mission_function(spec)
    _check_names(function, objectives, constraints)
    if (args.from_doe or args.from_model) and not args.repo:
        from surromiss.repository.store import default_root, existing_root

        found = existing_root()  # the repository the command runs in
        if found is None:
            flag = "--from-doe" if args.from_doe else "--from-model"
            raise ConfigError(f"{flag} needs --repo: the repository that holds it (there is none in "
                              f"{default_root()})")
        args.repo = str(found)
    if args.from_doe and args.from_model:
        raise ConfigError("give --from-doe or --from-model, not both (a model starts from its own sample set)")
    if args.ref_point is not None and len(args.ref_point) != len(objectives):
        raise ConfigError(f"--ref-point needs one value per objective ({len(objectives)}), got {len(args.ref_point)}")
    static = mode == "static"
    kw = dict(budget=budget, seed=seed, output_dir=args.out, ref_point=args.ref_point)
    kw.update(dict(n_verify=args.n_verify) if static else dict(n_init=args.n_init, batch_size=args.batch_size))
    n_cases = int(getattr(spec, "n_cases", 1))
    repo = None
    if args.repo:
        from surromiss.repository import Repository

        repo = Repository(args.repo)
    runner = _runner(args.workers)
    try:
        step = study_step(repo, spec, objectives=objectives, constraints=constraints, static=static,
                          model=args.from_model, sample_set=args.from_doe, function=function, runner=runner, **kw)
        study, result = step.study, step.result
        out = _summary(result)
        if args.maps and study.space_.n_var < 2:
            out["maps"] = []
            out["maps_note"] = "performance maps need at least two design variables"
        elif args.maps:
            _, _, valid, _ = archive_arrays(study.spec_, study.archive_)
            models = OutputModels(study.space_, study.spec_.output_names, random_state=seed)
            models.fit(study.archive_.X, study.archive_.values, valid)
            maps = performance_maps(models.predict, study.space_,
                                    nominal=result.X[0] if len(result.X) else None)
            out["maps"] = [{"x": m["x"], "y": m["y"], "outputs": sorted(m["values"])} for m in maps]
            if args.out:
                out["maps_file"] = write_json_atomic(os.path.join(args.out, "maps.json"), {"maps": maps})
        out["n_cases"] = n_cases
        if args.cases or n_cases > 1:
            common = common_feasible_space(function, spec.design_space, list(range(n_cases)), objectives, constraints,
                                           n_samples=args.n_cases_samples, runner=runner, as_dict=True,
                                           seed=seed)
            out["common_feasible"] = {
                "cases": common["cases"], "n_designs": len(common["X"]),
                "n_fly_all": int(common["flies_all"].sum()),
                "n_fly_some_not_all": int(common["flies_some_not_all"].sum()),
                "per_case_feasible": common["feasible"].sum(axis=0).tolist(),
                "designs_flying_some_not_all": [
                    {"X": x, "missions": m} for x, m, s in zip(common["X"].tolist(), common["missions"],
                                                             common["flies_some_not_all"]) if s]}
            if args.out:
                out["common_feasible_file"] = write_json_atomic(os.path.join(args.out, "common_feasible.json"),
                                                                common)
    finally:
        close = getattr(runner, "close", None)
        if close:
            close()
        if repo is not None:
            repo.close()
    out.update(study_id=step.study_id, chain={k: step.links.get(k) for k in ("mission_id", "sample_set_id",
                                                                                "model_id")})
    if args.json:
        print_json(out)
    else:
        rows = [dict(zip(out["variables"], x), **dict(zip(out["objectives"], f)), trusted=t)
                for x, f, t in zip(out["front"]["X"], out["front"]["F"], out["front"]["trusted"])]
        print_table(rows, list(out["variables"]) + list(out["objectives"]) + ["trusted"])
        print(f"{out['n_evaluations']} true evaluations, {len(rows)} points on the verified front, "
              f"{sum(out['front']['trusted'])} trusted", file=sys.stderr)
        _print_verification(out)
        if step.study_id:
            print(f"study {step.study_id}; report with: surromiss report {step.study_id} --repo {args.repo}",
                  file=sys.stderr)
    return 0


def _print_verification(out):
    """The verified designs of a study on a stored model: prediction, error, trusted."""
    ver = out.get("verification")
    if not ver or "trusted" not in ver:
        return
    names = out["objectives"]
    print_table([dict(zip(out["variables"], x), **{f"{n} pred": p for n, p in zip(names, fp)},
                      **{f"{n} error": e for n, e in zip(names, er)}, trusted=t)
                 for x, fp, er, t in zip(ver["X"], ver["F_pred"], ver["error"], ver["trusted"])],
                list(out["variables"]) + [f"{n} pred" for n in names] + [f"{n} error" for n in names] + ["trusted"])


def _check_names(function, objectives, constraints):
    """Objectives and constraints must name what the MDA's disciplines declare."""
    from surromiss.optimize import make_spec
    from surromiss.optimize.problem import check_output_names, known_outputs

    known = known_outputs(function)
    if known is not None:
        check_output_names(make_spec(objectives, constraints), known, "this MDA")


def _runner(workers):
    if workers is not None and workers < 1:
        raise ConfigError(f"--workers must be >= 1, got {workers}")
    try:
        from surromiss.evaluate import make_runner
    except ImportError:
        return None
    return make_runner(workers=workers)


def _summary(result) -> dict:
    d = result.to_dict()
    d.pop("evaluations", None)
    return {"variables": list(result.variable_names), "objectives": list(result.objective_names),
            "n_evaluations": result.n_evaluations, "front": d["front"], "predicted": d["predicted"],
            "history": d["history"], "saved": result.extra.get("saved", {}),
            "stop_reason": result.extra.get("stop_reason"), "verification": d["extra"].get("verification")}
