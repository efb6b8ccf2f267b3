"""A static metamodel study (paper Section V): one DOE of the true MDA, surrogates fitted and
cross-validated on it, NSGA-II on the surrogates, and the predicted front verified on the true MDA.

Writes ``static_metamodel_study.png`` (objective space: DOE samples, predicted front, verified
points; parity of the verification) and ``static_metamodel_study.json`` into ``--out``.

    python examples/static_metamodel_study.py [--mission examples/horus2b.toml] [--out out/] [--quick]
"""

import argparse
import json
import sys
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from pymoo.algorithms.moo.nsga2 import NSGA2  # noqa: E402
from pymoo.core.problem import Problem  # noqa: E402
from pymoo.optimize import minimize  # noqa: E402

from surromiss.demo import example_mission  # noqa: E402
from surromiss.evaluate import ProcessRunner, run_doe  # noqa: E402
from surromiss.mda import MissionFunction  # noqa: E402
from surromiss.mission import load_mission  # noqa: E402
from surromiss.optimize import make_spec, nondominated_mask  # noqa: E402
from surromiss.repository import Repository  # noqa: E402
from surromiss.surrogates import Kriging, cross_validate_models  # noqa: E402


class SurrogateFront(Problem):
    """Objectives (minimised) and constraints (g <= 0) predicted by one multi-output surrogate."""

    def __init__(self, model, problem, lower, upper):
        self.model, self.problem = model, problem
        super().__init__(n_var=len(lower), n_obj=problem.n_obj, n_ieq_constr=len(problem.numeric_constraints),
                         xl=lower, xu=upper)

    def _evaluate(self, X, out, *args, **kwargs):
        Y = self.model.predict(X).reshape(len(X), -1)
        m = self.problem.n_obj
        out["F"] = np.column_stack([o.to_min(Y[:, j]) for j, o in enumerate(self.problem.objectives)])
        if self.n_ieq_constr:
            out["G"] = np.column_stack([c.to_g(Y[:, m + k]) for k, c in enumerate(self.problem.numeric_constraints)])


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--mission", default=None, help="mission file (default: the HORUS-2B example)")
    p.add_argument("--out", default="out", help="output folder (default out/)")
    p.add_argument("--quick", action="store_true", help="reduced sizes (the test suite's)")
    p.add_argument("--workers", type=int, default=2)
    args = p.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    spec = load_mission(args.mission or example_mission())
    cfg = spec.nominal()
    n_doe = 10 if args.quick else int(cfg["configuration.doe.n"])
    n_verify = 3 if args.quick else 8
    problem = make_spec(list(cfg["configuration.optimization.objectives"]),
                        list(cfg["configuration.optimization.constraints"]))
    outputs = [o.name for o in problem.objectives] + [c.name for c in problem.numeric_constraints]
    space = spec.design_space
    function = MissionFunction(spec)
    runner = ProcessRunner(n_workers=args.workers)
    try:
        with Repository(out / "repository") as repo:
            doe = run_doe(function, plan=cfg["configuration.doe.plan"], n=n_doe,
                          seed=int(cfg["configuration.doe.seed"]), runner=runner, store=repo,
                          progress=False)
            X, Y = doe.sample_set.arrays(outputs)
        ok = np.all(np.isfinite(Y), axis=1)
        X, Y = X[ok], Y[ok]
        print(f"DOE: {len(X)} usable samples of {n_doe} ({doe.wall_s:.1f} s)", file=sys.stderr)
        folds = min(int(cfg["configuration.surrogates.cv"]), len(X))
        cv = cross_validate_models({"kriging": Kriging()}, X, Y, cv=folds, input_names=list(space.names),
                                   output_names=outputs)
        model = Kriging().fit(X, Y)
        res = minimize(SurrogateFront(model, problem, space.xl, space.xu),
                       NSGA2(pop_size=24 if args.quick else 80), ("n_gen", 15 if args.quick else 80), seed=1,
                       verbose=False)
        Xp = np.atleast_2d(res.X)
        Fp = np.atleast_2d(res.F)
        order = np.argsort(Fp[:, 0])
        pick = order[np.unique(np.linspace(0, len(order) - 1, min(n_verify, len(order))).round().astype(int))]
        pred = model.predict(Xp[pick]).reshape(len(pick), -1)
        results = runner(function, [dict(zip(space.names, x)) for x in Xp[pick]])
    finally:
        runner.close()
    true = np.array([[r.value.get(o, np.nan) if r.ok else np.nan for o in outputs] for r in results])
    m = problem.n_obj
    sign = np.array([o.sign for o in problem.objectives])
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.8))
    ax = axes[0]
    ax.scatter(Y[:, 0], Y[:, 1] if m > 1 else np.zeros(len(Y)), s=12, color="0.6", label="DOE (true MDA)")
    front = Fp[order] * sign
    ax.plot(front[:, 0], front[:, 1] if m > 1 else np.zeros(len(front)), "-", color="tab:blue",
            label="front predicted on the surrogate")
    ax.scatter(pred[:, 0], pred[:, 1] if m > 1 else np.zeros(len(pred)), marker="s", facecolors="none",
               edgecolors="tab:blue", label="verified designs, predicted")
    ax.scatter(true[:, 0], true[:, 1] if m > 1 else np.zeros(len(true)), marker="o", color="tab:red",
               label="verified designs, true MDA")
    ax.set_xlabel(f"{problem.objectives[0]}")
    if m > 1:
        ax.set_ylabel(f"{problem.objectives[1]}")
    ax.legend(fontsize=8)
    ax.set_title("static study: predicted front and its verification")
    ax = axes[1]
    for j in range(m):  # each objective scaled by the range of its DOE values
        lo, span = np.nanmin(Y[:, j]), np.ptp(Y[:, j]) or 1.0
        ax.scatter((true[:, j] - lo) / span, (pred[:, j] - lo) / span, label=outputs[j])
    lim = ax.get_xlim() + ax.get_ylim()
    ax.plot([min(lim), max(lim)], [min(lim), max(lim)], "k-", lw=0.8)
    ax.set_xlabel("true MDA (0-1: range of the DOE)")
    ax.set_ylabel("surrogate prediction (same scale)")
    ax.legend(fontsize=8)
    ax.set_title("verification parity")
    fig.tight_layout()
    png = out / "static_metamodel_study.png"
    fig.savefig(png, dpi=110)
    plt.close(fig)
    summary = {"mission": spec.name, "n_doe": int(n_doe), "n_usable": int(len(X)), "outputs": outputs,
               "cv_nrmse": dict(zip(outputs, cv.scores["kriging"]["nrmse"].tolist())),
               "verified": {"X": Xp[pick].tolist(), "predicted": pred.tolist(), "true": true.tolist()},
               "front_size": int(nondominated_mask(Fp).sum()), "elapsed_s": time.perf_counter() - t0}
    (out / "static_metamodel_study.json").write_text(json.dumps(summary, indent=1, default=float))
    print(png)


if __name__ == "__main__":
    main()
