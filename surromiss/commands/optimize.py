"""``surromiss optimize FILE``: surrogate-based optimisation of a mission's MDA.

Dynamic (adaptive) by default, ``--static`` for DOE -> fit -> NSGA-II -> verification. The
returned front holds true MDA evaluations only, each with its surrogate prediction and error.
``--maps`` adds the performance maps over pairs of design variables. A mission with variant
parameters (several mission cases) is optimised on the worst case over its cases (every true
evaluation runs each case) and also gets the common feasible design space: which designs fly
every mission, which fly some but not all.
"""

from __future__ import annotations

import os
import sys


from surromiss.commands._common import default_help, mission_setting, print_json, print_table
from surromiss.errors import ConfigError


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
    p.add_argument("--ref-point", type=float, nargs="+", default=None, metavar="V",
                   help="hypervolume reference point, one value per objective in its own sign and SI "
                        "units (default: set from the evaluations)")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.set_defaults(func=run)


def _mission_function(spec):
    try:
        from surromiss.mda import MissionFunction
    except ImportError as exc:
        raise ConfigError(f"the MDA (surromiss.mda) is not available in this installation: {exc}") from None
    return MissionFunction(spec, allow_missing=True)


def _settings(args, spec):
    def get(key):
        return mission_setting(spec, f"configuration.optimization.{key}", getattr(args, key))

    objectives = list(get("objectives") or ())
    if not objectives:
        raise ConfigError("no objectives: give --objectives or configuration.optimization.objectives")
    return objectives, list(get("constraints") or ()), int(get("budget")), int(get("seed")), get("mode")


def run(args) -> int:
    import surromiss
    from surromiss.optimize import DynamicStudy, StaticStudy, common_feasible_space
    from surromiss.optimize.mapping import OutputModels, performance_maps
    from surromiss.optimize.problems import archive_arrays
    from surromiss.optimize.result import write_json_atomic

    spec = surromiss.load_mission(args.file)
    objectives, constraints, budget, seed, mode = _settings(args, spec)
    space = spec.design_space
    if space.n_var == 0:
        raise ConfigError(f"mission {spec.name!r} has no optimization parameter: nothing to optimise")
    function = _mission_function(spec)
    _check_names(function, objectives, constraints)
    n_cases = int(getattr(spec, "n_cases", 1))
    study_function = function
    if n_cases > 1:  # several missions: optimise the worst case over them
        from surromiss.optimize import WorstCaseFunction, make_spec

        study_function = WorstCaseFunction(function, list(range(n_cases)), make_spec(objectives, constraints))
    if args.from_doe and not args.repo:
        raise ConfigError("--from-doe needs --repo: the repository that holds the sample set")
    if args.ref_point is not None and len(args.ref_point) != len(objectives):
        raise ConfigError(f"--ref-point needs one value per objective ({len(objectives)}), got {len(args.ref_point)}")
    repo, links, initial = None, None, None
    if args.repo:
        from surromiss.repository import Repository

        repo = Repository(args.repo)
        info = repo.save_mission(spec)
        links = {"mission_id": info["id"], "mission_name": info["name"], "mission_version": info["version"]}
        if args.from_doe:
            initial, links["sample_set_id"] = _prior_samples(repo, args.from_doe, spec, study_function, space)
    runner = _runner(args.workers)
    kw = dict(budget=budget, seed=seed, runner=runner, as_dict=True, repository=repo, output_dir=args.out,
              name=getattr(spec, "name", "mission"), initial=initial, links=links, ref_point=args.ref_point)
    try:
        if mode == "static":
            study = StaticStudy(study_function, space, objectives, constraints, n_verify=args.n_verify, **kw)
        else:
            study = DynamicStudy(study_function, space, objectives, constraints, n_init=args.n_init,
                                 batch_size=args.batch_size, **kw)
        result = study.run()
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
            common = common_feasible_space(function, space, list(range(n_cases)), objectives, constraints,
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
    if args.json:
        print_json(out)
    else:
        rows = [dict(zip(out["variables"], x), **dict(zip(out["objectives"], f)), trusted=t)
                for x, f, t in zip(out["front"]["X"], out["front"]["F"], out["front"]["trusted"])]
        print_table(rows, list(out["variables"]) + list(out["objectives"]) + ["trusted"])
        print(f"{out['n_evaluations']} true evaluations, {len(rows)} points on the verified front, "
              f"{sum(out['front']['trusted'])} trusted", file=sys.stderr)
    return 0


def _check_names(function, objectives, constraints):
    """Objectives and constraints must name what the MDA's disciplines declare."""
    mda = getattr(function, "mda", None)
    if mda is None:
        return
    from surromiss.mda.figures import check_outputs
    from surromiss.optimize import make_spec

    problem = make_spec(objectives, constraints)
    check_outputs(mda.disciplines, [o.name for o in problem.objectives], "objective")
    check_outputs(mda.disciplines, [c.name for c in problem.constraints], "constraint")


def _prior_samples(repo, ref, spec, study_function, space):
    """The sample set ``ref`` as the study's prior evaluations (worst case over the cases)."""
    from surromiss.errors import StoreError

    try:
        ss = repo.sample_set(ref)
    except (StoreError, LookupError) as exc:
        raise ConfigError(f"--from-doe {ref}: {exc}") from None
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
    return frame, ss.id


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
            "stop_reason": result.extra.get("stop_reason")}
