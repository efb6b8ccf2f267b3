"""Loading and validating mission files into a :class:`MissionSpec`."""

from __future__ import annotations

import difflib
import hashlib
import json
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

from surromiss.design_space import DesignSpace
from surromiss.errors import ConfigError
from surromiss.mission.schema import ORDERED, Field, check_sections, schema
from surromiss.mission.units import DISPLAY_UNITS, format_quantity, parse_quantity, parse_unit, to_display

_KIND_KEYS = {"variant", "lower", "upper", "value", "distribution", "mean", "sigma", "median"}


@dataclass(frozen=True)
class Parameter:
    """One validated leaf of a mission file (SI values).

    ``kind`` is ``invariant`` (``value``), ``variant`` (``values``, one per mission case),
    ``optimization`` (``lower``, ``upper`` and the nominal ``value``) or ``uncertain``
    (``distribution``, a :class:`~surromiss.uq.distributions.Distribution`; ``value`` its
    nominal, ``lower`` and ``upper`` the support box of a UQ study's surrogates).
    """

    path: str
    kind: str
    field: Field
    value: Any = None
    values: tuple = ()
    lower: float | None = None
    upper: float | None = None
    given: bool = True
    distribution: Any = None

    @property
    def unit(self) -> str:
        return DISPLAY_UNITS[self.field.dimension] if self.field.type == "quantity" else ""

    def describe(self) -> dict:
        """A JSON-able description in display units (degrees for angles)."""
        out = {"path": self.path, "kind": self.kind, "type": self.field.type, "unit": self.unit,
               "doc": self.field.doc, "given": self.given}

        def disp(v):
            if self.field.type == "quantity" and v is not None:
                return to_display(v, self.field.dimension)[0]
            return list(v) if isinstance(v, tuple) else v

        if self.kind == "variant":
            out["values"] = [disp(v) for v in self.values]
        else:
            out["value"] = disp(self.value)
        if self.kind == "optimization":
            out["lower"], out["upper"] = disp(self.lower), disp(self.upper)
        if self.kind == "uncertain":
            out.update(self.distribution.describe(self.factor))
        return out

    @property
    def factor(self) -> float:
        """SI value of one display unit (``pi / 180`` for angles)."""
        return parse_unit(self.unit).factor if self.unit else 1.0


class ConcreteMission(Mapping):
    """A mission with every parameter fixed: ``{path: value}`` in SI (one design, one case)."""

    def __init__(self, values: Mapping[str, Any], base_dir: Path | None = None, name: str = "mission",
                 design: Mapping[str, float] | None = None, case: int = 0):
        self._values = dict(values)
        self.base_dir = base_dir
        self.name = name
        self.design = dict(design or {})
        self.case = case

    def __getitem__(self, key):
        try:
            return self._values[key]
        except KeyError:
            close = difflib.get_close_matches(key, self._values, n=1)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            raise KeyError(f"{key!r} is not a parameter of this mission{hint}") from None

    def __iter__(self):
        return iter(self._values)

    def __len__(self):
        return len(self._values)

    def section(self, prefix: str) -> dict:
        """``section("system.vehicle")`` -> ``{"length": ..., "span": ...}`` (absent keys omitted)."""
        p = prefix.rstrip(".") + "."
        return {k[len(p):]: v for k, v in self._values.items() if k.startswith(p)}

    def to_dict(self) -> dict:
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in sorted(self._values.items())}

    def hash(self) -> str:
        """Content hash of the concrete spec (used to cache MDA evaluations)."""
        text = json.dumps(self.to_dict(), sort_keys=True, default=str, allow_nan=True)
        return hashlib.sha256(text.encode()).hexdigest()[:16]

    def __reduce__(self):
        return (ConcreteMission, (self._values, self.base_dir, self.name, self.design, self.case))


