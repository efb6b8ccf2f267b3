"""MDA assembly: discipline graph, DSM, coupling solver, PMD and MS cases."""

from surromiss.mda.assembly import DSM, MDA, MDAResult
from surromiss.mda.coupling import CouplingSettings
from surromiss.mda.figures import declared_figures, declared_flags, figures_of_merit
from surromiss.mda.function import MissionFunction
from surromiss.mda.graph import DisciplineGraph, build_graph


def build_mda(spec, disciplines=None, coupling=None, cache_size=256):
    """The MDA of a mission's application case (PMD or MS); see :mod:`surromiss.mda.cases`."""
    from surromiss.mda.cases import build_mda as _build

    return _build(spec, disciplines=disciplines, coupling=coupling, cache_size=cache_size)


def build_available_mda(spec):
    """``(mda, missing)``: the mission's MDA without the disciplines not installed here."""
    from surromiss.mda.cases import build_available_mda as _build

    return _build(spec)


__all__ = ["DSM", "MDA", "MDAResult", "CouplingSettings", "DisciplineGraph", "MissionFunction",
           "build_available_mda", "build_graph", "build_mda", "declared_figures", "declared_flags",
           "figures_of_merit"]
