"""A DOE: a sampling plan evaluated by a runner into a resumable sample set.

Each sample is addressed by the hash of its design-point values and mission case, the set
by the hash of its definition (plan, seed, n, space, cases, source, code version). Results
are appended to the store as they complete; running the same DOE again evaluates only the
samples the set does not have yet (restart = cache).
"""

from __future__ import annotations

import json
import logging
import math
import sys
import time
import uuid
from dataclasses import dataclass, field
from numbers import Integral, Real
from typing import Callable

import numpy as np
import pandas as pd

from surromiss.design_space import DesignSpace
from surromiss.errors import ConfigError
from surromiss.evaluate.base import Runner
from surromiss.evaluate.calls import DesignCall
from surromiss.evaluate.result import Result
from surromiss.repository import Repository, SampleSet, code_version, content_hash, sample_id
from surromiss.repository.catalog import utc_now
from surromiss.repository.samples import META_COLUMNS
from surromiss.sampling import _normalise_plan, expand_cases, sample

log = logging.getLogger(__name__)

__all__ = ["Doe", "DoeReport", "run_doe"]


def _function_name(function) -> str:
    target = getattr(function, "__func__", function)
    mod = getattr(target, "__module__", None) or type(target).__module__
    qual = getattr(target, "__qualname__", None) or type(target).__qualname__
    return f"{mod}.{qual}"


@dataclass
class DoeReport:
    """What :func:`run_doe` did."""

    set_id: str
    path: str
    n_total: int
    n_existing: int
    n_evaluated: int
    n_ok: int
    n_failed: int
    wall_s: float
    status: str
    sample_set: SampleSet = field(repr=False)

    @property
    def throughput(self) -> float:
        """Samples evaluated per second of wall time in this run."""
        return self.n_evaluated / self.wall_s if self.wall_s > 0 else math.nan

    @property
    def frame(self) -> pd.DataFrame:
        return self.sample_set.frame()

    def to_dict(self) -> dict:
        return {"id": self.set_id, "path": self.path, "status": self.status,
                "n_total": self.n_total, "n_existing": self.n_existing,
                "n_evaluated": self.n_evaluated, "n_ok": self.n_ok, "n_failed": self.n_failed,
                "wall_s": self.wall_s, "throughput_per_s": self.throughput}


def _scalar(v):
    if isinstance(v, (np.generic,)):
        v = v.item()
    if v is None or isinstance(v, (bool, int, float, str)):
        return v
    if isinstance(v, (list, tuple, np.ndarray)):
        arr = np.asarray(v)
        if arr.dtype.kind in "biuf":
            return arr.astype(float).ravel().tolist()
    return json.dumps(v, default=str)


def _outputs(value, reserved) -> dict:
    """Columns of one result: a dict (nested dicts become dotted keys), a vector or a scalar."""
    if isinstance(value, dict):
        from surromiss.repository.missions import flatten

        pairs = flatten(value).items() if value else ()
    elif isinstance(value, (list, tuple, np.ndarray)) and np.ndim(value) == 1:
        pairs = ((f"y{k}", v) for k, v in enumerate(value))
    else:
        pairs = (("y", value),)
    out = {}
    for k, v in pairs:
        key = str(k)
        if key in reserved:
            key = f"out.{key}"
        out[key] = _scalar(v)
    return out


