"""Evaluate on a pool of local worker processes, one item in flight per worker.

The pool is written here rather than taken from :mod:`concurrent.futures` because a DOE
needs two things that ``ProcessPoolExecutor`` does not give: a per-sample timeout that
actually stops the sample (the worker is killed and replaced), and a worker crash that is
charged to the one sample that caused it while the others go on.
"""

from __future__ import annotations

import logging
import multiprocessing as mp
import os
import pickle
import signal
import threading
import time
import weakref
from multiprocessing.connection import wait
from numbers import Integral

from surromiss.errors import ConfigError
from surromiss.processes import pid_running
from surromiss.evaluate.base import Runner, check_timeout
from surromiss.evaluate.result import (ErrorInfo, Result, SampleTimeout, WorkerLost, call_one,
                                       limit_threads)

log = logging.getLogger(__name__)

__all__ = ["ProcessRunner"]


_PARENT_POLL_S = 0.5


def _die_with_parent(parent_pid):
    """End this worker when the process that started it ends, however it ends (SIGKILL too).

    A daemon thread polls the parent pid (a dead parent's children are adopted by another
    process): a worker blocked in ``recv`` would otherwise wait for ever, since forked siblings
    hold copies of its pipe and the pipe never reports EOF. (``prctl(PR_SET_PDEATHSIG)`` is not
    used: it fires when the *thread* that started the worker ends, and pools outlive threads.)
    """

    direct = os.getppid() == parent_pid  # fork, spawn; with forkserver the parent is the server

    def alive():
        return os.getppid() == parent_pid if direct else pid_running(parent_pid)

    def watch():
        while alive():
            time.sleep(_PARENT_POLL_S)
        os._exit(1)

    if not alive():  # the parent is already gone
        os._exit(1)
    threading.Thread(target=watch, name="surromiss-parent-watch", daemon=True).start()


