"""A static metamodel study (paper Section V) through the pipeline: one DOE of the true MDA,
kriging fitted and cross-validated on it and stored, NSGA-II on that stored model, and the
predicted front verified on the true MDA (each design trusted if its error is inside the model's
cross-validated band).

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

from surromiss.demo import example_mission  # noqa: E402
from surromiss.evaluate import ProcessRunner  # noqa: E402
from surromiss.mission import load_mission  # noqa: E402
from surromiss.optimize import make_spec  # noqa: E402
from surromiss.pipeline import fit_step, run_doe_step, study_step  # noqa: E402
from surromiss.report.files import atomic_savefig  # noqa: E402
from surromiss.repository import Repository  # noqa: E402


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
    objectives = list(cfg["configuration.optimization.objectives"])
    constraints = list(cfg["configuration.optimization.constraints"])
    runner = ProcessRunner(n_workers=args.workers)
    try:
        with Repository(out / "repository") as repo:
            doe = run_doe_step(spec, repo, n=n_doe, plan=cfg["configuration.doe.plan"],
                               seed=int(cfg["configuration.doe.seed"]), runner=runner, progress=False)
            print(f"DOE: {doe.report.n_ok} of {n_doe} samples computed ({doe.report.wall_s:.1f} s)", file=sys.stderr)
            problem = make_spec(objectives, constraints)
            goals = list(dict.fromkeys([o.name for o in problem.objectives]
                                       + [c.name for c in problem.numeric_constraints]))
            folds = min(int(cfg["configuration.surrogates.cv"]), doe.report.n_ok)
            fit = fit_step(repo, doe.sample_set_id, "kriging", cv=folds, outputs=goals)
            step = study_step(repo, spec, objectives=objectives, constraints=constraints, static=True,
                              model=fit.best_id, runner=runner, n_verify=3 if args.quick else 8,
                              pop_size=24 if args.quick else 80, n_gen=15 if args.quick else 80, seed=1)
            X, Y = doe.report.sample_set.arrays(goals)
    finally:
        runner.close()
    result, m = step.result, len(objectives)
    ver, front = result.extra["verification"], result.extra["predicted_front"]
    true, pred = np.asarray(ver["F_true"], float), np.asarray(ver["F_pred"], float)
    Fp = np.asarray(front["F"], float)
    Fp = Fp[np.argsort(Fp[:, 0])]
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.8))
    ax = axes[0]
    second = (lambda a: a[:, 1]) if m > 1 else (lambda a: np.zeros(len(a)))
    ax.scatter(Y[:, 0], second(Y), s=12, color="0.6", label="DOE (true MDA)")
    ax.plot(Fp[:, 0], second(Fp), "-", color="tab:blue", label="front predicted on the stored model")
    ax.scatter(pred[:, 0], second(pred), marker="s", facecolors="none", edgecolors="tab:blue",
               label="verified designs, predicted")
    ax.scatter(true[:, 0], second(true), marker="o", color="tab:red", label="verified designs, true MDA")
    ax.set_xlabel(objectives[0])
    if m > 1:
        ax.set_ylabel(objectives[1])
    ax.legend(fontsize=8)
    ax.set_title("static study: predicted front and its verification")
    ax = axes[1]
    for j in range(m):  # each objective scaled by the range of its DOE values
        lo, span = np.nanmin(Y[:, j]), np.nanmax(Y[:, j]) - np.nanmin(Y[:, j]) or 1.0
        ax.scatter((true[:, j] - lo) / span, (pred[:, j] - lo) / span, label=goals[j])
    lim = ax.get_xlim() + ax.get_ylim()
    ax.plot([min(lim), max(lim)], [min(lim), max(lim)], "k-", lw=0.8)
    ax.set_xlabel("true MDA (0-1: range of the DOE)")
    ax.set_ylabel("surrogate prediction (same scale)")
    ax.legend(fontsize=8)
    ax.set_title("verification parity")
    fig.tight_layout()
    png = atomic_savefig(fig, out / "static_metamodel_study.png")
    summary = {"mission": spec.name, "n_doe": int(n_doe), "n_usable": int(np.isfinite(Y).all(axis=1).sum()),
               "outputs": goals, "model": fit.best_id, "study": step.study_id,
               "cv_nrmse": dict(zip(goals, fit.cv.scores["kriging"]["nrmse"].tolist())),
               "verified": {"X": np.asarray(ver["X"]).tolist(), "predicted": pred.tolist(), "true": true.tolist(),
                            "trusted": np.asarray(ver["trusted"]).tolist()},
               "front_size": int(len(Fp)), "elapsed_s": time.perf_counter() - t0}
    (out / "static_metamodel_study.json").write_text(json.dumps(summary, indent=1, default=float))
    print(png)


if __name__ == "__main__":
    main()
