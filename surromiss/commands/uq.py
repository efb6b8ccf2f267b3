"""``surromiss uq FILE``: probability of mission success under the mission's dispersions.

The mission's ``uncertain`` parameters are propagated by Monte Carlo through surrogates fitted on a
DOE over the optimization and uncertain parameters, checked against the true MDA on a sub-sample
of the same Monte Carlo points (both DOEs stored in the repository: a re-run reuses them), with
the dispersed footprint and the Sobol indices (:func:`surromiss.uq.mission.run_uq`).
"""

from __future__ import annotations

import sys

from surromiss.commands._common import default_help, print_json, print_table
from surromiss.errors import ConfigError
from surromiss.pipeline import mission_value


def register(subparsers):
    p = subparsers.add_parser(
        "uq", help="probability of mission success, dispersed footprint and Sobol indices under dispersions",
        description="Monte Carlo of the mission's uncertain parameters through surrogates, checked on the true "
                    "MDA; probability of success with its interval, quantiles, dispersed footprint, Sobol indices.")
    p.add_argument("file", help="mission file (TOML) with uncertain parameters")
    p.add_argument("--n", type=int, default=None, help=default_help("Monte Carlo samples on the surrogates",
                                                                    "configuration.uq.n"))
    p.add_argument("--true-mda", type=int, default=None, dest="true_mda", help=default_help(
        "Monte Carlo samples through the true MDA", "configuration.uq.true_mda"))
    p.add_argument("--n-doe", type=int, default=None, dest="n_doe", help=default_help(
        "DOE size of the surrogates", "configuration.uq.n_doe"))
    p.add_argument("--sobol-n", type=int, default=None, dest="sobol_n", help=default_help(
        "SALib base sample", "configuration.uq.sobol_n"))
    p.add_argument("--seed", type=int, default=None, help=default_help("seed", "configuration.uq.seed"))
    p.add_argument("--direct", action="store_true",
                   help="Monte Carlo through the true MDA alone (--true-mda samples; no surrogates, no Sobol indices)")
    p.add_argument("--workers", type=int, default=None, help="worker processes (default: one per core; 1: serial)")
    p.add_argument("--repo", default=None, metavar="DIR",
                   help="repository folder (default: $SURROMISS_REPO or the current directory)")
    p.add_argument("--report", default=None, metavar="HTML", help="write the HTML report there")
    p.add_argument("--out", default=None, metavar="JSON", help="write the full result (with the footprints) there")
    p.add_argument("--no-progress", action="store_true", help="no progress bars")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.set_defaults(func=run)


def _count(name, value, low):
    if value < low:
        raise ConfigError(f"{name} must be >= {low}, got {value}")
    return value


def run(args) -> int:
    import surromiss
    from surromiss.evaluate import make_runner
    from surromiss.repository import Repository
    from surromiss.uq.mission import check_true_mda, run_uq, run_uq_direct

    spec = surromiss.load_mission(args.file)
    get = lambda key: mission_value(spec, f"configuration.uq.{key}", getattr(args, key, None))  # noqa: E731
    n, true_mda, n_doe = _count("--n", int(get("n")), 2), _count("--true-mda", int(get("true_mda")), 0), \
        _count("--n-doe", int(get("n_doe")), 4)
    sobol_n = _count("--sobol-n", int(get("sobol_n")), 2)
    declared = spec.parameters.get("configuration.uq.true_mda")
    if not args.direct and true_mda > n and args.true_mda is None and not getattr(declared, "given", True):
        true_mda = n  # the declared default, on a Monte Carlo smaller than it: every point through the true MDA
    if not args.direct:
        check_true_mda(true_mda, n)  # before the repository is opened
    if args.workers is not None and args.workers < 1:
        raise ConfigError(f"--workers must be >= 1, got {args.workers}")
    repo = Repository(args.repo)
    runner = make_runner(workers=args.workers)
    progress = False if (args.no_progress or args.json) else None
    try:
        if args.direct:
            result = run_uq_direct(spec, repo, n=_count("--true-mda", true_mda, 2), seed=int(get("seed")),
                                   confidence=float(get("confidence")), interval=get("interval"), runner=runner,
                                   progress=progress)
        else:
            result = run_uq(spec, repo, n=n, true_mda=true_mda, n_doe=n_doe, seed=int(get("seed")),
                            confidence=float(get("confidence")), interval=get("interval"), sobol_n=sobol_n,
                            sensitivity_outputs=tuple(get("sensitivity_outputs")), runner=runner, progress=progress)
    finally:
        runner.close()
        repo.close()
    if args.report:
        from surromiss.report.uq import uq_report

        result["report"] = str(uq_report(result).write(args.report))
    if args.out:
        from surromiss.optimize.result import write_json_atomic

        result["out"] = str(write_json_atomic(args.out, result))
    if args.json:
        shown = {k: v for k, v in result.items() if k not in ("nominal_footprint", "dispersed_footprint", "nominal")}
        shown["dispersed_footprint"] = None if not result["dispersed_footprint"] else {
            "n_runs": result["dispersed_footprint"]["n_runs"], "percentiles": result["dispersed_footprint"]["percentiles"]}
        print_json(shown)
        return 0
    rows = [{"condition": c, "P": e["p"], "lower": e["lower"], "upper": e["upper"],
             "P true MDA": ((result["check"] or {}).get("probability", {}).get(c) or {}).get("true", {}).get("p")}
            for c, e in result["probability"].items()]
    print_table(rows, ["condition", "P", "lower", "upper", "P true MDA"])
    if result["sobol"]:
        for out, s in result["sobol"]["indices"].items():
            if "S1" in s:
                print(f"\nSobol indices of {out}")
                print_table([{"input": i, "S1": a, "ST": b} for i, a, b in zip(result["sobol"]["inputs"], s["S1"],
                                                                                s["ST"])], ["input", "S1", "ST"])
    if args.report:
        print(f"report: {result['report']}", file=sys.stderr)
    return 0