@dataclass
class MissionSpec:
    """A validated mission file.

    Attributes
    ----------
    parameters : dict
        ``{dotted path: Parameter}`` for every leaf, given or defaulted.
    path : Path or None
        The file it came from.
    """

    parameters: dict
    path: Path | None = None
    raw: dict = field(default_factory=dict, repr=False)

    @property
    def name(self) -> str:
        p = self.parameters.get("system.vehicle.name")
        if p is not None and p.given:
            return str(p.value if p.kind != "variant" else p.values[0])
        return self.path.stem if self.path else "mission"

    @property
    def base_dir(self) -> Path | None:
        return self.path.parent if self.path else None

    @property
    def design_space(self) -> DesignSpace:
        """The optimization parameters: SI bounds, declared nominal, display units (degrees for angles)."""
        opt = [p for p in self.parameters.values() if p.kind == "optimization"]
        return DesignSpace(tuple(p.path for p in opt), [p.lower for p in opt], [p.upper for p in opt],
                           nominal=[p.value for p in opt], units=tuple(p.unit for p in opt),
                           factors=[p.factor for p in opt])

    @property
    def uncertain_parameters(self) -> list:
        """The ``uncertain`` parameters, in file order (each with its ``distribution``)."""
        return [p for p in self.parameters.values() if p.kind == "uncertain"]

    @property
    def uncertain_space(self) -> DesignSpace:
        """The support box of the uncertain parameters (SI; see :meth:`Distribution.support`)."""
        unc = self.uncertain_parameters
        return DesignSpace(tuple(p.path for p in unc), [p.lower for p in unc], [p.upper for p in unc],
                           nominal=[p.value for p in unc], units=tuple(p.unit for p in unc),
                           factors=[p.factor for p in unc])

    @property
    def joint_space(self) -> DesignSpace:
        """The optimization parameters, then the uncertain ones: the space of a UQ study's surrogates."""
        a, b = self.design_space, self.uncertain_space
        return DesignSpace(a.names + b.names, a.lower + b.lower, a.upper + b.upper,
                           nominal=tuple(a.nominal()) + tuple(b.nominal()), units=a.units + b.units,
                           factors=a.factors + b.factors)

    @property
    def n_cases(self) -> int:
        lengths = {len(p.values) for p in self.parameters.values() if p.kind == "variant"}
        return max(lengths) if lengths else 1

    @property
    def cases(self) -> list[dict]:
        """One ``{path: value}`` per mission case, for the variant parameters."""
        var = [p for p in self.parameters.values() if p.kind == "variant"]
        return [{p.path: p.values[i] if len(p.values) > 1 else p.values[0] for p in var} for i in range(self.n_cases)]

    def with_design(self, design=None, case: int = 0) -> ConcreteMission:
        """A concrete spec for one design point (``{path: value}`` or a vector) and case.

        ``design`` may also give the values of uncertain parameters (one Monte Carlo sample);
        those it does not give take their nominal value.
        """
        space = self.design_space
        if design is None:
            design = space.as_design(space.nominal())
        elif not isinstance(design, Mapping):
            design = space.as_design(design)
        design = {k: float(v) for k, v in design.items()}
        allowed = space.names + tuple(p.path for p in self.uncertain_parameters)
        unknown = [k for k in design if k not in allowed]
        if unknown:
            raise ConfigError(f"{', '.join(unknown)} not an optimization parameter (nor an uncertain one); expected one of: "
                              f"{', '.join(allowed) or '(none)'}")
        if not 0 <= case < self.n_cases:
            raise ConfigError(f"mission case {case} does not exist; expected 0..{self.n_cases - 1}")
        values, case_values = {}, self.cases[case]
        for path, p in self.parameters.items():
            if p.kind in ("optimization", "uncertain"):
                v = float(design.get(path, p.value))
                if not math.isfinite(v):
                    raise ConfigError(f"design value of {path} is not finite")
            elif p.kind == "variant":
                v = case_values[path]
            else:
                v = p.value
            if v is not None:
                values[path] = v
        return ConcreteMission(values, self.base_dir, self.name, dict(design), case)

    def nominal(self, case: int = 0) -> ConcreteMission:
        return self.with_design(None, case)

    def to_dict(self) -> dict:
        """The validated content, JSON-able, in display units, with kinds (given keys only)."""
        return {p.path: p.describe() for p in sorted(self.parameters.values(), key=lambda q: q.path) if p.given}

    def hash(self) -> str:
        text = json.dumps(self.to_dict(), sort_keys=True, default=str)
        return hashlib.sha256(text.encode()).hexdigest()[:16]

    def describe(self) -> list[dict]:
        return [p.describe() for p in self.parameters.values()]


# ----------------------------------------------------------------------------- loading


def load_mission(path) -> MissionSpec:
    """Read and validate a mission file (TOML). Raises :class:`ConfigError` on bad input."""
    path = Path(path)
    try:
        text = path.read_bytes().decode("utf-8")
    except FileNotFoundError:
        raise ConfigError("file not found", path=path) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f"cannot read the file ({exc.__class__.__name__}: {exc})", path=path) from None
    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"not valid TOML: {exc}", path=path) from None
    except RecursionError:
        raise ConfigError("not a mission file: arrays or tables nested too deeply for the TOML reader",
                          path=path) from None
    try:
        return parse_mission(raw, path=path)
    except ConfigError as exc:
        raise exc.located(path=path) from None


def parse_mission(raw: Mapping, path: Path | None = None) -> MissionSpec:
    """Validate a mission given as nested dicts (the parsed TOML)."""
    params: dict[str, Parameter] = {}
    _walk(raw, schema(raw), "", params)
    spec = MissionSpec(params, Path(path) if path else None, dict(raw))
    _check_cases(spec)
    _check_ordered(spec)
    check_sections(spec)
    return spec


