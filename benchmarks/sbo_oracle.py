"""Which models limit the dynamic study: the same study with true values in place of model means.

Why Kursawe and MW7-6 stay below issue 16's 0.95 (README, "Benchmark"). Each run is the
default :class:`~surromiss.optimize.DynamicStudy` of ``bench_sbo.py`` (budget 100, no reference
point); in a *mode*, the means of some of its models are replaced by the true function's values
at every prediction and search, while their standard deviations (hence every lower bound,
exploration test and pick rule) stay the fitted models':

- ``none``: the study as shipped;
- ``F``: the objectives' means are the true objectives (the constraint models on the design and
  the objectives then see the true objectives too);
- ``G``: the numeric constraints' means are the true constraints (warped as the study warps
  them, standard deviation 1e-9: the probability of feasibility is 0 or 1);
- ``FG``: both.

A mode that lifts the hypervolume ratio to the target shows the infill (candidates, picks,
budget split) is not what limits the study there: that model is.

Run:  .venv/bin/python benchmarks/sbo_oracle.py [--problems kursawe mw7_6 c2dtlz2] [--seeds 0 1 2]
Writes benchmarks/results/sbo_oracle.json (after every run).
"""

from __future__ import annotations

import argparse
import os
import sys

import numpy as np

import surromiss.optimize.base as study_base
from surromiss.optimize.models import warp_constraints
from surromiss.optimize.problems import SurrogateSet

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bench_sbo import TARGETS, _write, run_sbo  # noqa: E402
from sbo_problems import make_problem  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
MODES = ("none", "F", "G", "FG")


class TrueMeans:
    """A fitted model whose means are ``values(U)`` and whose standard deviations are ``model``'s.

    ``std`` replaces the model's standard deviation when given (a float).
    """

    def __init__(self, model, values, std=None):
        self.model, self.values, self.std = model, values, std

    @property
    def has_std(self):
        return self.model.has_std

    def __getattr__(self, key):  # everything else (cross-validation bands, fitted attributes): the model's
        if key in ("model", "values", "std"):
            raise AttributeError(key)
        return getattr(self.model, key)

    def predict(self, U, return_std=False, **kw):
        mu = self.values(np.asarray(U, dtype=float))
        if not return_std:
            return mu
        _, sd = self.model.predict(U, return_std=True, **kw)
        return mu, (np.full_like(mu, self.std) if self.std is not None else sd)


def oracle_surrogates(problem, mode):
    """A :class:`SurrogateSet` subclass whose fitted models get true means as ``mode`` says."""
    xl, xu = np.asarray(problem.xl, dtype=float), np.asarray(problem.xu, dtype=float)

    def true(U, which):
        out = problem.evaluate(xl + U * (xu - xl), return_values_of=["F", "G"] if problem.n_ieq_constr else ["F"])
        return (out[0] if problem.n_ieq_constr else out) if which == "F" else out[1]

    class OracleSurrogates(SurrogateSet):
        def fit(self, U, archive):
            for key in ("f_model", "g_model", "g_exploit_model"):  # refit the models themselves
                m = getattr(self, key)
                if isinstance(m, TrueMeans):
                    setattr(self, key, m.model)
            super().fit(U, archive)
            if "F" in mode:
                self.f_model = TrueMeans(self.f_model, lambda V: true(V, "F"))
            if "G" in mode and self.g_model is not None:
                scale = self.g_scale_ if self.constraint_warp else np.ones(problem.n_ieq_constr)
                g_true = lambda V: warp_constraints(true(V, "G"), scale)  # noqa: E731
                self.g_model = TrueMeans(self.g_model, g_true, std=1e-9)
                if self.g_exploit_model is not None:
                    self.g_exploit_model = TrueMeans(self.g_exploit_model, g_true, std=1e-9)
            return self

    return OracleSurrogates


def run(name, mode, seed, budget=100):
    """``bench_sbo.run_sbo`` of problem ``name`` with the models' means of ``mode``."""
    bench = make_problem(name)
    original = study_base.SurrogateSet
    study_base.SurrogateSet = oracle_surrogates(bench.problem, mode) if mode != "none" else original
    try:
        r = run_sbo(bench, seed, budget)
    finally:
        study_base.SurrogateSet = original
    return {"problem": name, "mode": mode, "seed": seed, "hv_100": r["hv_100"], "pieces_100": r["pieces_100"],
            "n_pieces": r["n_pieces"], "cpu_s": r["cpu_s"]}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--problems", nargs="+", default=["kursawe", "mw7_6", "c2dtlz2"])
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    ap.add_argument("--modes", nargs="+", default=list(MODES), choices=MODES)
    ap.add_argument("--out", default=os.path.join(HERE, "results", "sbo_oracle.json"))
    args = ap.parse_args(argv)
    rows, summary = [], {}
    for name in args.problems:
        constrained = make_problem(name).problem.n_ieq_constr > 0
        for mode in args.modes:
            if "G" in mode and not constrained:
                continue
            got = [run(name, mode, s) for s in args.seeds]
            rows += got
            hv = [r["hv_100"] for r in got]
            summary[f"{name} {mode}"] = {
                "hv_100_mean": float(np.mean(hv)), "hv_100_min": float(min(hv)), "hv_100_max": float(max(hv)),
                "every_seed_every_piece": all(r["pieces_100"] == r["n_pieces"] for r in got),
                "cpu_s_mean": float(np.mean([r["cpu_s"] for r in got])), "target": TARGETS.get(name)}
            s = summary[f"{name} {mode}"]
            print(f"{name:8s} {mode:4s} HV {s['hv_100_mean']:.4f} [{s['hv_100_min']:.4f}, {s['hv_100_max']:.4f}] "
                  f"every piece {s['every_seed_every_piece']} cpu {s['cpu_s_mean']:.1f} s", flush=True)
            _write(args.out, {"budget": 100, "seeds": args.seeds, "modes": {m: MODES_DOC[m] for m in MODES},
                              "summary": summary, "runs": rows})


MODES_DOC = {"none": "the study as shipped", "F": "true objectives as the objective models' means",
             "G": "true constraints (warped) as the constraint models' means, std 1e-9",
             "FG": "true objectives and constraints"}

if __name__ == "__main__":
    main()