class Doe:
    """A DOE definition; :meth:`run` evaluates it (see :func:`run_doe` for the parameters)."""

    def __init__(self, function: Callable, design_space=None, *, plan, n, seed,
                 cases=None, plan_options=None, name=None, source=None, parents=()):
        if not callable(function):
            raise ConfigError(f"The DOE function must be callable, got {type(function).__name__}.")
        self.function = function
        if design_space is None:
            design_space = getattr(function, "design_space", None)
            if design_space is None:
                raise ConfigError("The DOE needs a design space: pass design_space, or a function with a "
                                  ".design_space (e.g. surromiss.mda.MissionFunction).")
        self.space = DesignSpace.coerce(design_space)
        if self.space.n_var == 0:
            raise ConfigError("The design space of a DOE needs at least one variable.")
        self.plan = _normalise_plan(plan)
        self.n = n
        self.seed = seed
        if cases is None:
            cases = getattr(function, "cases", None)
        self.cases = None if cases is None else [dict(c) for c in cases] or [{}]
        self.plan_options = dict(plan_options or {})
        if source is None:
            source = getattr(function, "source", None) or {"function": _function_name(function)}
        self.source = dict(source)
        self.name = name or self.source.get("mission") or self.source.get("function")
        self.parents = list(parents)
        self._points = None

    @property
    def n_cases(self) -> int:
        return 1 if self.cases is None else len(self.cases)

    def points(self) -> np.ndarray:
        if self._points is None:
            self._points = sample(self.plan, self.space.bounds, self.n, seed=self.seed, **self.plan_options)
        return self._points

    def definition(self) -> dict:
        return {"plan": {"name": self.plan, "options": self.plan_options}, "n": self.n,
                "seed": self.seed, "design_space": self.space.to_dict(),
                "cases": self.cases, "source": self.source, "code_version": code_version()}

    @property
    def id(self) -> str:
        return content_hash(self.definition())

    def design(self) -> pd.DataFrame:
        pts = self.points()
        rows = []
        for p, c in expand_cases(pts, self.n_cases):
            row = {"sample_id": sample_id(pts[p], c), "point": p, "case": c}
            row.update(zip(self.space.names, pts[p].tolist()))
            rows.append(row)
        return pd.DataFrame(rows)

    def run(self, runner: Runner | None = None, store=None, *, retry_failed=False, progress=None,
            flush_every=50, flush_interval=5.0) -> DoeReport:
        return _run(self, runner, store, retry_failed, progress, flush_every, flush_interval)


def run_doe(function, design_space=None, *, plan, n, seed, runner=None, store=None,
            cases=None, plan_options=None, name=None, source=None, parents=(), retry_failed=False,
            progress=None, flush_every=50, flush_interval=5.0) -> DoeReport:
    """Evaluate ``function`` on a sampling plan and store the sample set (resumable).

    Parameters
    ----------
    function : callable
        ``function(design: dict[name -> value]) -> dict`` of outputs, or with ``cases``,
        ``function(design, case=k)``. Must be picklable for parallel runners. A raised
        exception is recorded for that sample and the DOE goes on. A function may describe
        itself with ``.design_space``, ``.cases`` and ``.source`` (as
        :class:`surromiss.mda.MissionFunction` does): they are the defaults of the arguments
        of the same names, so every entry point running it gives the same sample set.
    design_space : DesignSpace, dict or None
        A :class:`~surromiss.design_space.DesignSpace` or ``{name: (lower, upper)}`` (SI);
        None takes ``function.design_space``.
    plan, n, seed : str, int, int
        The sampling plan, its size and seed (see :func:`surromiss.sampling.sample`): required,
        with no generic default; ``surromiss doe``, the pipeline and the demo pass the mission's
        ``configuration.doe`` values (the one declaration of their defaults is the mission
        schema's ``DOESettings``).
    plan_options : dict, optional
        The plan's options (see :mod:`surromiss.sampling`).
    runner : Runner, optional
        Default: a :class:`~surromiss.evaluate.ProcessRunner` with one worker per core.
    store : Repository, path or None
        Where the set goes (``store/doe/<id>/``); None is the default repository.
    cases : list of dict, optional
        Mission cases (variant parameters); every point is evaluated for every case.
        Default ``function.cases`` (None: no cases).
    name, source, parents
        Catalog name; what the function is (e.g. ``{"mission": ..., "mission_hash": ...}``,
        part of the set's id; default ``function.source``, else the function's qualified
        name); catalog ids it derives from.
    retry_failed : bool, default False
        Evaluate again the samples that failed in an earlier run.
    progress : bool or None
        Progress bar on stderr (rate, ETA); None shows it only on a terminal.
    flush_every, flush_interval : int, float
        Results are written after this many results or seconds, whichever first.

    Returns
    -------
    DoeReport
    """
    doe = Doe(function, design_space, plan=plan, n=n, seed=seed, cases=cases, plan_options=plan_options,
              name=name, source=source, parents=parents)
    return doe.run(runner, store, retry_failed=retry_failed, progress=progress,
                   flush_every=flush_every, flush_interval=flush_interval)


