"""The UQ study of a mission: probability of success, quantiles, dispersed footprint, Sobol indices.

1. A DOE over the optimization *and* uncertain parameters (:attr:`MissionSpec.joint_space`) runs
   the true MDA through a runner into the repository (restart = cache), and
   :class:`MissionSurrogates` are fitted on it: kriging of the figures of merit and kriging
   classifiers of the conditions of success.
2. Monte Carlo at one design (scrambled Sobol, ``n`` samples of the uncertain parameters)
   through the surrogates: probability of success with its interval, quantiles.
3. The first ``true_mda`` of the same Monte Carlo points through the true MDA
   (:class:`DispersedFunction`, the same runner, a stored sample set): the surrogates' check
   (two-sample KS statistic per figure, error of the estimated probabilities) and the
   dispersed footprint (:mod:`surromiss.uq.footprint`).
4. Sobol indices (and Morris screening) of the figures of merit over the optimization and
   uncertain parameters, on the surrogates (SALib).

Success means: the corridor is open, the vehicle trimmable, every flag clear and, when the
mission gives a target, its uncertainty ellipse inside the footprint (``target_distance < 0``).
"""

from __future__ import annotations

import logging
import math
import time

import numpy as np

from surromiss.design_space import DesignSpace
from surromiss.errors import ConfigError
from surromiss.uq.distributions import COVERAGE, Distribution
from surromiss.uq.footprint import boundary_radii, centroid, dispersed_boundary
from surromiss.uq.probability import estimate_probability, ks_check
from surromiss.uq.propagate import from_unit, monte_carlo, summarise

log = logging.getLogger(__name__)

__all__ = ["COMPONENTS", "FIGURES", "DispersedFunction", "MissionSurrogates", "joint_distributions",
           "run_uq", "success_components"]

#: the figures of merit a UQ study fits and reports (those the MDA computes)
FIGURES = ("footprint_area", "max_crossrange", "downrange_span", "corridor_min_width", "corridor_mean_width",
           "target_distance")
#: the conditions of success, each a probability of the study
COMPONENTS = ("corridor_open", "trimmable", "flags_clear", "target_inside", "success")
_RADIUS = "footprint_radius."


def success_components(values, has_target) -> dict:
    """``{condition: (n,) bool}`` of true MDA records (arrays of ``corridor_open``, ``flag.untrimmable``,
    ``feasible``, ``target_distance``); a missing or NaN value does not satisfy its condition."""
    def col(name, default=np.nan):
        v = values.get(name)
        n = len(next(iter(values.values())))
        return np.full(n, default) if v is None else np.asarray(v, dtype=float)

    out = {"corridor_open": col("corridor_open") > 0.5,
           "trimmable": np.nan_to_num(col("flag.untrimmable"), nan=1.0) < 0.5,
           "flags_clear": col("feasible") > 0.5}
    out["target_inside"] = col("target_distance") < 0 if has_target else np.ones_like(out["trimmable"])
    out["success"] = out["corridor_open"] & out["trimmable"] & out["flags_clear"] & out["target_inside"]
    return out


def joint_distributions(spec) -> dict:
    """``{name: Distribution}`` of :attr:`MissionSpec.joint_space`: uniform over the bounds for the
    optimization parameters, the declared distribution for the uncertain ones (the inputs of the
    Sobol indices)."""
    out = {n: Distribution("uniform", lower=a, upper=b, key=n)
           for n, a, b in zip(spec.design_space.names, spec.design_space.lower, spec.design_space.upper)}
    out.update({p.path: p.distribution for p in spec.uncertain_parameters})
    return out


