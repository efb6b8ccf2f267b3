"""The robust solve: optional constraint-relaxed first pass, warm start, mesh refinement.

:func:`solve` is the one entry point. The paper's strategy (Section IV.F) is built in: with
``relaxed_start=True`` the problem is first solved without the path constraints marked
``relax=True`` from the rough guess, and that solution warm-starts the full problem. With
``mesh_refinement=True`` the collocation error of every interval is estimated from the
residual of the dynamics at its quarter points and the intervals above ``mesh_tolerance``
are split, the previous solution warm-starting the next.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import numpy as np

from surromiss.disciplines.trajectory import TrajectorySettings
from surromiss.errors import ConfigError
from surromiss.trajopt.backends import BACKENDS
from surromiss.trajopt.problem import Problem
from surromiss.trajopt.result import PhaseSolution, TrajectoryResult
from surromiss.trajopt.transcription import decode, encode, transcribe

log = logging.getLogger(__name__)

_TO = TrajectorySettings()


@dataclass(frozen=True)
class SolverOptions:
    """Settings of :func:`solve` (validated on construction).

    The options that the TO discipline exposes (``configuration.trajectory.*``) take their
    defaults from :class:`~surromiss.disciplines.trajectory.TrajectorySettings`.

    Parameters
    ----------
    solver : {"ipopt", "slsqp"}
    max_iterations : int
    tolerance : float
        NLP optimality / constraint tolerance.
    feasibility_tolerance : float
        Largest scaled constraint violation for the result to count as feasible.
    relaxed_start : bool
        Solve a constraint-relaxed problem first and warm-start from it.
    mesh_refinement : bool
    mesh_tolerance : float
        Target scaled collocation error per interval.
    max_mesh_iterations : int
    max_intervals : int
        Cap on the intervals of a phase during refinement.
    hessian : {"exact", "limited-memory"}
        IPOPT's Hessian (exact by automatic differentiation, or L-BFGS).
    """

    solver: str = _TO.solver
    max_iterations: int = _TO.max_iterations
    tolerance: float = _TO.tolerance
    feasibility_tolerance: float = 1e-6
    relaxed_start: bool = _TO.relaxed_start
    mesh_refinement: bool = _TO.mesh_refinement
    mesh_tolerance: float = _TO.mesh_tolerance
    max_mesh_iterations: int = 3
    max_intervals: int = 400
    hessian: str = "exact"

    def __post_init__(self):
        if self.solver not in BACKENDS:
            raise ConfigError(f"The 'solver' parameter must be one of {sorted(BACKENDS)}, got {self.solver!r}.")
        for name in ("max_iterations", "max_mesh_iterations", "max_intervals"):
            v = getattr(self, name)
            if not (isinstance(v, int) and not isinstance(v, bool) and v >= (0 if name == "max_mesh_iterations" else 1)):
                raise ConfigError(f"The {name!r} parameter of SolverOptions must be an int >= 1, got {v!r}.")
        for name in ("tolerance", "feasibility_tolerance", "mesh_tolerance"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and v > 0):
                raise ConfigError(f"The {name!r} parameter of SolverOptions must be a number > 0, got {v!r}.")
        if self.hessian not in ("exact", "limited-memory"):
            raise ConfigError(f"The 'hessian' parameter must be 'exact' or 'limited-memory', got {self.hessian!r}.")


def _run(nlp, x0, options):
    if options.solver == "ipopt":
        return BACKENDS["ipopt"](nlp, x0, max_iterations=options.max_iterations, tolerance=options.tolerance,
                                 hessian=options.hessian)
    return BACKENDS["slsqp"](nlp, x0, max_iterations=options.max_iterations, tolerance=options.tolerance)


def _phase_solutions(problem, nlp, z):
    decoded = decode(problem, nlp, z)
    out = {}
    for ph in problem.phases:
        d = decoded[ph.name]
        out[ph.name] = PhaseSolution(
            ph.name, d["time"],
            {s.name: d["states"][i] for i, s in enumerate(ph.states)},
            {c.name: d["controls"][i] for i, c in enumerate(ph.controls)},
            {q.name: float(d["parameters"][i]) for i, q in enumerate(ph.parameters)},
            {c.name: d["path"][i] for i, c in enumerate(ph.path_constraints)},
            {s.name: d["rates"][i] for i, s in enumerate(ph.states)}, d["mesh"])
    return out


def interval_errors(problem: Problem, nlp, phase_solution: PhaseSolution) -> np.ndarray:
    """Scaled collocation error of every interval of a phase (residual of the dynamics at quarter points)."""
    ph = problem.phase(phase_solution.name)
    lay = next(lay for lay in nlp.layouts if lay.name == ph.name)
    f = nlp.point_functions[ph.name]["dynamics"]
    t = phase_solution.time
    nodes = t[0::2]
    h = np.diff(nodes)
    errs = np.zeros(len(h))
    X = np.array([phase_solution.states[s.name] for s in ph.states])
    F = np.array([phase_solution.rates[s.name] for s in ph.states])
    U = np.array([phase_solution.controls[c.name] for c in ph.controls]).reshape(len(ph.controls), -1)
    P = np.array([phase_solution.parameters[q.name] for q in ph.parameters]).reshape(-1, 1)
    for s in (0.25, 0.75):
        xk, xk1, fk, fk1 = X[:, 0:-1:2], X[:, 2::2], F[:, 0:-1:2], F[:, 2::2]
        h00, h10, h01, h11 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s, -2 * s**3 + 3 * s**2, s**3 - s**2
        d00, d10, d01, d11 = (6 * s**2 - 6 * s), 3 * s**2 - 4 * s + 1, (-6 * s**2 + 6 * s), 3 * s**2 - 2 * s
        x = h00 * xk + h10 * h * fk + h01 * xk1 + h11 * h * fk1
        xdot = (d00 * xk + d01 * xk1) / h + d10 * fk + d11 * fk1
        l0, l1, l2 = 2 * (s - 0.5) * (s - 1), -4 * s * (s - 1), 2 * s * (s - 0.5)
        u = l0 * U[:, 0:-1:2] + l1 * U[:, 1::2] + l2 * U[:, 2::2]
        tt = (nodes[:-1] + s * h).reshape(1, -1)
        fx = np.asarray(f.map(len(h))(x, u, np.repeat(P, len(h), axis=1), tt))
        e = np.abs(xdot - fx) * h / lay.x_scale[:, None]
        errs = np.maximum(errs, np.max(e, axis=0))
    return errs


def _refined_mesh(mesh, errors, tol, max_intervals):
    mesh = np.asarray(mesh)
    bad = np.flatnonzero(errors > tol)
    room = max_intervals - (len(mesh) - 1)
    if room <= 0 or bad.size == 0:
        return None
    bad = bad[np.argsort(-errors[bad])][:room]
    new = np.sort(np.concatenate([mesh, 0.5 * (mesh[bad] + mesh[bad + 1])]))
    return new


def solve(problem: Problem, options: SolverOptions | None = None, guess: dict | None = None,
          **kwargs) -> TrajectoryResult:
    """Transcribe and solve ``problem``; never raises for a failed or infeasible solve.

    Parameters
    ----------
    problem : Problem
    options : SolverOptions, optional
        Or give its fields as keywords (``solve(problem, solver="slsqp", relaxed_start=True)``).
    guess : dict, optional
        ``{phase name: guess mapping or PhaseSolution}``, overriding the phases' own guesses
        (warm start from a previous result: ``guess=result.phases``).

    Returns
    -------
    TrajectoryResult
    """
    if options is None:
        options = SolverOptions(**kwargs)
    elif kwargs:
        from dataclasses import replace

        options = replace(options, **kwargs)
    if not isinstance(problem, Problem):
        raise ConfigError(f"solve() needs a Problem, got {type(problem).__name__}.")
    stages = []
    warm = None
    if guess:
        warm = {k: (v.as_guess() if isinstance(v, PhaseSolution) else v) for k, v in guess.items()}

    def record(name, prob, nlp, out):
        viol, where = nlp.violation(out.z)
        stages.append({"stage": name, "status": out.status, "converged": out.converged, "iterations": out.iterations,
                       "solve_time": out.solve_time, "objective": out.objective * prob.objective_scale,
                       "max_violation": viol, "worst_constraint": where,
                       "n_intervals": {p.name: p.n_intervals for p in prob.phases}})
        log.info("trajopt %s: %s, %d iterations, %.2f s, violation %.2e (%s)", name, out.status, out.iterations,
                 out.solve_time, viol, where)
        return viol, where

    has_relaxable = any(c.relax for p in problem.phases for c in p.path_constraints)
    if options.relaxed_start and has_relaxable:
        nlp_r = transcribe(problem, relaxed=True)
        x0 = encode(problem, nlp_r, warm) if warm else nlp_r.x0
        out_r = _run(nlp_r, x0, options)
        record("relaxed", problem, nlp_r, out_r)
        if np.all(np.isfinite(out_r.z)):
            warm = {k: v.as_guess() for k, v in _phase_solutions(problem, nlp_r, out_r.z).items()}
    nlp = transcribe(problem)
    x0 = encode(problem, nlp, warm) if warm else nlp.x0
    out = _run(nlp, x0, options)
    viol, where = record("full", problem, nlp, out)
    current = problem
    if options.mesh_refinement:
        for it in range(options.max_mesh_iterations):
            sols = _phase_solutions(current, nlp, out.z)
            changes = {}
            for ph in current.phases:
                errs = interval_errors(current, nlp, sols[ph.name])
                new = _refined_mesh(ph.mesh_fractions, errs, options.mesh_tolerance, options.max_intervals)
                log.info("mesh %d, phase %s: max interval error %.2e over %d intervals", it, ph.name,
                         float(errs.max()), len(errs))
                if new is not None:
                    changes[ph.name] = new
            if not changes:
                break
            for name, mesh in changes.items():
                current = current.replace_phase(name, mesh=tuple(mesh))
            nlp_new = transcribe(current)
            out_new = _run(nlp_new, encode(current, nlp_new, {k: v.as_guess() for k, v in sols.items()}), options)
            nlp, out = nlp_new, out_new
            viol, where = record(f"mesh {it + 1}", current, nlp, out)
    feasible = bool(math.isfinite(viol) and viol <= options.feasibility_tolerance)
    phases = _phase_solutions(current, nlp, out.z)
    objective = out.objective * current.objective_scale if math.isfinite(out.objective) else math.nan
    status = out.status if feasible or not out.converged else f"{out.status} (infeasible: {where} violated by {viol:.2e})"
    return TrajectoryResult(problem=current.name, phases=phases, objective=objective, status=status,
                            converged=out.converged, feasible=feasible, max_violation=viol, worst_constraint=where,
                            iterations=sum(s["iterations"] for s in stages if s["iterations"] > 0),
                            solve_time=sum(s["solve_time"] for s in stages), solver=options.solver,
                            nlp_size=nlp.size(), stages=stages, feasibility_tolerance=options.feasibility_tolerance)
