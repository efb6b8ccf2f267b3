"""The MDA: disciplines assembled from their declarations; one design in, one record out."""

from __future__ import annotations

import logging
import time
import traceback
from collections import OrderedDict
from dataclasses import dataclass, field
from typing import Any, Mapping


from surromiss.errors import ConfigError
from surromiss.mda.coupling import CouplingSettings, solve_group
from surromiss.mda.dsm import dsm_figure, dsm_table, dsm_text
from surromiss.mda.figures import declared_figures, declared_flags, figures_of_merit
from surromiss.mda.graph import build_graph

log = logging.getLogger(__name__)


@dataclass
class MDAResult:
    """Everything one MDA computed: the flat record and all variables (objects included)."""

    record: dict
    values: dict = field(repr=False)
    mission: Any = field(repr=False, default=None)


class DSM:
    """The design structure matrix of an MDA: ``.table`` (pandas) and ``.figure()``."""

    def __init__(self, graph, spec=None):
        self.graph = graph
        self.spec = spec
        self.table = dsm_table(graph, spec)

    @property
    def loops(self) -> list[list[str]]:
        return [[self.graph.disciplines[k].name for k in g] for g in self.graph.loops]

    def figure(self, ax=None):
        return dsm_figure(self.graph, self.spec, ax=ax)

    def text(self) -> str:
        return dsm_text(self.graph, self.spec)

    def __repr__(self):
        return f"DSM(disciplines={self.graph.names()}, loops={self.loops})"


class MDA:
    """A multidisciplinary design analysis.

    Parameters
    ----------
    disciplines : sequence of Discipline
        The disciplines; order, couplings and loops are derived from their declarations.
    spec : MissionSpec, optional
        The mission: gives ``evaluate`` its design space and mission cases.
    coupling : CouplingSettings, optional
        Gauss-Seidel settings for the loops (tolerance, iteration cap, relaxation).
    cache_size : int
        Records kept in memory, keyed by the hash of the concrete mission.
    """

    def __init__(self, disciplines, spec=None, coupling: CouplingSettings | None = None, cache_size: int = 256):
        if not (isinstance(cache_size, int) and cache_size >= 0):
            raise ValueError(f"The 'cache_size' parameter of MDA must be an int >= 0, got {cache_size!r}.")
        self.disciplines = tuple(disciplines)
        self.spec = spec
        self.coupling = coupling or CouplingSettings()
        self.cache_size = cache_size
        self.graph = build_graph(self.disciplines)
        self._cache: OrderedDict = OrderedDict()

    # pickling: workers get a fresh, empty cache
    def __getstate__(self):
        state = dict(self.__dict__)
        state["_cache"] = OrderedDict()
        return state

    @property
    def names(self) -> list[str]:
        return self.graph.names()

    def figures(self) -> dict:
        """``{name: Variable}``: the figures of merit of the record, as the disciplines declare them."""
        return declared_figures(self.disciplines)

    def flags(self) -> dict:
        """``{flag name: Variable}``: the outputs that raise the record's feasibility flags."""
        return declared_flags(self.disciplines)

    def dsm(self) -> DSM:
        return DSM(self.graph, self.spec)

    def concrete(self, design=None, case: int = 0):
        if self.spec is None:
            raise ConfigError("this MDA has no mission spec; call run(values) with a mapping of inputs")
        return self.spec.with_design(design, case)

    def evaluate(self, design=None, case: int = 0) -> dict:
        """Figures of merit, flags and timings of one design (``{path: value}`` or a vector)."""
        mission = self.concrete(design, case)
        key = mission.hash()
        if key in self._cache:
            self._cache.move_to_end(key)
            return dict(self._cache[key])
        record = self.run(mission).record
        if self.cache_size:
            self._cache[key] = dict(record)
            while len(self._cache) > self.cache_size:
                self._cache.popitem(last=False)
        return record

    __call__ = evaluate

    def as_function(self):
        """This MDA as a picklable function of one design, floats out (a :class:`MissionFunction`)."""
        from surromiss.mda.function import MissionFunction

        if self.spec is None:
            raise ConfigError("this MDA has no mission spec: it has no design space to be a function of")
        return MissionFunction(self.spec, mda=self)

    def run(self, inputs: Mapping[str, Any]) -> MDAResult:
        """Run all disciplines on ``inputs`` (a concrete mission or any mapping of inputs)."""
        values: dict[str, Any] = dict(inputs)
        timings: dict[str, float] = {}
        loops, failure = [], None
        t0 = time.perf_counter()
        for group in self.graph.groups:
            try:
                converged, iterations, residual = solve_group(self.disciplines, group, self.graph, values,
                                                              self.coupling, timings)
            except ConfigError:
                raise
            except Exception as exc:  # a discipline failed: the design is recorded as failed, the DOE goes on
                name = "+".join(self.disciplines[k].name for k in group)
                failure = {"discipline": name, "type": type(exc).__name__, "message": str(exc),
                           "traceback": traceback.format_exc(limit=8)}
                log.warning("%s failed: %s: %s", name, type(exc).__name__, exc)
                break
            if len(group) > 1:
                loops.append({"disciplines": [self.disciplines[k].name for k in group], "converged": converged,
                              "iterations": iterations, "residual": residual})
        total = time.perf_counter() - t0
        record = figures_of_merit(values, loops=loops, failure=failure, timings=timings, total_time=total,
                                  disciplines=self.disciplines)
        if hasattr(inputs, "hash"):
            record["spec_hash"] = inputs.hash()
        return MDAResult(record, values, inputs)