class DispersedFunction:
    """The true MDA at one design as a function of unit-cube values of the uncertain parameters.

    ``f({"u:<path>": u}) -> dict``: the uncertain parameters at ``Distribution.ppf_in_support(u)``
    (so a sampling plan over the unit cube is a Monte Carlo sample of the dispersions), the MDA's
    flat record (:class:`~surromiss.mda.MissionFunction`), the parameters' values, and the footprint
    boundary's radii about ``centre`` (``footprint_radius.<k>``, :func:`boundary_radii`).
    Picklable (workers build their own MDA).
    """

    def __init__(self, spec, design=None, *, centre=None, n_bearings=72, coverage=COVERAGE):
        from surromiss.mda import MissionFunction

        self.function = MissionFunction(spec, allow_missing=True)
        self.spec = spec
        space = spec.design_space
        self.design = dict(space.as_design(space.nominal() if design is None else design))
        self.uncertain = [(p.path, p.distribution) for p in spec.uncertain_parameters]
        if not self.uncertain:
            raise ConfigError("the mission has no uncertain parameter: give one a distribution, e.g. "
                              "flight_path_angle = { distribution = \"normal\", mean = \"-1.2 deg\", sigma = \"0.1 deg\" }",
                              path=spec.path)
        self.centre = None if centre is None else (float(centre[0]), float(centre[1]))
        self.n_bearings, self.coverage = int(n_bearings), float(coverage)

    @property
    def design_space(self) -> DesignSpace:
        names = tuple(f"u:{path}" for path, _ in self.uncertain)
        return DesignSpace(names, [0.0] * len(names), [1.0] * len(names))

    @property
    def cases(self):
        return None

    @property
    def source(self) -> dict:
        return {"mission": self.spec.name, "mission_hash": self.spec.hash(), "uq": "dispersed",
                "design": self.design, "centre": self.centre, "n_bearings": self.n_bearings,
                "coverage": self.coverage}

    def physical(self, U) -> np.ndarray:
        """Unit values ``(n, k)`` -> the uncertain parameters' values (SI)."""
        return from_unit(U, [d for _, d in self.uncertain], self.coverage)

    def __call__(self, design) -> dict:
        from surromiss.mda.function import function_outputs

        u = np.array([[float(design[f"u:{path}"]) for path, _ in self.uncertain]])
        x = dict(self.design, **dict(zip([p for p, _ in self.uncertain], map(float, self.physical(u)[0]))))
        mda = self.function.mda
        result = mda.run(mda.concrete(x))
        out = function_outputs(result.record, mda.names)
        out.update(x)
        fp = result.values.get("footprint")
        radii = np.full(self.n_bearings, np.nan)
        if fp is not None and self.centre is not None:
            radius = float(self.spec.nominal().get("mission.environment.planet_radius") or 6371e3)
            radii = boundary_radii(fp.polygon_lat, fp.polygon_lon, self.centre, radius, self.n_bearings)
        out.update({f"{_RADIUS}{k:03d}": float(r) for k, r in enumerate(radii)})
        return out


class MissionSurrogates:
    """Surrogates over the joint space: kriging of the figures, kriging classifiers of the conditions.

    ``predict(X)`` gives each figure, ``p_<condition>`` and the boolean conditions of
    :data:`COMPONENTS` (``target_inside``: the predicted ``target_distance < 0`` where the
    footprint is predicted to exist).
    """

    def __init__(self, space, figures=FIGURES, has_target=False, random_state=None):
        self.space, self.figures, self.has_target, self.random_state = space, tuple(figures), has_target, random_state

    def fit(self, frame):
        from surromiss.optimize.mapping import OutputModels
        from surromiss.optimize.models import FeasibilityModel
        from surromiss.surrogates._base import limit_threads

        ok = frame[frame["status"] == "ok"] if "status" in frame else frame
        if len(ok) < 4:
            raise ConfigError(f"the UQ study's DOE has {len(ok)} successful MDA runs; at least 4 are needed")
        X = ok[list(self.space.names)].to_numpy(dtype=float)
        values = {c: ok[c].to_numpy(dtype=float) for c in ok.columns if c in self.figures or c.startswith("flag.")
                  or c in ("feasible", "corridor_open")}
        figures = [f for f in self.figures if f in values and np.isfinite(values[f]).sum() >= 4
                   and (f != "target_distance" or self.has_target)]
        comp = success_components(values, self.has_target)
        with limit_threads(1):
            self.models_ = OutputModels(self.space, figures, random_state=self.random_state)
            self.models_.fit(X, values, comp["flags_clear"])
            U = self.space.to_unit(X)
            self.classifiers_ = {c: FeasibilityModel(random_state=self.random_state).fit(U, comp[c])
                                 for c in ("corridor_open", "trimmable")}
        self.figures_ = tuple(self.models_.names)
        self.n_train_ = int(len(ok))
        return self

    def predict(self, X) -> dict:
        from surromiss.surrogates._base import limit_threads

        X = np.atleast_2d(np.asarray(X, dtype=float))
        with limit_threads(1):
            out = dict(self.models_.predict(X))
            U = self.space.to_unit(X)
            for c, model in self.classifiers_.items():
                out[f"p_{c}"] = model.predict_proba(U)
        out["p_flags_clear"] = out.pop("p_feasible")
        for c in ("corridor_open", "trimmable", "flags_clear"):
            out[c] = out[f"p_{c}"] >= 0.5
        if self.has_target and "target_distance" in out:
            out["target_inside"] = out["flags_clear"] & (out["target_distance"] < 0)
        else:
            out["target_inside"] = np.ones(len(X), dtype=bool)
        out["success"] = out["corridor_open"] & out["trimmable"] & out["flags_clear"] & out["target_inside"]
        return out

    def at_design(self, design):
        """``predict`` of the uncertain parameters' values alone, the optimization parameters at ``design``."""
        design = np.asarray(design, dtype=float).reshape(-1)

        def predict(Xu):
            Xu = np.atleast_2d(Xu)
            return self.predict(np.hstack([np.tile(design, (len(Xu), 1)), Xu]))

        return predict


