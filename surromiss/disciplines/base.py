"""The discipline contract: declared inputs and outputs, a pure ``compute``.

A discipline is a small class whose class attributes ``inputs`` and ``outputs`` declare
:class:`Variable` s (name, unit, shape, description). ``compute(inputs) -> outputs`` is a
pure function of its inputs and of the settings given at construction (the paper's
configuration parameters C_j). The MDA and the DSM are built from these declarations.

Variable names are shared across disciplines: an output of one discipline with the same
name as an input of another is a coupling variable (the paper's X_ij). Inputs that no
discipline produces come from the mission (its parameters, by dotted path, e.g.
``system.vehicle.length``) — those are the paper's P_j / X_j.

Outputs also declare what the MDA's flat record holds: ``figure=True`` makes a scalar output a
figure of merit (a float column of the DOE, an objective or constraint of a study), and
``flag=Flag(...)`` makes it a feasibility flag (``flag.<name>`` in the record, with a reason).
"""

from __future__ import annotations

import dataclasses
import functools
import logging
import time
from dataclasses import dataclass
from typing import Any, ClassVar, Mapping

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class Flag:
    """A feasibility flag raised from a declared output ("infeasible is an outcome").

    Parameters
    ----------
    name : str
        Record key ``flag.<name>`` (e.g. ``untrimmable``).
    when : bool
        The output's truth value that raises the flag: ``False`` for "ok"-type outputs
        (``trimmed_ok``), ``True`` for "failed"-type ones.
    reason : str
        Name of an output of the same discipline holding why (used when not empty).
    message : str
        The reason otherwise; ``{output}`` fields are filled from the discipline's outputs.
    """

    name: str
    when: bool = False
    reason: str = ""
    message: str = ""

    def __post_init__(self):
        if not (isinstance(self.name, str) and self.name.isidentifier()):
            raise ValueError(f"The 'name' parameter of Flag must be an identifier, got {self.name!r}.")
        if not isinstance(self.when, bool):
            raise ValueError(f"The 'when' parameter of Flag must be a bool, got {self.when!r}.")

    def raised(self, values: Mapping[str, Any], output: str) -> bool:
        """The flag is up: ``output`` was computed and its truth value is :attr:`when`."""
        return output in values and bool(values[output]) is self.when

    def text(self, values: Mapping[str, Any]) -> str:
        """Why the flag is up."""
        if self.reason and values.get(self.reason):
            return str(values[self.reason])
        try:
            return self.message.format_map(values)
        except (KeyError, IndexError, ValueError):
            return self.message


@dataclass(frozen=True)
class Variable:
    """A declared input or output.

    Parameters
    ----------
    name : str
        Shared name (coupling variables) or a mission parameter path.
    unit : str
        SI unit, ``-`` for dimensionless, ``object`` for structured data (e.g. a database).
    shape : tuple
        ``()`` for scalars; names of dimensions for arrays, e.g. ``("n_energy",)``.
    description : str
        One line.
    optional : bool
        An input the discipline can do without (``compute`` receives ``None``).
    figure : bool
        An output that is a figure of merit: recorded by the MDA as a float (NaN when not
        computed), a DOE column, a possible objective or constraint. Scalars only.
    flag : Flag, optional
        An output that raises a feasibility flag (see :class:`Flag`).
    """

    name: str
    unit: str = "-"
    shape: tuple = ()
    description: str = ""
    optional: bool = False
    figure: bool = False
    flag: Flag | None = None

    def __post_init__(self):
        if self.figure and self.shape != ():
            raise ValueError(f"Variable {self.name!r}: a figure of merit must be a scalar (shape ()), "
                             f"got shape {self.shape!r}.")
        if self.flag is not None and not isinstance(self.flag, Flag):
            raise ValueError(f"Variable {self.name!r}: 'flag' must be a Flag, got {self.flag!r}.")