def _worker_main(conn, thread_limit, parent_pid):
    """Loop of one worker: receive the function once, then items; send back Results."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent handles Ctrl-C and stops us
    _die_with_parent(parent_pid)
    limit_threads(thread_limit)
    f, f_error = None, None
    while True:
        try:
            msg = conn.recv()
        except (EOFError, OSError):
            return
        kind = msg[0]
        if kind == "stop":
            return
        if kind == "fn":
            try:
                f, f_error = pickle.loads(msg[1]), None
            except BaseException as exc:  # noqa: BLE001 - reported with every sample
                f, f_error = None, ErrorInfo.from_exception(exc)
            continue
        _, index, item = msg
        if f_error is not None:
            res = Result(index, None, f_error, 0.0)
        else:
            res = call_one(f, index, item, None)
        try:
            conn.send(res)
        except Exception as exc:  # noqa: BLE001 - e.g. an unpicklable return value
            conn.send(Result(index, None, ErrorInfo.from_exception(exc), res.elapsed, res.worker))


class _Worker:
    __slots__ = ("proc", "conn", "task", "started", "fn_token")

    def __init__(self, ctx, thread_limit):
        parent, child = ctx.Pipe(duplex=True)
        self.proc = ctx.Process(target=_worker_main, args=(child, thread_limit, os.getpid()),
                                daemon=True, name="surromiss-worker")
        self.proc.start()
        child.close()
        self.conn = parent
        self.task = None  # index of the item in flight
        self.started = 0.0
        self.fn_token = None

    def kill(self):
        try:
            self.conn.close()
        except OSError:
            pass
        if self.proc.is_alive():
            self.proc.kill()
        self.proc.join(timeout=5)


def _shutdown(workers):
    for w in workers:
        try:
            if w.task is None and w.proc.is_alive():
                w.conn.send(("stop",))
        except OSError:
            pass
    deadline = time.monotonic() + 2.0
    for w in workers:
        w.proc.join(timeout=max(0.0, deadline - time.monotonic()))
        w.kill()
    workers.clear()


class ProcessRunner(Runner):
    """Evaluate on local worker processes (the default runner: one worker per core).

    Parameters
    ----------
    n_workers : int or None, default None
        Number of worker processes; None means one per available core.
    timeout : float or None, default None
        Seconds after which a sample is stopped (its worker is killed and replaced) and
        recorded as a ``SampleTimeout``.
    start_method : {"fork", "forkserver", "spawn"} or None, default None
        How workers start. None: ``fork`` (fastest) when this process runs no other
        thread, else ``forkserver`` (safe with threads; it imports the ``__main__`` module
        once), else ``spawn``; fixed when the pool first starts.
    thread_limit : int or None, default 1
        BLAS/OpenMP threads per worker (None leaves the libraries' default).

    Notes
    -----
    Workers start on first use and are reused by later calls until :meth:`close`. ``f``
    is pickled once per call and sent once to each worker; items and results travel
    through pipes. A worker that dies charges a ``WorkerLost`` error to its sample only.
    """

    def __init__(self, n_workers=None, timeout=None, start_method=None, thread_limit=1):
        self.n_workers_param = n_workers
        self.timeout = timeout
        self.start_method = start_method
        self.thread_limit = thread_limit
        self._workers = []
        self._ctx = None
        self._fn_counter = 0
        self._finalizer = weakref.finalize(self, _shutdown, self._workers)

    # -- parameters ------------------------------------------------------------------
    @property
    def n_workers(self) -> int:
        n = self.n_workers_param
        if n is None:
            try:
                return max(1, len(os.sched_getaffinity(0)))
            except AttributeError:  # not on Linux
                return max(1, os.cpu_count() or 1)
        return int(n)

    def _validate(self):
        n = self.n_workers_param
        if n is not None and (isinstance(n, bool) or not isinstance(n, Integral) or n < 1):
            raise ConfigError(f"The 'n_workers' parameter of ProcessRunner must be an int >= 1 "
                              f"or None, got {n!r}.")
        timeout = check_timeout(self.timeout, "ProcessRunner")
        methods = mp.get_all_start_methods()
        sm = self.start_method
        if sm is None:
            if self._ctx is not None:
                sm = self._ctx.get_start_method()
            elif "fork" in methods and threading.active_count() == 1:
                sm = "fork"  # fastest start; safe while this process has no other thread
            else:
                sm = "forkserver" if "forkserver" in methods else "spawn"
        if sm not in methods:
            raise ConfigError(f"The 'start_method' parameter of ProcessRunner must be one of "
                              f"{', '.join(methods)} or None, got {self.start_method!r}.")
        tl = self.thread_limit
        if tl is not None and (isinstance(tl, bool) or not isinstance(tl, Integral) or tl < 1):
            raise ConfigError(f"The 'thread_limit' parameter of ProcessRunner must be an int >= 1 "
                              f"or None, got {tl!r}.")
        return timeout, sm

    def _spawn(self):
        w = _Worker(self._ctx, self.thread_limit)
        self._workers.append(w)
        return w

    def _replace(self, w):
        w.kill()
        self._workers.remove(w)
        return self._spawn()

    def close(self):
        _shutdown(self._workers)

    def check(self):
        self._validate()

    def describe(self):
        return {"runner": "ProcessRunner", "n_workers": self.n_workers,
                "timeout": self.timeout}

    # -- evaluation ------------------------------------------------------------------
    def imap(self, f, items):
        """Yield one Result per item as it completes. ``items`` may be any iterable, a lazy one
        too: an item is taken only when a worker is free to run it."""
        timeout, start_method = self._validate()
        try:
            payload = pickle.dumps(f, protocol=pickle.HIGHEST_PROTOCOL)
        except Exception as exc:
            raise ConfigError(
                f"The function given to ProcessRunner must be picklable (a module-level function "
                f"or an instance of a module-level class): {type(exc).__name__}: {exc}") from exc
        source = enumerate(items)
        first = next(source, None)
        if first is None:
            return
        if self._ctx is None or self._ctx.get_start_method() != start_method:
            self.close()
            self._ctx = mp.get_context(start_method)
        n_pool = min(self.n_workers, len(items)) if hasattr(items, "__len__") else self.n_workers
        while len(self._workers) < n_pool:
            self._spawn()
        self._fn_counter += 1
        token = self._fn_counter
        again = [first]  # items to send before taking new ones (the first; a dead worker's)

        def take():
            return again.pop() if again else next(source, None)

        exhausted = False
        try:
            while True:
                for w in list(self._workers):
                    if w.task is not None or exhausted:
                        continue
                    nxt = take()
                    if nxt is None:
                        exhausted = True
                        break
                    index, item = nxt
                    if not w.proc.is_alive():
                        w = self._replace(w)
                    try:
                        if w.fn_token != token:
                            w.conn.send(("fn", payload))
                            w.fn_token = token
                        w.conn.send(("run", index, item))
                    except (OSError, pickle.PicklingError, TypeError, AttributeError) as exc:
                        if isinstance(exc, OSError):  # the worker died: retry elsewhere
                            again.append(nxt)
                            self._replace(w)
                            continue
                        yield Result(index, None, ErrorInfo.from_exception(exc), 0.0)
                        continue
                    w.task, w.started = index, time.monotonic()
                busy = [w for w in self._workers if w.task is not None]
                if not busy:
                    if exhausted and not again:
                        return
                    continue
                wait_for = None
                if timeout is not None:
                    wait_for = max(0.0, min(w.started + timeout for w in busy) - time.monotonic())
                handles = {}
                for w in busy:
                    handles[w.conn] = w
                    handles[w.proc.sentinel] = w
                ready = wait(list(handles), timeout=wait_for)
                handled = set()
                for h in ready:
                    w = handles[h]
                    if id(w) in handled:
                        continue
                    handled.add(id(w))
                    yield self._collect(w)
                if timeout is not None:
                    now = time.monotonic()
                    for w in busy:
                        if id(w) in handled or w.task is None:
                            continue
                        if now - w.started >= timeout:
                            index = w.task
                            exc = SampleTimeout(f"evaluation exceeded the timeout of {timeout:g} s "
                                                f"(worker killed)")
                            self._replace(w)
                            yield Result(index, None, ErrorInfo(
                                "surromiss.evaluate.result.SampleTimeout", str(exc)), timeout)
        finally:
            # stopped early (Ctrl-C, generator closed, error): kill what is still running;
            # the pool is refilled on the next call
            for w in [w for w in self._workers if w.task is not None]:
                w.kill()
                self._workers.remove(w)

    def _collect(self, w):
        index = w.task
        try:
            if w.conn.poll():
                res = w.conn.recv()
                w.task = None
                return res
        except (EOFError, OSError):
            pass
        code = w.proc.exitcode
        w.proc.join(timeout=1)
        code = w.proc.exitcode if code is None else code
        self._replace(w)
        reason = f"signal {-code}" if code is not None and code < 0 else f"exit code {code}"
        exc = WorkerLost(f"the worker process died while evaluating this sample ({reason})")
        return Result(index, None, ErrorInfo("surromiss.evaluate.result.WorkerLost", str(exc)),
                      time.monotonic() - w.started)