def _nominal_run(spec, design):
    from surromiss.mda import build_available_mda

    mda, _ = build_available_mda(spec)
    result = mda.run(mda.concrete(design))
    return result


def _target(spec):
    nom = spec.nominal()
    lat, lon = nom.get("mission.target.latitude"), nom.get("mission.target.longitude")
    if lat is None or lon is None:
        return None
    return {"latitude": float(lat), "longitude": float(lon),
            "semi_major": float(nom.get("mission.target.semi_major") or 0.0),
            "semi_minor": float(nom.get("mission.target.semi_minor") or 0.0),
            "orientation": float(nom.get("mission.target.orientation") or 0.0)}


def _tqdm(total, desc, enabled):
    from surromiss.evaluate.doe import _progress_bar

    bar = _progress_bar(total, 0, enabled)
    bar.set_description(desc)
    return bar


def _true_runs(spec, repo, x0, centre, n, seed, runner, progress, version, timings, figures):
    """The first ``n`` Monte Carlo points through the true MDA (a stored sample set): ``(frame, values)``."""
    from surromiss.evaluate import run_doe

    t = time.process_time()
    fun = DispersedFunction(spec, x0, centre=centre)
    sub = run_doe(fun, plan="sobol", n=int(n), seed=int(seed), runner=runner, store=repo,
                  parents=[version["id"]], progress=progress, name=f"{spec.name} uq true-MDA Monte Carlo")
    timings["true_mda_cpu_s_this_process"] = time.process_time() - t
    timings["true_mda_wall_s"] = sub.wall_s
    tf = sub.frame
    timings["true_mda_sample_elapsed_sum_s"] = float(tf["elapsed"].sum())
    timings["true_mda_runs_evaluated_now"] = int(sub.n_evaluated)
    timings["set_id"] = sub.set_id
    tf = tf[tf["status"] == "ok"].sort_values("point")
    tvals = {c: tf[c].to_numpy(dtype=float) for c in tf.columns if c in figures or c.startswith("flag.")
             or c in ("feasible", "corridor_open", "target_distance")}
    return tf, tvals


def _dispersed(tf, centre, radius):
    radii = tf[[c for c in tf.columns if str(c).startswith(_RADIUS)]].to_numpy(dtype=float)
    return dispersed_boundary(radii, centre, radius) if centre is not None and radii.size else None


def _setup(spec, design, repo):
    """``(x0, design dict, target, centre, radius, nominal result, nominal footprint, mission version)``."""
    if not spec.uncertain_parameters:
        raise ConfigError("the mission has no uncertain parameter: a UQ study needs one, e.g. "
                          "flight_path_angle = { distribution = \"normal\", mean = \"-1.2 deg\", sigma = \"0.1 deg\" }",
                          path=spec.path)
    space = spec.design_space
    x0 = space.nominal() if design is None else np.asarray(design, dtype=float).reshape(-1)
    x0_design = space.as_design(x0)
    nominal = _nominal_run(spec, x0_design)
    radius = float(spec.nominal().get("mission.environment.planet_radius") or 6371e3)
    fp = nominal.values.get("footprint")
    centre = centroid(fp.polygon_lat, fp.polygon_lon, radius) if fp is not None else None
    nominal_footprint = None if fp is None else {"lat_deg": np.degrees(fp.polygon_lat).tolist(),
                                                 "lon_deg": np.degrees(fp.polygon_lon).tolist()}
    return x0, x0_design, _target(spec), centre, radius, nominal, nominal_footprint, repo.save_mission(spec)