def _span(spec: MissionSpec, path: str):
    """``(smallest, largest)`` SI value the mission gives ``path`` (None when it has none)."""
    p = spec.parameters.get(path)
    if p is None or (p.kind != "variant" and p.value is None):
        return None
    if p.kind == "variant":
        return float(min(p.values)), float(max(p.values))
    if p.kind in ("optimization", "uncertain"):
        return float(p.lower), float(p.upper)
    return float(p.value), float(p.value)


def _check_ordered(spec: MissionSpec) -> None:
    """Each :data:`~surromiss.mission.schema.ORDERED` pair: the first below the second at every value given."""
    for low, high in ORDERED:
        a, b = _span(spec, low), _span(spec, high)
        if a is None or b is None or a[1] < b[0]:
            continue
        dim = spec.parameters[low].field.dimension
        lo_name, hi_name = low.rsplit(".", 1)[1], high.rsplit(".", 1)[1]
        raise ConfigError(f"{lo_name} must stay below {hi_name} ({high}), but it reaches "
                          f"{format_quantity(a[1], dim)} where {hi_name} can be {format_quantity(b[0], dim)}",
                          key=low)


def _walk(node, tree, prefix, out):
    if not isinstance(node, Mapping):
        raise ConfigError(f"expected a table, got {type(node).__name__}", key=prefix.rstrip(".") or None)
    for key in node:
        if key not in tree:
            close = difflib.get_close_matches(key, list(tree), n=1, cutoff=0.6)
            hint = f"; did you mean {close[0]!r}?" if close else f"; valid keys here: {', '.join(sorted(tree))}"
            raise ConfigError(f"unknown key {key!r}{hint}", key=prefix + key)
    for key, sub in tree.items():
        kp = prefix + key
        if isinstance(sub, Field):
            if key in node:
                out[kp] = _parse_leaf(node[key], sub, kp)
            elif sub.required:
                raise ConfigError(f"missing required key ({sub.doc})", key=kp)
            else:
                out[kp] = Parameter(kp, "invariant", sub, sub.default, given=False)
        else:
            _walk(node.get(key, {}), sub, kp + ".", out)


def _parse_scalar(value, fld: Field, key):
    try:
        if fld.type == "quantity":
            v = parse_quantity(value, fld.dimension)
        elif fld.type == "int":
            if isinstance(value, bool) or not isinstance(value, int):
                raise ConfigError(f"expected an integer, got {value!r}")
            v = value
        elif fld.type in ("str", "path"):
            if not isinstance(value, str):
                raise ConfigError(f"expected a string, got {value!r}")
            if fld.choices and value not in fld.choices:
                close = difflib.get_close_matches(value, fld.choices, n=1)
                hint = f" (did you mean {close[0]!r}?)" if close else ""
                raise ConfigError(f"expected one of {', '.join(map(repr, fld.choices))}, got {value!r}{hint}")
            v = value
        elif fld.type == "bool":
            if not isinstance(value, bool):
                raise ConfigError(f"expected true or false, got {value!r}")
            v = value
        elif fld.type == "list":
            if not isinstance(value, list):
                raise ConfigError(f"expected a list, got {value!r}")
            v = tuple(parse_quantity(x, fld.dimension) for x in value) if fld.items == "quantity" else tuple(value)
        else:  # pragma: no cover - schema error
            raise ConfigError(f"unknown field type {fld.type}")
    except ConfigError as exc:
        raise exc.located(key=key) from None
    if fld.type in ("quantity", "int"):
        if fld.positive and not v > 0:
            raise ConfigError(f"must be positive ({fld.doc}), got {value!r}", key=key)
        if fld.nonnegative and not v >= 0:
            raise ConfigError(f"must not be negative ({fld.doc}), got {value!r}", key=key)
        if fld.limits and not fld.limits[0] <= v <= fld.limits[1]:
            raise ConfigError(f"must lie in {_interval(fld)} ({fld.doc}), got {value!r}", key=key)
    return v


def _interval(fld: Field) -> str:
    lo, hi = (format_quantity(b, fld.dimension) for b in fld.limits)
    return f"[{lo}, {hi}]"


