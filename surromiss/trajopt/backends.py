"""NLP back ends: IPOPT through CasADi (sparse interior point, default) and SciPy's SLSQP.

Both take an :class:`~surromiss.trajopt.transcription.NLP` and a start point and return an
:class:`NLPOutcome`; neither raises for a failed or infeasible solve (the outcome says so).
IPOPT's own output goes to the ``surromiss.trajopt.ipopt`` logger (at DEBUG) instead of the
terminal.
"""

from __future__ import annotations

import logging
import math
import os
import tempfile
import time
from dataclasses import dataclass, field

import casadi as ca
import numpy as np
from threadpoolctl import threadpool_limits

log = logging.getLogger(__name__)
ipopt_log = logging.getLogger("surromiss.trajopt.ipopt")


@dataclass
class NLPOutcome:
    """What an NLP solver returned."""

    z: np.ndarray
    status: str
    converged: bool
    iterations: int
    solve_time: float
    objective: float
    solver: str
    extra: dict = field(default_factory=dict)


def solve_ipopt(nlp, x0, *, max_iterations, tolerance, linear_solver="mumps", hessian="exact",
                acceptable_tolerance=None, extra_options=None) -> NLPOutcome:
    """Solve with IPOPT (exact sparse Jacobian and Hessian of the Lagrangian from CasADi)."""
    capture = ipopt_log.isEnabledFor(logging.DEBUG)
    opts = {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes",
            "ipopt.max_iter": int(max_iterations), "ipopt.tol": float(tolerance),
            "ipopt.constr_viol_tol": float(tolerance), "ipopt.linear_solver": linear_solver,
            "ipopt.mu_strategy": "adaptive"}
    if hessian != "exact":
        opts["ipopt.hessian_approximation"] = "limited-memory"
    if acceptable_tolerance is not None:
        opts["ipopt.acceptable_tol"] = float(acceptable_tolerance)
    path = None
    if capture:
        fd, path = tempfile.mkstemp(suffix=".ipopt.txt")
        os.close(fd)
        opts["ipopt.output_file"] = path
        opts["ipopt.file_print_level"] = 5
    opts.update(extra_options or {})
    t0 = time.perf_counter()
    try:
        with threadpool_limits(1):
            solver = ca.nlpsol("trajopt", "ipopt", {"x": nlp.z, "f": nlp.f, "g": nlp.g}, opts)
            sol = solver(x0=x0, lbx=nlp.lbx, ubx=nlp.ubx, lbg=nlp.lbg, ubg=nlp.ubg)
        stats = solver.stats()
        z = np.asarray(sol["x"]).ravel()
        status = str(stats.get("return_status", "unknown"))
        converged = bool(stats.get("success", False)) and status in ("Solve_Succeeded", "Solved_To_Acceptable_Level")
        iters = int(stats.get("iter_count", -1))
        obj = float(sol["f"])
    except Exception as exc:  # a failed solve is an outcome, not a crash
        log.warning("IPOPT failed: %s", exc)
        z, status, converged, iters, obj = np.asarray(x0, dtype=float), f"error: {exc}", False, -1, math.nan
    elapsed = time.perf_counter() - t0
    if path:
        try:
            with open(path) as fh:
                for line in fh:
                    ipopt_log.debug(line.rstrip())
        finally:
            os.unlink(path)
    return NLPOutcome(z, status, converged, iters, elapsed, obj, "ipopt")


def solve_slsqp(nlp, x0, *, max_iterations, tolerance, max_variables=3000) -> NLPOutcome:
    """Solve with SciPy's SLSQP (dense; for small problems) using CasADi's exact gradients."""
    from scipy.optimize import minimize

    n = nlp.n_variables
    if n > max_variables:
        return NLPOutcome(np.asarray(x0, dtype=float), f"too large for SLSQP ({n} > {max_variables} variables)",
                          False, 0, 0.0, math.nan, "slsqp")
    t0 = time.perf_counter()
    fg = ca.Function("fg", [nlp.z], [nlp.f, ca.gradient(nlp.f, nlp.z)])
    gj = ca.Function("gj", [nlp.z], [nlp.g, ca.jacobian(nlp.g, nlp.z)])
    lbg, ubg = nlp.lbg, nlp.ubg
    eq = np.flatnonzero(lbg == ubg)
    lo = np.flatnonzero((lbg != ubg) & np.isfinite(lbg))
    hi = np.flatnonzero((lbg != ubg) & np.isfinite(ubg))
    cache = {}

    def g_and_j(x):
        key = x.tobytes()
        if key not in cache:
            cache.clear()
            g, j = gj(x)
            cache[key] = (np.asarray(g).ravel(), np.asarray(ca.densify(j)))
        return cache[key]

    def fun(x):
        f, grad = fg(x)
        return float(f), np.asarray(grad).ravel()

    cons = []
    if eq.size:
        cons.append({"type": "eq", "fun": lambda x: g_and_j(x)[0][eq] - lbg[eq], "jac": lambda x: g_and_j(x)[1][eq]})
    if lo.size or hi.size:
        def ineq(x):
            g = g_and_j(x)[0]
            return np.concatenate([g[lo] - lbg[lo], ubg[hi] - g[hi]])

        def ineq_jac(x):
            j = g_and_j(x)[1]
            return np.vstack([j[lo], -j[hi]])
        cons.append({"type": "ineq", "fun": ineq, "jac": ineq_jac})
    bounds = [(None if not math.isfinite(a) else a, None if not math.isfinite(b) else b) for a, b in zip(nlp.lbx, nlp.ubx)]
    try:
        with threadpool_limits(1):
            res = minimize(fun, np.asarray(x0, dtype=float), jac=True, method="SLSQP", bounds=bounds, constraints=cons,
                           options={"maxiter": int(max_iterations), "ftol": float(tolerance)})
        z, status, converged, iters, obj = res.x, str(res.message), bool(res.success), int(res.nit), float(res.fun)
    except Exception as exc:
        log.warning("SLSQP failed: %s", exc)
        z, status, converged, iters, obj = np.asarray(x0, dtype=float), f"error: {exc}", False, -1, math.nan
    return NLPOutcome(np.asarray(z), status, converged, iters, time.perf_counter() - t0, obj, "slsqp")


BACKENDS = {"ipopt": solve_ipopt, "slsqp": solve_slsqp}