def _common(spec, version, x0_design, target, nominal, nominal_footprint, confidence, interval):
    return {"mission": spec.name, "mission_id": version["id"], "design": {k: float(v) for k, v in x0_design.items()},
            "uncertain": {p.path: p.distribution.describe(p.factor, p.unit) for p in spec.uncertain_parameters},
            "coverage": COVERAGE, "confidence": confidence, "interval": interval, "has_target": target is not None,
            "target": target,
            "nominal": {k: float(v) for k, v in nominal.record.items() if isinstance(v, (int, float, np.floating))},
            "nominal_footprint": nominal_footprint,
            "entry": [float(spec.nominal().get("mission.entry.latitude") or 0.0),
                      float(spec.nominal().get("mission.entry.longitude") or 0.0)]}


def run_uq_direct(spec, repo, *, n, seed, confidence, interval, design=None, runner=None, progress=None) -> dict:
    """The UQ study through the true MDA alone (small runs): ``n`` Monte Carlo samples on the runner.

    The same result as :func:`run_uq` without surrogates: ``probability`` and ``quantiles`` from the
    true runs, the dispersed footprint; no check, no Sobol indices (they need the surrogates).
    """
    t0 = time.process_time()
    x0, x0_design, target, centre, radius, nominal, nominal_fp, version = _setup(spec, design, repo)
    timings = {}
    tf, tvals = _true_runs(spec, repo, x0, centre, n, seed, runner, progress, version, timings, FIGURES)
    comp = success_components(tvals, target is not None)
    timings["total_cpu_s_this_process"] = time.process_time() - t0
    out = _common(spec, version, x0_design, target, nominal, nominal_fp, confidence, interval)
    out.update({"method": "direct", "n": int(len(tf)), "n_failed": int(n - len(tf)),
                "true_sample_set_id": timings.pop("set_id"),
                "probability": {c: estimate_probability(comp[c], confidence=confidence, method=interval).to_dict()
                                for c in COMPONENTS},
                "quantiles": summarise({f: v for f, v in tvals.items() if f in FIGURES}),
                "check": None, "dispersed_footprint": _dispersed(tf, centre, radius), "sobol": None, "morris": None,
                "timings": timings})
    return out


def check_true_mda(true_mda, n):
    """Raise a ConfigError unless ``0 <= true_mda <= n`` (the true MDA runs on the first ``true_mda`` points)."""
    if not 0 <= int(true_mda) <= int(n):
        raise ConfigError(f"true_mda ({true_mda}) must lie from 0 to n ({n}): the true MDA runs on the first "
                          f"true_mda of the n Monte Carlo points (--true-mda, --n)")


