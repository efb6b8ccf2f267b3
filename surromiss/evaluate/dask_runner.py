"""Evaluate on a Dask distributed cluster: a local one, or a scheduler given by its address."""

from __future__ import annotations

import logging
import uuid
from numbers import Integral

from surromiss.errors import ConfigError
from surromiss.evaluate.base import Runner, check_timeout
from surromiss.evaluate.result import ErrorInfo, Result, call_one, limit_threads

log = logging.getLogger(__name__)

__all__ = ["DaskRunner", "check_scheduler_address"]

_SCHEMES = ("tcp", "tls", "ucx", "inproc")


def check_scheduler_address(address, what="The 'address' parameter of DaskRunner"):
    """``address`` if it is a Dask scheduler address (``tcp://host:port``, ``tls://...`` or
    ``host:port``), else a :class:`ConfigError` saying what was expected."""
    expected = "a Dask scheduler address such as tcp://host:8786 (or host:8786)"
    if not isinstance(address, str) or not address.strip():
        raise ConfigError(f"{what} must be {expected}, got {address!r}.")
    text = address.strip()
    scheme, sep, rest = text.partition("://")
    if not sep:
        scheme, rest = "tcp", text
    if scheme not in _SCHEMES:
        raise ConfigError(f"{what} must be {expected}; the scheme {scheme!r} of {address!r} is not a "
                          f"Dask protocol ({', '.join(_SCHEMES)}).")
    if scheme == "inproc":
        return text
    host, colon, port = rest.rpartition(":")
    if not colon or not host or "/" in rest:
        raise ConfigError(f"{what} must be {expected}, got {address!r} (no host:port).")
    if not port.isdigit() or not 0 < int(port) < 65536:
        raise ConfigError(f"{what} must be {expected}; the port {port!r} of {address!r} is not a "
                          f"number from 1 to 65535.")
    return f"{scheme}://{host}:{int(port)}"


def _limit_worker_threads(n):
    limit_threads(n)
    return True


def _identity(x):
    return x


def _run_item(f, index, item, timeout):
    return call_one(f, index, item, timeout)


