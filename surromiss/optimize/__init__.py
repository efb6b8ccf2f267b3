"""Optimisation layer: static and dynamic surrogate-based optimisation (NSGA-II on surrogates),
verification on the true function, capability maps and common feasible design spaces.

Generic: the expensive function (the MDA, or ZDT1) is only a callable given to it, evaluated
through any :mod:`surromiss.evaluate` runner. A study composes a problem
(:class:`StudyProblem`), an infill strategy (:class:`Infill`, :class:`StaticInfill`, or one of
the user's on :class:`InfillStrategy`), a :class:`Termination` and a :class:`StudyStorage`.
"""

from surromiss.optimize.dynamic import DynamicStudy
from surromiss.optimize.mapping import (OutputModels, WorstCaseFunction, capability_map, common_feasible_space,
                                        performance_maps)
from surromiss.optimize.static import StaticStudy
from surromiss.optimize.evaluation import Archive, ExpensiveFunction
from surromiss.optimize.history import StudyStorage
from surromiss.optimize.indicators import hypervolume, nondominated_mask
from surromiss.optimize.infill import Infill, InfillStrategy, StaticInfill
from surromiss.optimize.models import FeasibilityModel, study_kriging
from surromiss.optimize.problem import StudyProblem
from surromiss.optimize.problems import ExpensiveProblem, SurrogateProblem, SurrogateSet
from surromiss.optimize.result import StudyResult
from surromiss.optimize.spec import (Constraint, DesignSpace, Objective, ProblemSpec, make_spec,
                                     parse_constraint, parse_objective)
from surromiss.optimize.termination import Termination

__all__ = [
    "Archive", "Constraint", "DesignSpace", "DynamicStudy", "ExpensiveFunction", "ExpensiveProblem",
    "FeasibilityModel", "Infill", "InfillStrategy", "Objective", "ProblemSpec", "StaticInfill", "StudyProblem",
    "StudyResult", "StudyStorage", "Termination", "SurrogateProblem", "SurrogateSet", "hypervolume", "make_spec",
    "nondominated_mask", "study_kriging",
    "parse_constraint", "parse_objective", "StaticStudy", "OutputModels", "capability_map",
    "common_feasible_space", "performance_maps", "run_study", "WorstCaseFunction",
]


def run_study(function, space, objectives, constraints=(), *, static=False, **kw):
    """Run a :class:`StaticStudy` (``static=True``) or a :class:`DynamicStudy`; return its result."""
    cls = StaticStudy if static else DynamicStudy
    return cls(function, space, objectives, constraints, **kw).run()