def run_uq(spec, repo, *, n, true_mda, n_doe, seed, confidence, interval, sobol_n, sensitivity_outputs,
           design=None, runner=None, progress=None, morris=True) -> dict:
    """The UQ study of ``spec`` at ``design`` (default: the nominal design); see the module doc.

    Parameters
    ----------
    spec : MissionSpec
        With at least one ``uncertain`` parameter.
    repo : Repository
        Where the two sample sets go (the joint DOE and the true Monte Carlo sub-sample). ``timings``
        gives the CPU time of this process, the wall time of each set and the sum of its samples'
        elapsed times (measured in the workers).
    n, true_mda, n_doe, seed, confidence, interval, sobol_n, sensitivity_outputs
        ``configuration.uq`` (:class:`~surromiss.mission.config.uq.UQSettings`).
    design : array, optional
        The optimization parameters' values (SI).
    runner : Runner, optional
        Of both sample sets (default: :func:`surromiss.evaluate.run_doe`'s).
    progress : bool or None
        Progress bars on stderr (None: on a terminal).

    Returns
    -------
    dict
        JSON-able: ``probability`` (surrogates) and ``check`` (true MDA vs surrogates),
        ``quantiles``, ``dispersed_footprint``, ``sobol``, ``morris``, ``timings``, the sample-set ids.
    """
    from surromiss.evaluate import run_doe
    from surromiss.mda import MissionFunction

    check_true_mda(true_mda, n)
    t0 = time.process_time()
    x0, x0_design, target, centre, radius, nominal, nominal_footprint, version = _setup(spec, design, repo)
    has_target = target is not None
    dists = {p.path: p.distribution for p in spec.uncertain_parameters}
    timings = {}

    # 1. DOE over the joint space, surrogates
    t = time.process_time()
    joint = spec.joint_space
    doe = run_doe(MissionFunction(spec, allow_missing=True), design_space=joint, plan="lhs", n=int(n_doe),
                  seed=int(seed), runner=runner, store=repo, parents=[version["id"]], progress=progress,
                  name=f"{spec.name} uq joint DOE")
    frame = doe.frame
    timings["doe_cpu_s_this_process"] = time.process_time() - t
    timings["doe_wall_s"] = doe.wall_s
    timings["doe_sample_elapsed_sum_s"] = float(frame["elapsed"].sum())
    t = time.process_time()
    models = MissionSurrogates(joint, has_target=has_target, random_state=seed).fit(frame)
    timings["fit_cpu_s"] = time.process_time() - t

    # 2. Monte Carlo through the surrogates at the design
    t = time.process_time()
    bar = _tqdm(int(n), "uq surrogate MC", progress)
    Xu, pred = monte_carlo(models.at_design(x0), dists, int(n), seed=int(seed), coverage=COVERAGE,
                           progress=lambda done, total: bar.update(done - bar.n))
    bar.close()
    timings["surrogate_mc_cpu_s"] = time.process_time() - t
    est = {c: estimate_probability(pred[c], confidence=confidence, method=interval).to_dict() for c in COMPONENTS}
    figures = list(models.figures_)
    quantiles = summarise({f: pred[f] for f in figures})

    # 3. the true MDA on the first true_mda Monte Carlo points
    check, dispersed = None, None
    if true_mda:
        tf, tvals = _true_runs(spec, repo, x0, centre, true_mda, seed, runner, progress, version, timings, figures)
        n_true = len(tf)
        comp_true = success_components(tvals, has_target)
        rows = tf["point"].to_numpy(dtype=int)
        pred_same = models.at_design(x0)(Xu[rows])
        check = {"n_true": int(n_true), "n_failed": int(true_mda - n_true), "sample_set_id": timings.pop("set_id"),
                 "probability": {}, "figures": {}}
        for c in COMPONENTS:
            true_est = estimate_probability(comp_true[c], confidence=confidence, method=interval)
            check["probability"][c] = {
                "true": true_est.to_dict(), "surrogate": est[c]["p"],
                "error": est[c]["p"] - true_est.p,
                "surrogate_inside_true_interval": true_est.contains(est[c]["p"]),
                "pointwise_agreement": float(np.mean(np.asarray(pred_same[c], bool) == comp_true[c]))}
        for f in figures:
            if f not in tvals:
                continue
            y, yp = tvals[f], np.asarray(pred_same[f], dtype=float)
            both = np.isfinite(y) & np.isfinite(yp)
            rel = float(np.sqrt(np.mean((yp[both] - y[both]) ** 2)) / (np.std(y[both]) or 1.0)) if both.sum() > 1 \
                else math.nan
            check["figures"][f] = dict(ks_check(pred[f], y), rmse_over_std=rel,
                                       true_quantiles=summarise({f: y})[f])
        dispersed = _dispersed(tf, centre, radius)

    # 4. global sensitivity on the surrogates
    sobol = morris_out = None
    names = [o for o in sensitivity_outputs if o in figures]
    if names:
        from surromiss.uq.sensitivity import morris_screening, sobol_indices

        t = time.process_time()
        jd = joint_distributions(spec)
        sobol = sobol_indices(models.predict, jd, n=int(sobol_n), outputs=names, seed=int(seed),
                              conf_level=confidence)
        timings["sobol_cpu_s"] = time.process_time() - t
        if morris:
            morris_out = morris_screening(models.predict, jd, trajectories=50, outputs=names, seed=int(seed),
                                          conf_level=confidence)
    timings["total_cpu_s_this_process"] = time.process_time() - t0

    out = _common(spec, version, x0_design, target, nominal, nominal_footprint, confidence, interval)
    out.update({"method": "surrogates", "n": int(n), "n_doe": int(n_doe), "n_train": models.n_train_,
                "doe_sample_set_id": doe.set_id, "probability": est, "quantiles": quantiles, "check": check,
                "dispersed_footprint": dispersed, "sobol": sobol, "morris": morris_out, "timings": timings})
    return out


