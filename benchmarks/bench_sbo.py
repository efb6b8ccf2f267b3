"""Surrogate-based optimisation vs plain NSGA-II at the same budget of true evaluations.

Problems: ZDT1 and ZDT2 (10 variables), DTLZ2 (3 objectives, 6 variables) and the constrained
C2DTLZ2 (2 objectives, 6 variables). Figure: hypervolume of the verified front (every point a
true evaluation, non-dominated among all of them), divided by the hypervolume of the true front,
reference point 1.1 on every objective, after 100 and 200 true evaluations. Same seeds, same run.
The study is given that reference point (``ref_point``), as BoTorch's qLogNEHVI, which needs one,
was; ``--no-ref`` adds a run without it (the study then sets its own box, see DynamicStudy).

Run:  .venv/bin/python benchmarks/bench_sbo.py [--seeds 0 1 2] [--problems zdt1 zdt2 dtlz2 c2dtlz2]
Writes benchmarks/results/sbo.json.

``--baseline REV`` also runs the study of the library at git revision REV (exported to a temporary
folder, run in a subprocess with that folder first on ``sys.path``), problem by problem in the same
run, and reports the hypervolume differences and the CPU-time ratios (this tree / REV):
  .venv/bin/python benchmarks/bench_sbo.py --sbo-only --budget 100 --baseline e8d76a7 \
      --out benchmarks/results/sbo_vs_e8d76a7.json
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
import time

import numpy as np
from pymoo.algorithms.moo.nsga2 import NSGA2
from pymoo.optimize import minimize
from pymoo.problems import get_problem

from surromiss.optimize import DynamicStudy, hypervolume

HERE = os.path.dirname(os.path.abspath(__file__))
TARGETS = {"zdt1": 0.98, "zdt2": 0.95, "dtlz2": 0.88}
BOTORCH_100 = {"zdt1": 0.987, "zdt2": 0.812, "dtlz2": 0.861}  # qLogNEHVI, measured on this machine (issue 9)


def make_problem(name):
    if name in ("zdt1", "zdt2"):
        p = get_problem(name, n_var=10)
        return p, 1.21 - (1 / 3 if name == "zdt1" else 2 / 3)
    if name == "dtlz2":
        return get_problem("dtlz2", n_var=6, n_obj=3), 1.1 ** 3 - np.pi / 6
    if name == "c2dtlz2":
        p = get_problem("c2dtlz2", n_var=6, n_obj=2)
        X = np.full((20001, 6), 0.5)
        X[:, 0] = np.linspace(0, 1, 20001)
        F, G = p.evaluate(X, return_values_of=["F", "G"])
        F = F[np.all(G <= 0, axis=1)]
        return p, hypervolume(F, np.full(2, 1.1))
    raise SystemExit(f"unknown problem {name}")


def as_function(p):
    def f(X):
        out = p.evaluate(X, return_values_of=["F", "G"] if p.n_ieq_constr else ["F"])
        F = out[0] if p.n_ieq_constr else out
        d = {f"f{j + 1}": F[:, j] for j in range(p.n_obj)}
        if p.n_ieq_constr:
            G = out[1]
            d.update({f"g{j + 1}": G[:, j] for j in range(p.n_ieq_constr)})
        return d
    return f


def names(p):
    return [f"minimize f{j + 1}" for j in range(p.n_obj)], [f"g{j + 1} <= 0" for j in range(p.n_ieq_constr)]


def front_hv(values, p, n, hv_true):
    F = np.column_stack([values[f"f{j + 1}"][:n] for j in range(p.n_obj)])
    ok = np.all(np.isfinite(F), axis=1)
    for j in range(p.n_ieq_constr):
        ok &= values[f"g{j + 1}"][:n] <= 0
    return hypervolume(F[ok], np.full(p.n_obj, 1.1)) / hv_true


def run_sbo(p, hv_true, seed, budget, use_ref=True, **study_kw):
    objectives, constraints = names(p)
    t, cpu = time.perf_counter(), time.process_time()
    if use_ref:
        study_kw.setdefault("ref_point", [1.1] * p.n_obj)
    study = DynamicStudy(as_function(p), (p.xl, p.xu), objectives, constraints, budget=budget,
                         vectorized=True, seed=seed, **study_kw)
    res = study.run()
    total = time.perf_counter() - t
    cpu = time.process_time() - cpu
    t100 = next((h["elapsed_s"] for h in res.history if h["n_true_evals"] >= 100), total)
    vals = study.archive_.values
    return {"hv_100": front_hv(vals, p, 100, hv_true), "hv_200": front_hv(vals, p, budget, hv_true),
            "time_100_s": t100, "time_200_s": total, "cpu_s": cpu, "n_evaluations": res.n_evaluations,
            "front_size": len(res.X), "trusted_fraction": float(np.mean(res.trusted)) if len(res.X) else 0.0}


def run_nsga2(p, hv_true, seed, budget, pop_size=20, **_):
    from surromiss.optimize import Archive, DesignSpace, ExpensiveFunction, ExpensiveProblem, make_spec

    objectives, constraints = names(p)
    space = DesignSpace.from_bounds(p.xl, p.xu)
    spec = make_spec(objectives, constraints)
    archive = Archive(p.n_var)
    problem = ExpensiveProblem(ExpensiveFunction(as_function(p), space, vectorized=True), spec, archive=archive)
    t = time.perf_counter()
    minimize(problem, NSGA2(pop_size=pop_size), ("n_evals", budget), seed=seed, verbose=False)
    vals = archive.values
    return {"hv_100": front_hv(vals, p, 100, hv_true), "hv_200": front_hv(vals, p, budget, hv_true),
            "time_200_s": time.perf_counter() - t, "n_evaluations": len(archive)}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    ap.add_argument("--problems", nargs="+", default=["zdt1", "zdt2", "dtlz2", "c2dtlz2"])
    ap.add_argument("--budget", type=int, default=200)
    ap.add_argument("--out", default=os.path.join(HERE, "results", "sbo.json"))
    ap.add_argument("--set", nargs="*", default=[], metavar="KEY=VALUE",
                    help="DynamicStudy settings to try, e.g. --set n_exploit=10 kappa=1.0")
    ap.add_argument("--sbo-only", action="store_true", help="skip the NSGA-II baseline")
    ap.add_argument("--no-ref", action="store_true", help="also run the study without the reference point")
    ap.add_argument("--baseline", metavar="REV",
                    help="also run the study of git revision REV, problem by problem in the same run")
    args = ap.parse_args(argv)
    if args.baseline:
        return compare_with(args.baseline, args)
    study_kw = {k: json.loads(v) for k, v in (item.split("=", 1) for item in args.set)}
    rows, summary = [], {}
    for name in args.problems:
        p, hv_true = make_problem(name)
        for seed in args.seeds:
            methods = [("sbo", run_sbo)] + ([] if args.sbo_only else [("nsga2", run_nsga2)])
            if args.no_ref:
                methods.append(("sbo_noref", lambda *a, **k: run_sbo(*a, use_ref=False, **k)))
            for method, fn in methods:
                r = fn(p, hv_true, seed, args.budget, **dict(study_kw))
                r.update(problem=name, seed=seed, method=method)
                rows.append(r)
                print(f"{name:8s} seed {seed} {method:9s} HV@100 {r['hv_100']:.4f}  HV@{args.budget} "
                      f"{r['hv_200']:.4f}  time {r['time_200_s']:.1f} s", flush=True)
        for method in ("sbo", "nsga2") + (("sbo_noref",) if args.no_ref else ()):
            sel = [r for r in rows if r["problem"] == name and r["method"] == method]
            if not sel:
                sel = [{"hv_100": np.nan, "hv_200": np.nan, "time_200_s": np.nan}]
            summary.setdefault(name, {})[method] = {
                k: {"mean": float(np.mean([r[k] for r in sel])), "min": float(np.min([r[k] for r in sel])),
                    "max": float(np.max([r[k] for r in sel]))}
                for k in ("hv_100", "hv_200", "time_200_s")}
        s = summary[name]
        base = s["nsga2"]["hv_100"]["mean"]
        s["ratio_sbo_over_nsga2_hv_100"] = s["sbo"]["hv_100"]["mean"] / base if base > 1e-3 else None
        s["target_hv_100"] = TARGETS.get(name)
        s["botorch_qlognehvi_hv_100"] = BOTORCH_100.get(name)
    print("\nproblem   method  HV@100 mean [min, max]     HV@200 mean     time/run (s)")
    for name, s in summary.items():
        for method in [k for k in ("sbo", "nsga2", "sbo_noref") if k in s]:
            m = s[method]
            print(f"{name:8s}  {method:6s}  {m['hv_100']['mean']:.4f} [{m['hv_100']['min']:.4f}, "
                  f"{m['hv_100']['max']:.4f}]  {m['hv_200']['mean']:.4f}          {m['time_200_s']['mean']:.1f}")
        ratio = s["ratio_sbo_over_nsga2_hv_100"]
        ratio = "n/a (NSGA-II front outside the reference box)" if ratio is None else f"{ratio:.2f}"
        print(f"{name:8s}  ratio SBO/NSGA-II at 100: {ratio}  "
              f"(target {s['target_hv_100']}, BoTorch qLogNEHVI {s['botorch_qlognehvi_hv_100']})")
    os.makedirs(os.path.dirname(args.out), exist_ok=True)
    with open(args.out, "w") as fh:
        json.dump({"machine": {"python": platform.python_version(), "cpus": os.cpu_count()},
                   "budget": args.budget, "seeds": args.seeds, "study_settings": study_kw, "reference_point": 1.1,
                   "summary": summary, "runs": rows}, fh, indent=1)
    print(f"wrote {args.out}")
    return 0


def _export(rev, folder):
    """The tracked files of git revision ``rev`` written into ``folder``."""
    root = subprocess.run(["git", "rev-parse", "--show-toplevel"], cwd=HERE, capture_output=True, text=True,
                          check=True).stdout.strip()
    sha = subprocess.run(["git", "rev-parse", rev], cwd=root, capture_output=True, text=True,
                         check=True).stdout.strip()
    archive = subprocess.run(["git", "archive", sha], cwd=root, capture_output=True, check=True).stdout
    subprocess.run(["tar", "-x", "-C", folder], input=archive, check=True)
    return sha


def compare_with(rev, args):
    """Study of this tree and of ``rev`` on the same problems and seeds, problem by problem."""
    seeds = [str(s) for s in args.seeds]
    settings = [f"--set"] + list(args.set) if args.set else []
    rows, summary = [], {}
    with tempfile.TemporaryDirectory() as tmp:
        old_tree = os.path.join(tmp, "tree")
        os.makedirs(old_tree)
        sha = _export(rev, old_tree)
        env = dict(os.environ, PYTHONPATH=old_tree)
        for name in args.problems:
            for label, run_env in (("baseline", env), ("current", None)):
                out = os.path.join(tmp, f"{name}_{label}.json")
                cmd = [sys.executable, os.path.abspath(__file__), "--sbo-only", "--budget", str(args.budget),
                       "--problems", name, "--seeds", *seeds, "--out", out, *settings]
                subprocess.run(cmd, env=run_env, check=True)
                with open(out) as fh:
                    runs = json.load(fh)["runs"]
                for r in runs:
                    r["tree"] = label
                rows += runs
            s = {}
            for label in ("baseline", "current"):
                sel = [r for r in rows if r["problem"] == name and r["tree"] == label]
                s[label] = {k: float(np.mean([r[k] for r in sel])) for k in ("hv_100", "cpu_s", "time_200_s")}
                s[label]["hv_100_min"] = float(np.min([r["hv_100"] for r in sel]))
            s["cpu_ratio_current_over_baseline"] = s["current"]["cpu_s"] / s["baseline"]["cpu_s"]
            s["hv_100_difference"] = s["current"]["hv_100"] - s["baseline"]["hv_100"]
            summary[name] = s
            print(f"{name:8s} HV@100 baseline {s['baseline']['hv_100']:.4f}  current {s['current']['hv_100']:.4f}  "
                  f"CPU/run {s['baseline']['cpu_s']:.1f} s -> {s['current']['cpu_s']:.1f} s  "
                  f"(ratio {s['cpu_ratio_current_over_baseline']:.2f})", flush=True)
    os.makedirs(os.path.dirname(args.out), exist_ok=True)
    with open(args.out, "w") as fh:
        json.dump({"machine": {"python": platform.python_version(), "cpus": os.cpu_count()},
                   "baseline": {"rev": rev, "sha": sha}, "budget": args.budget, "seeds": args.seeds,
                   "study_settings": args.set, "reference_point": 1.1, "summary": summary, "runs": rows},
                  fh, indent=1)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