def _parse_leaf(value, fld: Field, key) -> Parameter:
    if isinstance(value, Mapping):
        keys = set(value)
        unknown = keys - _KIND_KEYS
        if unknown:
            bad = sorted(unknown)[0]
            close = difflib.get_close_matches(bad, sorted(_KIND_KEYS), n=1)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            raise ConfigError(
                f"unknown key {bad!r}{hint}; a parameter is a value, {{variant = [...]}}, {{lower, upper, value}} "
                "or {distribution, ...}",
                key=f"{key}.{bad}")
        if "variant" in keys:
            if keys != {"variant"}:
                raise ConfigError("a variant parameter has only the key 'variant'", key=key)
            if "variant" not in fld.kinds:
                raise ConfigError("this key cannot be variant", key=key)
            vals = value["variant"]
            if not isinstance(vals, list) or not vals:
                raise ConfigError("expected a non-empty list of values, one per mission case", key=f"{key}.variant")
            parsed = tuple(_parse_scalar(v, fld, f"{key}.variant[{i}]") for i, v in enumerate(vals))
            return Parameter(key, "variant", fld, values=parsed)
        if "distribution" in keys:
            return _parse_uncertain(value, fld, key)
        if "optimization" not in fld.kinds:
            raise ConfigError("this key cannot be an optimization parameter (it is not a number)", key=key)
        for k in ("lower", "upper"):
            if k not in keys:
                raise ConfigError(f"an optimization parameter needs 'lower' and 'upper' (missing {k!r})", key=f"{key}.{k}")
        lo = _parse_scalar(value["lower"], fld, f"{key}.lower")
        hi = _parse_scalar(value["upper"], fld, f"{key}.upper")
        if not lo < hi:
            raise ConfigError(f"lower ({value['lower']}) must be less than upper ({value['upper']})", key=f"{key}.lower")
        nom = _parse_scalar(value["value"], fld, f"{key}.value") if "value" in keys else 0.5 * (lo + hi)
        if not lo <= nom <= hi:
            raise ConfigError(f"nominal value {value['value']} lies outside [{value['lower']}, {value['upper']}]", key=f"{key}.value")
        return Parameter(key, "optimization", fld, value=float(nom), lower=float(lo), upper=float(hi))
    return Parameter(key, "invariant", fld, value=_parse_scalar(value, fld, key))


def _parse_uncertain(value, fld: Field, key) -> Parameter:
    """``{distribution = "normal", mean = "-1.2 deg", sigma = "0.1 deg"}`` -> an ``uncertain`` parameter.

    The parameters are quantities of the field's dimension, except the ``sigma`` of a lognormal
    (the standard deviation of the logarithm, a number).
    """
    from surromiss.uq.distributions import DISTRIBUTIONS, Distribution

    if "uncertain" not in fld.kinds:
        raise ConfigError("this key cannot be an uncertain parameter (it is not a number)", key=key)
    name = value["distribution"]
    if not isinstance(name, str):
        raise ConfigError(f"expected a distribution name ({', '.join(DISTRIBUTIONS)}), got {name!r}",
                          key=f"{key}.distribution")
    extra = sorted(set(value) - {"distribution"} - set(DISTRIBUTIONS.get(name, set(value))))
    if name in DISTRIBUTIONS and extra:
        raise ConfigError(f"a {name} distribution takes {', '.join(DISTRIBUTIONS[name])}, not {extra[0]!r}",
                          key=f"{key}.{extra[0]}")
    si = {}
    for p in set(value) - {"distribution"}:
        if p == "sigma" and name == "lognormal":
            si[p] = _parse_scalar(value[p], Field("quantity", "dimensionless"), f"{key}.{p}")
        else:
            si[p] = float(_parse_scalar(value[p], Field("quantity", fld.dimension), f"{key}.{p}"))
    dist = Distribution(name, key=key, given={p: value[p] for p in si}, **si)
    lo, hi = dist.support()
    for bound, text in ((lo, "lower"), (hi, "upper")):
        if (fld.positive and not bound > 0) or (fld.nonnegative and not bound >= 0):
            raise ConfigError(f"the distribution reaches {text} values that are not allowed ({fld.doc} must be "
                              f"{'positive' if fld.positive else 'non-negative'}); bound it (truncnorm, uniform)",
                              key=key)
        if fld.limits and not fld.limits[0] <= bound <= fld.limits[1]:
            raise ConfigError(f"the distribution reaches {text} values outside {_interval(fld)} ({fld.doc}); "
                              f"bound it (truncnorm, uniform)", key=key)
    return Parameter(key, "uncertain", fld, value=float(dist.nominal), lower=lo, upper=hi, distribution=dist)


def _check_cases(spec: MissionSpec) -> None:
    lengths = {p.path: len(p.values) for p in spec.parameters.values() if p.kind == "variant"}
    sizes = {n for n in lengths.values() if n > 1}
    if len(sizes) > 1:
        detail = ", ".join(f"{k} has {n}" for k, n in lengths.items())
        raise ConfigError(f"variant parameters must list the same number of mission cases (or one): {detail}",
                          key=next(iter(lengths)))