def _check_run_params(flush_every, flush_interval):
    if isinstance(flush_every, bool) or not isinstance(flush_every, Integral) or flush_every < 1:
        raise ConfigError(f"The 'flush_every' parameter must be an int >= 1, got {flush_every!r}.")
    if isinstance(flush_interval, bool) or not isinstance(flush_interval, Real) or flush_interval < 0:
        raise ConfigError(f"The 'flush_interval' parameter must be a number >= 0, got {flush_interval!r}.")


def _row(res: Result, design_row: dict, names, reserved) -> dict:
    row = {"sample_id": design_row["sample_id"], "point": int(design_row["point"]),
           "case": int(design_row["case"])}
    row.update({k: float(design_row[k]) for k in names})
    if res.ok:
        row.update(_outputs(res.value, reserved))
        row.update(status="ok", error_type=None, error_message=None, error_traceback=None)
    else:
        row.update(status="error", error_type=res.error.type, error_message=res.error.message,
                   error_traceback=res.error.traceback)
    row.update(elapsed=float(res.elapsed), worker=res.worker, finished=time.time())
    return row


def _progress_bar(total, initial, enabled):
    from tqdm import tqdm

    tqdm.monitor_interval = 0  # no monitor thread (worker processes may be forked)

    return tqdm(total=total, initial=initial, unit="sample", file=sys.stderr, smoothing=0.05,
                disable=(None if enabled is None else not enabled), dynamic_ncols=True,
                desc="doe", mininterval=0.5, delay=0.5)


_CLAIM_POLL_S = 0.5  # how often a run whose work is done looks for the results of other runs


def _run(doe: Doe, runner, store, retry_failed, progress, flush_every, flush_interval):
    _check_run_params(flush_every, flush_interval)
    repo = store if isinstance(store, Repository) else Repository(store)
    own_runner = runner is None
    if runner is None:
        from surromiss.evaluate.process import ProcessRunner

        runner = ProcessRunner()
    check = getattr(runner, "check", None)  # a plain callable runner has no settings to check
    if check is not None:
        check()  # before the sample set is created or claimed
    t_start = time.perf_counter()
    started = utc_now()
    definition = doe.definition()
    set_id = content_hash(definition)
    design = doe.design()
    manifest = dict(definition, id=set_id, name=doe.name, created=started, status="running",
                    inputs=list(doe.space.names), n_samples=len(design), runs=[],
                    parents=[str(p) for p in doe.parents])
    ss = repo.create_sample_set(manifest, design, parents=doe.parents)
    stored = ss.design()
    if not stored["sample_id"].equals(design["sample_id"]):
        log.warning("sample set %s: the plan regenerated here differs from the stored design "
                    "(library versions?); resuming on the stored design", set_id)
        design = stored
    token = uuid.uuid4().hex
    with ss.lock():  # serialised with the last run's clearing of the claims (see _finish)
        ss.register_run(token)
        todo = _todo(ss, design, retry_failed)
    names = doe.space.names
    reserved = set(META_COLUMNS) | set(names)
    call = DesignCall(doe.function, names, doe.cases is not None)
    claimed, finished = [], set()
    buffer, n_eval, n_failed_run = [], 0, 0
    last_flush = time.monotonic()
    status = "interrupted"
    bar = _progress_bar(len(design), len(design) - len(todo), progress)

    def claim_each(rows):
        # lazily, so that the runner takes a sample only when a worker is free: runs of the same
        # set in other processes claim the rest meanwhile
        for r in rows:
            if ss.claim(r["sample_id"], token, done=_done_check(ss, retry_failed)):
                claimed.append(r)
                yield {"x": [float(r[k]) for k in names], "case": int(r["case"])}

    try:
        rows = todo
        while rows:
            base = len(claimed)
            for res in runner.imap(call, claim_each(rows)):
                row = claimed[base + res.index]
                buffer.append(_row(res, row, names, reserved))
                finished.add(row["sample_id"])
                n_eval += 1
                n_failed_run += 0 if res.ok else 1
                bar.update(1)
                if n_failed_run:
                    bar.set_postfix(failed=n_failed_run, refresh=False)
                if len(buffer) >= flush_every or time.monotonic() - last_flush >= flush_interval:
                    ss.append(buffer)
                    buffer, last_flush = [], time.monotonic()
            ss.append(buffer)
            buffer = []
            # samples that other runs claimed: wait for their results, or take them over
            # if their run has gone
            rows = _claimed_elsewhere(ss, todo, finished, retry_failed, poll=_CLAIM_POLL_S)
        status = "complete"
    finally:
        bar.close()
        ss.append(buffer)
        ss.release([r["sample_id"] for r in claimed if r["sample_id"] not in finished], token)
        if own_runner:
            runner.close()
        report = _finish(repo, ss, set_id, status, started, t_start, n_eval, runner, len(design), token)
    report.n_existing = len(design) - len(todo)
    return report


