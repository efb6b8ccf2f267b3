"""Runners (the one abstraction for spreading work) and the DOE that uses them.

``runner(f, items) -> list[Result]`` with :class:`SerialRunner`, :class:`ProcessRunner`
(local processes, the default) and :class:`DaskRunner` (``dask.distributed``); the
streaming form ``runner.imap(f, items)`` yields results as they complete.
:func:`run_doe` evaluates a sampling plan into a resumable sample set.
"""

from surromiss.evaluate.base import Runner
from surromiss.evaluate.dask_runner import DaskRunner, check_scheduler_address
from surromiss.evaluate.process import ProcessRunner
from surromiss.evaluate.result import ErrorInfo, Result, SampleTimeout, WorkerLost, call_one
from surromiss.evaluate.serial import SerialRunner


def make_runner(workers=None, scheduler=None, timeout=None):
    """The runner for command-line style options.

    ``scheduler`` (an address, or ``"local"`` for a local Dask cluster) selects
    :class:`DaskRunner`; ``workers == 1`` gives :class:`SerialRunner`; otherwise a
    :class:`ProcessRunner` with ``workers`` processes (None: one per core). Its settings are
    checked here (:meth:`Runner.check`), before anything is stored or evaluated.
    """
    if scheduler is not None:
        address = None if scheduler == "local" else check_scheduler_address(
            scheduler, "--scheduler (the Dask scheduler)")
        runner = DaskRunner(address=address, n_workers=workers or 2, timeout=timeout)
    elif workers == 1:
        runner = SerialRunner(timeout=timeout)
    else:
        runner = ProcessRunner(n_workers=workers, timeout=timeout)
    runner.check()
    return runner


def __getattr__(name):  # run_doe imports the repository: load it on first use
    if name in ("run_doe", "Doe", "DoeReport"):
        from surromiss.evaluate import doe

        return getattr(doe, name)
    raise AttributeError(name)


__all__ = ["Runner", "SerialRunner", "ProcessRunner", "DaskRunner", "Result", "ErrorInfo",
           "SampleTimeout", "WorkerLost", "call_one", "make_runner", "run_doe", "Doe",
           "DoeReport"]
