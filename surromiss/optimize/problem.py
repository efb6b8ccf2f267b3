"""The problem a study solves: the expensive function, its design space and what to optimise."""

from __future__ import annotations

from surromiss.errors import ConfigError
from surromiss.optimize.evaluation import ExpensiveFunction
from surromiss.optimize.spec import DesignSpace, ProblemSpec, make_spec


class StudyProblem:
    """Function + design space + objectives and constraints (pymoo's *problem*, for a study).

    Parameters
    ----------
    function : callable
        The expensive function: ``f(x) -> dict`` (element-wise, through the study's runner) or
        ``f(X) -> dict of arrays`` with ``vectorized=True``.
    space : DesignSpace, {name: (lower, upper)} or (lower, upper)
    objectives : list of str or ProblemSpec
        E.g. ``["minimize dry_mass", "maximize footprint_area"]``.
    constraints : list of str
        E.g. ``["corridor_min_width >= 0", "trimmable"]`` (ignored when ``objectives`` is a spec).
    vectorized, as_dict : bool, default False
        How the function is called (see :class:`~surromiss.optimize.ExpensiveFunction`).
    """

    def __init__(self, function, space, objectives, constraints=(), *, vectorized=False, as_dict=False):
        if not callable(function):
            raise ConfigError(f"the expensive function must be callable, got {type(function).__name__}.")
        self.function = function
        self.space = DesignSpace.coerce(space)
        self.spec = objectives if isinstance(objectives, ProblemSpec) else make_spec(objectives, constraints)
        self.vectorized, self.as_dict = bool(vectorized), bool(as_dict)

    @property
    def n_var(self) -> int:
        return self.space.n_var

    @property
    def n_obj(self) -> int:
        return self.spec.n_obj

    def expensive(self, runner=None) -> ExpensiveFunction:
        """The function as evaluated through ``runner`` (any :mod:`surromiss.evaluate` runner)."""
        return ExpensiveFunction(self.function, self.space, vectorized=self.vectorized, as_dict=self.as_dict,
                                 runner=runner)