def _todo(ss, design, retry_failed):
    existing = ss.frame()
    have = existing[existing["status"] == "ok"] if retry_failed else existing
    return design[~design["sample_id"].isin(set(have["sample_id"]))].to_dict("records")


def _stored_ids(ss, retry_failed):
    df = ss.frame()
    if retry_failed:
        df = df[df["status"] == "ok"]
    return set(df["sample_id"])


def _claimed_elsewhere(ss, todo, finished, retry_failed, poll):
    """The samples of ``todo`` this run has not evaluated and no run has stored: waits while
    live runs hold their claims; returns the ones whose run has gone (to evaluate here), or []
    once every sample is stored."""
    while True:
        stored = _stored_ids(ss, retry_failed)
        rest = [r for r in todo if r["sample_id"] not in finished and r["sample_id"] not in stored]
        if not rest:
            return []
        free = [r for r in rest if ss.claimable(r["sample_id"])]
        if free:
            return free
        time.sleep(poll)


def _done_check(ss, retry_failed):
    """Whether a sample of a run that has gone was stored (ok only, when retrying failures)."""
    return lambda sample_id: sample_id in _stored_ids(ss, retry_failed)


def _finish(repo, ss, set_id, status, started, t_start, n_eval, runner, n_total, token):
    wall = time.perf_counter() - t_start
    with ss.lock():
        df = ss.consolidate() if status == "complete" else ss.frame()
        ok = df["status"] == "ok" if len(df) else pd.Series(dtype=bool)
        n_ok, n_failed = int(ok.sum()), int(len(df) - ok.sum())
        complete = status == "complete" and len(df) >= n_total
        ss.unregister_run(token)
        if complete and not ss.live_runs():  # the last run of a complete set: nothing to share
            ss.clear_claims()
        set_status = "complete" if complete else ("partial" if status == "complete" else status)
        failures = [{"sample_id": r["sample_id"], "point": int(r["point"]), "case": int(r["case"]),
                     "type": r["error_type"], "message": r["error_message"],
                     "traceback": r["error_traceback"]}
                    for r in df[~ok].to_dict("records")] if len(df) else []
        elapsed = df["elapsed"].to_numpy(dtype=float) if len(df) else np.zeros(0)
        m = ss.manifest
        runs = list(m.get("runs", [])) + [{"started": started, "finished": utc_now(),
                                           "wall_s": wall, "n_evaluated": n_eval,
                                           "status": status, "runner": runner.describe()}]
        ss.update_manifest(status=set_status, runs=runs, failures=failures,
                           counts={"total": n_total, "stored": int(len(df)), "ok": n_ok,
                                   "failed": n_failed},
                           timings={"eval_s_total": float(elapsed.sum()),
                                    "eval_s_mean": float(elapsed.mean()) if elapsed.size else None,
                                    "eval_s_max": float(elapsed.max()) if elapsed.size else None,
                                    "wall_s_runs": float(sum(r["wall_s"] for r in runs))})
    repo.set_status(set_id, set_status, counts={"total": n_total, "ok": n_ok, "failed": n_failed})
    return DoeReport(set_id=set_id, path=str(ss.path), n_total=n_total, n_existing=0,
                     n_evaluated=n_eval, n_ok=n_ok, n_failed=n_failed, wall_s=wall,
                     status=set_status, sample_set=ss)

