"""The design space: names, SI bounds, nominal values and display units of the design variables.

One class serves the mission (:attr:`surromiss.mission.MissionSpec.design_space`), the DOE
(:func:`surromiss.evaluate.run_doe`), the optimisation layer (re-exported as
:class:`surromiss.optimize.DesignSpace`) and the reports. Values are SI inside (radians for
angles); ``units`` name the display unit of each variable and ``factors`` give the SI value of
one display unit (``pi / 180`` for ``deg``), so that :meth:`DesignSpace.to_display` and
:meth:`DesignSpace.from_display` convert at the edges without knowing about physical dimensions.

Examples
--------
>>> import math
>>> s = DesignSpace(("dx", "fpa"), (-0.4, math.radians(-1.8)), (0.4, math.radians(-0.9)),
...                 units=("m", "deg"), factors=(1.0, math.pi / 180))
>>> s.to_display(s.nominal()).round(6).tolist()
[0.0, -1.35]
"""

from __future__ import annotations

import math
from typing import Mapping

import numpy as np

from surromiss.errors import ConfigError

__all__ = ["DesignSpace"]

_KEYS = ("names", "lower", "upper", "nominal", "units", "factors")


def _floats(what, values, n):
    try:
        out = tuple(float(v) for v in np.atleast_1d(np.asarray(values, dtype=float)).ravel())
    except (TypeError, ValueError):
        raise ConfigError(f"The design space's {what} must be numbers, got {values!r}.") from None
    if len(out) != n:
        raise ConfigError(f"The design space needs one {what} value per variable ({n}), got {len(out)}.")
    return out


