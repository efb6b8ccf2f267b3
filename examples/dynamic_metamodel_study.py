"""A dynamic (adaptive) metamodel study (paper Section V): NSGA-II on kriging surrogates, refined
by batches of infill points evaluated on the true MDA until the budget is spent; the returned
front holds true evaluations only, each with the prediction made before it was evaluated.

Writes ``dynamic_metamodel_study.png`` (Pareto front, predicted and verified),
``dynamic_metamodel_history.png`` (verified hypervolume per iteration) and
``dynamic_metamodel_study.json`` (the study result) into ``--out``.

    python examples/dynamic_metamodel_study.py [--mission examples/horus2b.toml] [--out out/] [--quick]
"""

import argparse
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import numpy as np  # noqa: E402

from surromiss.demo import example_mission  # noqa: E402
from surromiss.evaluate import ProcessRunner  # noqa: E402
from surromiss.mission import load_mission  # noqa: E402
from surromiss.optimize import make_spec  # noqa: E402
from surromiss.optimize.problems import archive_arrays  # noqa: E402
from surromiss.pipeline import study_step  # noqa: E402
from surromiss.report.files import atomic_savefig  # noqa: E402
from surromiss.report.plots import history_figure, pareto_figure  # noqa: E402


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--mission", default=None, help="mission file (default: the HORUS-2B example)")
    p.add_argument("--out", default="out", help="output folder (default out/)")
    p.add_argument("--quick", action="store_true", help="reduced sizes (the test suite's)")
    p.add_argument("--budget", type=int, default=None, help="true MDA evaluations (default: the mission's)")
    p.add_argument("--workers", type=int, default=2)
    args = p.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    spec = load_mission(args.mission or example_mission())
    cfg = spec.nominal()
    budget = args.budget or (10 if args.quick else int(cfg["configuration.optimization.budget"]))
    objectives = list(cfg["configuration.optimization.objectives"])
    constraints = list(cfg["configuration.optimization.constraints"])
    runner = ProcessRunner(n_workers=args.workers)
    try:
        result = study_step(None, spec, objectives=objectives, constraints=constraints, runner=runner,
                            name="dynamic example", budget=budget, n_init=min(6 if args.quick else 12, budget),
                            batch_size=2 if args.quick else 8, pop_size=20 if args.quick else 60,
                            n_gen=10 if args.quick else 60,
                            seed=int(cfg["configuration.optimization.seed"])).result
    finally:
        runner.close()
    names = list(result.objective_names)
    a = result.archive
    F = np.column_stack([a.values.get(n, np.full(len(a), np.nan)) for n in names])
    _, _, feasible, _ = archive_arrays(make_spec(objectives, constraints), a)
    fig = pareto_figure({"F": F, "feasible": feasible}, result.F, names, senses=[o.split()[0] for o in objectives],
                        predicted=result.predicted["F"])
    png = atomic_savefig(fig, out / "dynamic_metamodel_study.png")
    atomic_savefig(history_figure(result.history), out / "dynamic_metamodel_history.png")
    result.to_json(out / "dynamic_metamodel_study.json")
    print(f"{len(result.X)} verified front points from {result.n_evaluations} true MDA evaluations; "
          f"{int(np.sum(result.trusted))} inside the cross-validated band", file=sys.stderr)
    print(png)


if __name__ == "__main__":
    main()
