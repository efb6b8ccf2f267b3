"""Gauss-Seidel solution of a coupled group of disciplines (a loop of the DSM)."""

from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from surromiss.disciplines.settings import Settings, setting

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class CouplingSettings(Settings):
    """Settings of the coupling solver (``configuration.mda``).

    Parameters
    ----------
    tolerance : float
        Convergence when the largest scaled change of the coupling variables between two
        sweeps is below this.
    max_iterations : int
        Sweep limit; on reaching it the loop reports non-convergence in the outputs.
    relaxation : float
        Under-relaxation factor in (0, 1] applied to numeric coupling variables.
    """

    section: ClassVar[str] = "mda"
    owner: ClassVar[str] = "the coupling solver"

    tolerance: float = setting(1e-4, low=0.0, low_open=True,
                               doc="coupling-loop tolerance (scaled change of the feedback variables)")
    max_iterations: int = setting(10, low=1, doc="coupling-loop sweep limit (10: the FQA <-> EC loop of "
                                                 "examples/horus2b.toml and horus_family.toml converged in 1-2 "
                                                 "sweeps at the nominal and 5 random designs; a loop that needs "
                                                 "more is reported as not converged, a result in itself)")
    relaxation: float = setting(1.0, low=0.0, high=1.0, low_open=True,
                                doc="under-relaxation of the feedback variables")


def as_vector(value) -> np.ndarray | None:
    """A numeric view of a coupling variable for the convergence test (None if not numeric).

    Objects may define ``as_vector()``; ``None`` is the empty vector.
    """
    if value is None:
        return np.zeros(0)
    if hasattr(value, "as_vector"):
        return np.asarray(value.as_vector(), dtype=float).ravel()
    if isinstance(value, (bool, np.bool_)):
        return np.array([float(value)])
    if isinstance(value, (int, float, np.number, np.ndarray, list, tuple)):
        try:
            return np.asarray(value, dtype=float).ravel()
        except (TypeError, ValueError):
            return None
    return None


def change(old, new) -> float:
    """Scaled change between two values of a coupling variable (inf if not comparable)."""
    a, b = as_vector(old), as_vector(new)
    if a is None or b is None:
        return 0.0 if old is new else math.inf
    if a.shape != b.shape:
        return math.inf
    if a.size == 0:
        return 0.0
    with np.errstate(invalid="ignore"):
        scale = np.maximum(np.abs(b), 1.0)
        d = np.abs(b - a) / scale
    d = np.where(np.isnan(a) & np.isnan(b), 0.0, d)
    return float(np.nanmax(np.where(np.isnan(d), np.inf, d)))


def _relax(old, new, w):
    if w == 1.0 or old is None or new is None:
        return new
    a, b = as_vector(old), as_vector(new)
    if a is None or b is None or a.shape != b.shape or hasattr(new, "as_vector") or isinstance(new, (bool, np.bool_)):
        return new
    return (1 - w) * np.asarray(old, dtype=float) + w * np.asarray(new, dtype=float)


def _run(discipline, values, timings):
    """Run one discipline on ``values``, write its outputs back, add its time to ``timings``."""
    t0 = time.perf_counter()
    values.update(discipline(values))
    timings[discipline.name] = timings.get(discipline.name, 0.0) + time.perf_counter() - t0


def solve_group(disciplines, group, graph, values, settings: CouplingSettings, timings: dict):
    """Run one group (a single discipline or a loop) and write its outputs into ``values``.

    Returns ``(converged, iterations, residual)``; a single discipline is converged in 1.
    """
    if len(group) == 1:
        _run(disciplines[group[0]], values, timings)
        return True, 1, 0.0
    position = {k: n for n, k in enumerate(group)}
    # Feedback variables: produced by a discipline that runs at or after the one consuming them.
    feedback = sorted({n for (i, j), names in graph.couplings.items()
                       if i in position and j in position and position[i] >= position[j] for n in names})
    residual = math.inf
    for it in range(1, settings.max_iterations + 1):
        before = {n: values.get(n) for n in feedback}
        for k in group:
            _run(disciplines[k], values, timings)
        for n in feedback:
            values[n] = _relax(before[n], values.get(n), settings.relaxation)
        residual = max((change(before[n], values.get(n)) for n in feedback), default=0.0)
        log.debug("loop %s sweep %d residual %.3g", [disciplines[k].name for k in group], it, residual)
        if residual <= settings.tolerance:
            return True, it, residual
    return False, settings.max_iterations, residual