class DesignSpace:
    """Box of the design variables.

    Parameters
    ----------
    names : sequence of str
        Unique variable names (dotted parameter paths for a mission).
    lower, upper : sequence of float
        SI bounds, finite, ``lower < upper`` for each variable.
    nominal : sequence of float, optional
        The declared nominal design, inside the bounds (default: the centre of the box).
    units : sequence of str, optional
        Display unit of each variable (default ``""``: shown as stored).
    factors : sequence of float, optional
        SI value of one display unit of each variable (default 1; ``pi / 180`` for degrees).

    Notes
    -----
    The space is immutable; a mission without optimization parameters has an empty space
    (``n_var == 0``).
    """

    __slots__ = ("_names", "_lower", "_upper", "_nominal", "_units", "_factors")

    def __init__(self, names, lower, upper, nominal=None, units=None, factors=None):
        if isinstance(names, str):
            raise ConfigError(f"The design space's names must be a sequence of strings, got the string {names!r}.")
        names = tuple(names)
        bad = [n for n in names if not isinstance(n, str) or not n]
        if bad:
            raise ConfigError(f"Design variable names must be non-empty strings, got {bad[0]!r}.")
        if len(set(names)) != len(names):
            dup = sorted({n for n in names if names.count(n) > 1})
            raise ConfigError(f"Design variable names must be unique, got {', '.join(dup)} more than once.")
        n = len(names)
        lo, up = _floats("lower bound", lower, n), _floats("upper bound", upper, n)
        for name, a, b in zip(names, lo, up):
            if not (math.isfinite(a) and math.isfinite(b) and a < b):
                raise ConfigError(f"Design variable {name!r}: bounds must be finite with lower < upper, "
                                  f"got [{a}, {b}].")
        nom = tuple(0.5 * (a + b) for a, b in zip(lo, up)) if nominal is None else _floats("nominal", nominal, n)
        for name, a, b, v in zip(names, lo, up, nom):
            if not (math.isfinite(v) and a <= v <= b):
                raise ConfigError(f"Design variable {name!r}: the nominal value {v} lies outside [{a}, {b}].")
        units = ("",) * n if units is None else tuple(units)
        if len(units) != n or not all(isinstance(u, str) for u in units):
            raise ConfigError(f"The design space needs one unit string per variable ({n}), got {list(units)}.")
        fac = (1.0,) * n if factors is None else _floats("unit factor", factors, n)
        for name, f in zip(names, fac):
            if not (math.isfinite(f) and f > 0):
                raise ConfigError(f"Design variable {name!r}: the unit factor must be a finite number > 0, got {f}.")
        for slot, value in zip(self.__slots__, (names, lo, up, nom, units, fac)):
            object.__setattr__(self, slot, value)

    def __setattr__(self, key, value):
        raise AttributeError("a DesignSpace is immutable")

    def __reduce__(self):
        return (DesignSpace, (self._names, self._lower, self._upper, self._nominal, self._units, self._factors))

    # ---- construction ------------------------------------------------------------------
    @classmethod
    def from_bounds(cls, lower, upper, names=None) -> "DesignSpace":
        """A space from bound arrays; names default to ``x1, x2, ...``."""
        lower, upper = np.atleast_1d(lower).astype(float), np.atleast_1d(upper).astype(float)
        if names is None:
            names = tuple(f"x{i + 1}" for i in range(len(lower)))
        return cls(names, lower, upper)

    @classmethod
    def coerce(cls, space) -> "DesignSpace":
        """A :class:`DesignSpace` as it is, a dict ``{name: (lower, upper)}`` or a pair ``(lower, upper)``."""
        if isinstance(space, cls):
            return space
        if isinstance(space, Mapping):
            try:
                pairs = [tuple(space[k]) for k in space]
                if any(len(p) != 2 for p in pairs):
                    raise ValueError
            except (TypeError, ValueError):
                raise ConfigError("A design space given as a dict must map each name to (lower, upper), "
                                  f"got {dict(space)!r}.") from None
            return cls(tuple(str(k) for k in space), [p[0] for p in pairs], [p[1] for p in pairs])
        try:
            lower, upper = space
        except (TypeError, ValueError):
            raise ConfigError("A design space must be a DesignSpace, a dict {name: (lower, upper)} or a pair "
                              f"(lower, upper) of bound arrays, got {type(space).__name__}.") from None
        return cls.from_bounds(lower, upper)

    @classmethod
    def from_dict(cls, data) -> "DesignSpace":
        """The inverse of :meth:`to_dict` (``nominal``, ``units``, ``factors`` optional)."""
        if not isinstance(data, Mapping):
            raise ConfigError(f"A design space must be a JSON object with names, lower and upper, got {data!r}.")
        unknown = sorted(set(data) - set(_KEYS))
        if unknown:
            raise ConfigError(f"Unknown key(s) {', '.join(unknown)} in a design space; expected {', '.join(_KEYS)}.")
        missing = [k for k in ("names", "lower", "upper") if k not in data]
        if missing:
            raise ConfigError(f"A design space needs {', '.join(missing)}.")
        return cls(data["names"], data["lower"], data["upper"], nominal=data.get("nominal"),
                   units=data.get("units"), factors=data.get("factors"))

    def to_dict(self) -> dict:
        """JSON-able description (SI values); :meth:`from_dict` reads it back."""
        return {"names": list(self._names), "lower": list(self._lower), "upper": list(self._upper),
                "nominal": list(self._nominal), "units": list(self._units), "factors": list(self._factors)}

    # ---- attributes ----------------------------------------------------------------------
    names = property(lambda self: self._names, doc="Variable names (tuple).")
    lower = property(lambda self: self._lower, doc="SI lower bounds (tuple).")
    upper = property(lambda self: self._upper, doc="SI upper bounds (tuple).")
    units = property(lambda self: self._units, doc="Display units (tuple of str).")
    factors = property(lambda self: self._factors, doc="SI value of one display unit (tuple).")

    @property
    def n_var(self) -> int:
        return len(self._names)

    @property
    def xl(self) -> np.ndarray:
        return np.array(self._lower, dtype=float)

    @property
    def xu(self) -> np.ndarray:
        return np.array(self._upper, dtype=float)

    @property
    def bounds(self) -> np.ndarray:
        """``(n_var, 2)`` array of SI bounds (what :func:`surromiss.sampling.sample` takes)."""
        return np.column_stack([self.xl, self.xu]) if self.n_var else np.zeros((0, 2))

    def nominal(self) -> np.ndarray:
        """The nominal design (SI): as declared, else the centre of the box."""
        return np.array(self._nominal, dtype=float)

    # ---- conversions ---------------------------------------------------------------------
    def to_unit(self, X) -> np.ndarray:
        """SI designs -> the unit cube."""
        return (np.asarray(X, dtype=float) - self.xl) / (self.xu - self.xl)

    def from_unit(self, U) -> np.ndarray:
        """Unit cube -> SI designs."""
        return self.xl + np.asarray(U, dtype=float) * (self.xu - self.xl)

    def to_display(self, X) -> np.ndarray:
        """SI designs -> display units (e.g. radians -> degrees)."""
        return np.asarray(X, dtype=float) / np.array(self._factors)

    def from_display(self, X) -> np.ndarray:
        """Display units -> SI designs."""
        return np.asarray(X, dtype=float) * np.array(self._factors)

    def as_design(self, x) -> dict:
        """One design vector (SI) -> ``{name: value}``."""
        x = np.asarray(x, dtype=float).reshape(-1)
        if x.size != self.n_var:
            raise ConfigError(f"A design vector has {x.size} values, expected {self.n_var} "
                              f"({', '.join(self._names) or 'no variable'}).")
        return dict(zip(self._names, map(float, x)))

    def as_vector(self, design: Mapping) -> np.ndarray:
        """``{name: value}`` -> the design vector (SI); every variable must be given."""
        missing = [n for n in self._names if n not in design]
        if missing:
            raise ConfigError(f"The design lacks {', '.join(missing)}.")
        return np.array([float(design[n]) for n in self._names])

    def describe(self) -> list[dict]:
        """One row per variable, in display units: name, lower, upper, nominal, unit."""
        disp = [self.to_display(np.array(v)) for v in (self._lower, self._upper, self._nominal)]
        return [{"name": n, "lower": float(disp[0][i]), "upper": float(disp[1][i]), "nominal": float(disp[2][i]),
                 "unit": self._units[i]} for i, n in enumerate(self._names)]

    # ---- comparisons -----------------------------------------------------------------------
    def _key(self):
        return (self._names, self._lower, self._upper, self._nominal, self._units, self._factors)

    def __eq__(self, other):
        return isinstance(other, DesignSpace) and self._key() == other._key()

    def __hash__(self):
        return hash(self._key())

    def __repr__(self):
        rows = ", ".join(f"{n}=[{a:g}, {b:g}]" for n, a, b in zip(self._names, self._lower, self._upper))
        return f"DesignSpace({rows})"