class DaskRunner(Runner):
    """Evaluate with ``dask.distributed``.

    Parameters
    ----------
    address : str or None, default None
        Scheduler address (``tcp://host:8786``). None starts a
        ``LocalCluster(n_workers, processes=True, threads_per_worker=1)`` owned by the
        runner and closed by :meth:`close`.
    n_workers : int, default 2
        Workers of the local cluster (ignored with an address).
    timeout : float or None, default None
        Seconds after which a sample is recorded as a ``SampleTimeout``. Dask runs tasks in
        worker threads, which cannot be interrupted: the timed-out call is abandoned in a
        background thread of its worker and its result discarded.
    thread_limit : int or None, default 1
        BLAS/OpenMP threads in each worker process.
    connect_timeout : float, default 20
        Seconds to wait for the scheduler to answer; then a :class:`ConfigError` (no scheduler,
        or a server that is not a Dask scheduler).

    Notes
    -----
    ``f`` is sent once, as a task of its own (recomputed if its worker dies, unlike
    scattered data), and each item is one task depending on it. Results
    stream back as they complete. A worker that dies makes Dask retry its task elsewhere
    (up to ``distributed.scheduler.allowed-failures``); a task that kills every worker it
    touches is recorded as an error.
    """

    def __init__(self, address=None, n_workers=2, timeout=None, thread_limit=1, connect_timeout=20.0):
        self.address = address
        self.n_workers_param = n_workers
        self.timeout = timeout
        self.thread_limit = thread_limit
        self.connect_timeout = connect_timeout
        self._cluster = None
        self._client = None

    def _validate(self):
        if self.address is not None:
            check_scheduler_address(self.address)
        check_timeout(self.connect_timeout, "DaskRunner (connect_timeout)")
        n = self.n_workers_param
        if isinstance(n, bool) or not isinstance(n, Integral) or n < 1:
            raise ConfigError(f"The 'n_workers' parameter of DaskRunner must be an int >= 1, "
                              f"got {n!r}.")
        return check_timeout(self.timeout, "DaskRunner")

    def check(self):
        self._validate()

    @property
    def client(self):
        """The ``distributed.Client`` (connects, or starts the local cluster, on first use)."""
        if self._client is None:
            self._validate()
            try:
                from distributed import Client, LocalCluster
            except ImportError as exc:  # pragma: no cover - dask is a dependency
                raise ConfigError("DaskRunner needs dask.distributed: pip install 'dask[distributed]'") \
                    from exc
            if self.address is None:
                self._cluster = LocalCluster(n_workers=int(self.n_workers_param), processes=True,
                                             threads_per_worker=1, dashboard_address=None,
                                             silence_logs=logging.WARNING)
                self._client = Client(self._cluster, set_as_default=False)
            else:
                self._client = self._connect(Client)
            if self.thread_limit is not None:
                self._client.run(_limit_worker_threads, int(self.thread_limit))
        return self._client

    def _connect(self, client_class):
        """A client of the scheduler at ``address``, within ``connect_timeout`` s whatever answers.

        The Dask handshake is tried first on a bare connection (no client object, which would
        leave threads and a noisy finaliser behind when it fails), in a daemon thread with a
        deadline: a silent server, or one that answers in another protocol, is a clear error.
        """
        import asyncio
        import threading

        from distributed.comm import connect

        address = check_scheduler_address(self.address)
        limit = float(self.connect_timeout)
        outcome = {}

        async def handshake():
            comm = await connect(address, timeout=limit)
            await comm.close()

        def attempt():
            try:
                asyncio.run(asyncio.wait_for(handshake(), limit))
                outcome["ok"] = True
            except BaseException as exc:  # noqa: BLE001 - reported below
                outcome["error"] = exc

        thread = threading.Thread(target=attempt, name="surromiss-dask-probe", daemon=True)
        thread.start()
        thread.join(limit + 2.0)
        exc = outcome.get("error")
        if not outcome.get("ok") and (exc is None or isinstance(exc, (TimeoutError, asyncio.TimeoutError))):
            raise ConfigError(f"No Dask scheduler answered at {address} within {limit:g} s (is a Dask "
                              f"scheduler running there?)")
        if isinstance(exc, OSError):
            raise ConfigError(f"Cannot reach the Dask scheduler at {address}: {exc}")
        if exc is not None:
            raise ConfigError(f"The server at {address} answered, but not as a Dask scheduler "
                              f"({type(exc).__name__}: {exc})")
        try:
            return client_class(address, set_as_default=False, timeout=f"{limit}s")
        except (OSError, TimeoutError) as exc:
            raise ConfigError(f"Cannot connect to the Dask scheduler at {address}: {exc}") from None

    @property
    def n_workers(self) -> int:
        if self._client is None:
            return int(self.n_workers_param) if self.address is None else 0
        return len(self._client.scheduler_info().get("workers", {}))

    def describe(self):
        return {"runner": "DaskRunner", "address": self.address or "LocalCluster",
                "n_workers": self.n_workers, "timeout": self.timeout}

    def close(self):
        if self._client is not None:
            self._client.close()
            self._client = None
        if self._cluster is not None:
            self._cluster.close()
            self._cluster = None

    def imap(self, f, items):
        """Yield one Result per item as it completes. ``items`` may be lazy: a window of a few
        tasks per worker is in flight, and an item is taken when one of them finishes."""
        from distributed import as_completed

        timeout = self._validate()
        source = enumerate(items)
        first = next(source, None)
        if first is None:
            return
        client = self.client
        try:
            # a task (not scattered data): recomputed if the worker holding it dies
            f_future = client.submit(_identity, f, pure=False, key=f"surromiss-fn-{uuid.uuid4().hex}")
        except Exception as exc:
            raise ConfigError(f"The function given to DaskRunner must be picklable: "
                              f"{type(exc).__name__}: {exc}") from exc
        tag = uuid.uuid4().hex[:12]
        window = max(4 * max(self.n_workers, 1), 8)
        index_of, live = {}, {}

        def submit(nxt):
            i, item = nxt
            fut = client.submit(_run_item, f_future, i, item, timeout, pure=False,
                                key=f"surromiss-{tag}-{i}")
            index_of[fut.key], live[fut.key] = i, fut
            return fut

        pending = [submit(first)]
        for nxt in source:
            pending.append(submit(nxt))
            if len(pending) >= window:
                break
        try:
            done = as_completed(pending, loop=client.loop, with_results=True, raise_errors=False)
            del pending
            for fut, value in done:
                live.pop(fut.key, None)  # let the worker forget the result
                nxt = next(source, None)
                if nxt is not None:
                    done.add(submit(nxt))
                if fut.status == "finished" and isinstance(value, Result):
                    yield value
                    continue
                # the task itself failed: its worker died too often, it was cancelled, ...
                exc = value if isinstance(value, BaseException) else None
                if exc is None:
                    info = ErrorInfo("surromiss.evaluate.result.WorkerLost",
                                     f"the Dask task ended with status {fut.status!r}")
                else:
                    info = ErrorInfo.from_exception(exc)
                yield Result(index_of[fut.key], None, info, 0.0)
        finally:
            if live:
                client.cancel(list(live.values()))
            f_future.release()