class Discipline:
    """Base class of the MDA's disciplines.

    Subclasses set ``name``, ``inputs``, ``outputs`` and implement :meth:`compute`. A
    discipline with settings sets ``Settings`` to its
    :class:`~surromiss.disciplines.settings.Settings` dataclass: its keys
    ``configuration.<section>.<name>`` are added to ``inputs`` (a DOE may vary them), the
    constructor takes them as keywords (``FQA(n_alpha=31)``, or ``settings=FQASettings(...)``)
    and ``compute`` reads :meth:`settings_for` (the inputs' values over the constructor's).
    """

    name: ClassVar[str] = "discipline"
    inputs: ClassVar[tuple[Variable, ...]] = ()
    outputs: ClassVar[tuple[Variable, ...]] = ()
    Settings: ClassVar[type | None] = None

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        if cls.Settings is not None:
            have = {v.name for v in cls.inputs}
            cls.inputs = tuple(cls.inputs) + tuple(v for v in cls.Settings.input_variables() if v.name not in have)

    def __init__(self, settings=None, **overrides):
        if self.Settings is None:
            if settings is not None or overrides:
                raise TypeError(f"{type(self).__name__} has no settings, got {settings or overrides!r}")
            return
        base = self.Settings() if settings is None else settings
        if not isinstance(base, self.Settings):
            raise TypeError(f"settings of {type(self).__name__} must be a {self.Settings.__name__}, "
                            f"got {type(base).__name__}")
        unknown = sorted(set(overrides) - set(self.Settings.declarations()))
        if unknown:
            raise TypeError(f"{type(self).__name__} has no setting {unknown[0]!r}; its settings are "
                            f"{', '.join(self.Settings.declarations())}")
        self.settings = dataclasses.replace(base, **overrides) if overrides else base

    def settings_for(self, inputs: Mapping[str, Any]):
        """The validated settings of one evaluation: ``inputs``' ``configuration.<section>.*`` over ``self.settings``."""
        return self.Settings.from_inputs(inputs, self.settings)

    @staticmethod
    def parameter(inputs: Mapping[str, Any], path: str):
        """A mission parameter from ``inputs``, else its default declared in the mission schema."""
        value = inputs.get(path)
        return schema_default(path) if value is None else value

    def compute(self, inputs: Mapping[str, Any]) -> dict[str, Any]:  # pragma: no cover - interface
        raise NotImplementedError

    @classmethod
    def input_names(cls) -> tuple[str, ...]:
        return tuple(v.name for v in cls.inputs)

    @classmethod
    def output_names(cls) -> tuple[str, ...]:
        return tuple(v.name for v in cls.outputs)

    def __call__(self, inputs: Mapping[str, Any]) -> dict[str, Any]:
        """Check the declared inputs are there, run ``compute``, check the declared outputs."""
        missing = [v.name for v in self.inputs if not v.optional and inputs.get(v.name) is None]
        if missing:
            raise KeyError(f"{self.name}: missing inputs {', '.join(missing)}")
        args = {v.name: inputs.get(v.name) for v in self.inputs}
        t0 = time.perf_counter()
        out = self.compute(args)
        elapsed = time.perf_counter() - t0
        absent = [v.name for v in self.outputs if v.name not in out]
        if absent:
            raise RuntimeError(f"{self.name}.compute did not return its declared outputs {', '.join(absent)}")
        log.debug("%s computed in %.3f s", self.name, elapsed)
        return {v.name: out[v.name] for v in self.outputs}

    def __repr__(self) -> str:
        return f"{type(self).__name__}()"


@functools.lru_cache(maxsize=None)
def schema_default(path: str):
    """The default declared for a mission parameter (``None`` when it has none)."""
    from surromiss.mission.schema import Field, schema

    node = schema()
    for part in path.split("."):
        if not isinstance(node, dict) or part not in node:
            raise KeyError(f"{path!r} is not a parameter of the mission schema")
        node = node[part]
    if not isinstance(node, Field):
        raise KeyError(f"{path!r} is a table of the mission schema, not a parameter")
    return node.default