def event_aliases(mda) -> dict:
    """``{output: ("flag.<name>", invert)}`` of the MDA's flag-raising outputs that the record does not
    hold (``footprint_ok`` -> ``flag.footprint_failure``): a chance constraint may name either."""
    out = {}
    for d in mda.disciplines:
        for v in d.outputs:
            if v.flag is not None and not v.figure:
                out[v.name] = (f"flag.{v.flag.name}", not v.flag.when)
    out.setdefault("success", ("feasible", False))
    return out


def chance_study(spec, repo, objectives, constraints, *, n_doe, seed, n_mc, verify_designs, verify_samples,
                 confidence, rounds, runner=None, progress=None, maps=False, n_grid=12) -> dict:
    """A chance-constrained study of a mission (:class:`~surromiss.uq.chance.ChanceStudy`).

    The expensive function is the mission's MDA over its optimization and uncertain parameters;
    ``P(footprint_ok)``, ``P(corridor_open)``, ``P(not flag.untrimmable)``, ``P(feasible)`` (every
    flag clear) or ``P(corridor_min_width >= 1)`` are estimated on the surrogates inside NSGA-II and
    verified on the true MDA for the returned front. ``maps``: the probabilities' capability maps
    over pairs of optimization parameters (the others at the first front design), from the surrogates.
    The front returned holds verified designs only (:meth:`~surromiss.uq.chance.ChanceStudy.run`).
    """
    from surromiss.mda import MissionFunction
    from surromiss.mda.figures import check_outputs
    from surromiss.optimize.spec import make_spec
    from surromiss.uq.chance import ChanceConstraint, ChanceStudy

    if not spec.uncertain_parameters:
        raise ConfigError("a chance constraint needs uncertain parameters in the mission file, e.g. "
                          "flight_path_angle = { distribution = \"normal\", mean = \"-1.2 deg\", sigma = \"0.1 deg\" }",
                          path=spec.path)
    function = MissionFunction(spec, allow_missing=True)
    aliases = event_aliases(function.mda)
    problem = make_spec(objectives, constraints)
    check_outputs(function.mda.disciplines, [o.name for o in problem.objectives], "objective")
    for c in problem.constraints:
        name = c.event.name if isinstance(c, ChanceConstraint) else c.name
        if name not in aliases:
            check_outputs(function.mda.disciplines, [name], "constraint")
    version = repo.save_mission(spec)
    study = ChanceStudy(function, spec.design_space, {p.path: p.distribution for p in spec.uncertain_parameters},
                        objectives, constraints, n_doe=n_doe, n_mc=n_mc, verify_designs=verify_designs,
                        verify_samples=verify_samples, confidence=confidence, rounds=rounds, aliases=aliases,
                        runner=runner,
                        store=repo, seed=seed, progress=progress, parents=[version["id"]], name=spec.name)
    out = study.run()
    space = spec.design_space
    out["front"]["X_display"] = [space.to_display(np.array(x)).tolist() for x in out["front"]["X"]]
    out["units"] = list(space.units)
    out["mission_id"] = version["id"]
    if maps and space.n_var >= 2:
        from surromiss.optimize.mapping import performance_maps

        names = [c.name for c in study.chances]
        first = out["front"]["X"] or out["predicted_front"]["X"]
        nominal = np.array(first[0]) if first else None
        grids = performance_maps(lambda X: {k: v for k, v in study.predict(X).items() if k in names}, space,
                                 n_grid=n_grid, nominal=nominal)
        out["maps"] = grids
    return out
