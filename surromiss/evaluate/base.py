"""The runner protocol: ``runner(f, items) -> list[Result]`` and its streaming form."""

from __future__ import annotations

from numbers import Real
from typing import Callable, Iterable, Iterator

from surromiss.errors import ConfigError
from surromiss.evaluate.result import Result

__all__ = ["Runner", "check_timeout"]


def check_timeout(timeout, owner):
    if timeout is None:
        return None
    if isinstance(timeout, bool) or not isinstance(timeout, Real) or not 0 < timeout < float("inf"):
        raise ConfigError(f"The 'timeout' parameter of {owner} must be a finite number > 0 (seconds) "
                          f"or None (no limit), got {timeout!r}.")
    return float(timeout)


class Runner:
    """Base class of the runners: evaluate ``f`` on every item, never stop on an error.

    Subclasses implement :meth:`imap`. ``f`` must be picklable for the parallel runners
    (a module-level function or an instance of a module-level class with ``__call__``).
    Runners are context managers; :meth:`close` frees their workers.
    """

    def imap(self, f: Callable, items: Iterable) -> Iterator[Result]:
        """Yield one :class:`Result` per item as it completes (any order; see ``.index``)."""
        raise NotImplementedError

    def check(self) -> None:
        """Raise a ConfigError if a setting is invalid (before any evaluation: :meth:`imap` checks lazily)."""
        check_timeout(getattr(self, "timeout", None), type(self).__name__)

    def __call__(self, f: Callable, items: Iterable) -> list[Result]:
        """Evaluate ``f`` on every item; results in the order of ``items``."""
        results = list(self.imap(f, items))
        results.sort(key=lambda r: r.index)
        return results

    def map(self, f: Callable, items: Iterable) -> list[Result]:
        """Same as calling the runner."""
        return self(f, items)

    @property
    def n_workers(self) -> int:
        return 1

    def close(self) -> None:
        """Release workers (idempotent)."""

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False

    def describe(self) -> dict:
        """A JSON-able description recorded in sample-set manifests."""
        return {"runner": type(self).__name__, "n_workers": self.n_workers}
