"""The schema of mission files: which keys exist, what each one holds.

The three top levels follow the paper's user module (Section III.A): ``system`` (the vehicle
and its subsystems), ``mission`` (entry and final conditions, constraints, environment,
target) and ``configuration`` (the tool, its disciplines and the analysis case). The
configuration tables are generated from the settings dataclasses declared beside the
disciplines (:mod:`surromiss.disciplines.settings`), one per module of
:mod:`surromiss.mission.config`, plus those of the user's disciplines named in
``configuration.mda.replace``; ``surromiss show --settings`` prints them all.
"""

from __future__ import annotations

import importlib
import pkgutil
from dataclasses import dataclass, field
from typing import Any, Mapping

KINDS = ("invariant", "variant", "optimization", "uncertain")


@dataclass(frozen=True)
class Field:
    """One leaf of the schema.

    Parameters
    ----------
    type : {"quantity", "int", "str", "bool", "path", "list"}
        What the value is. Quantities carry a unit unless ``dimension`` is dimensionless.
    dimension : str
        For quantities, a key of :data:`surromiss.mission.units.DIMENSIONS`.
    required : bool
        The key must be present.
    default : Any
        Value when absent (SI for quantities).
    positive : bool
        Quantities must be > 0 (masses, lengths, radii).
    nonnegative : bool
        Quantities must be >= 0.
    limits : tuple
        ``(lower, upper)``, SI: quantities must lie in this closed interval (latitudes, bank angles).
    choices : tuple
        Allowed values for ``str`` fields.
    kinds : tuple
        Parameter kinds allowed (optimization only makes sense for numbers).
    doc : str
        One line shown by ``surromiss show`` and in the docs.
    items : str
        ``"quantity"``: a list whose items are quantities of ``dimension`` (``["30 deg", "40 deg"]``).
    settings : type, optional
        The :class:`~surromiss.disciplines.settings.Settings` class that declares this key
        (configuration sections), which validates it again as a whole (:func:`check_sections`).
    """

    type: str = "quantity"
    dimension: str = "dimensionless"
    required: bool = False
    default: Any = None
    positive: bool = False
    nonnegative: bool = False
    choices: tuple = ()
    kinds: tuple = ("invariant", "variant")
    doc: str = ""
    items: str = ""
    settings: Any = field(default=None, compare=False, repr=False)
    limits: tuple = ()


def Q(dimension="dimensionless", doc="", *, required=False, default=None, positive=False,
      nonnegative=False, optimizable=True, limits=()):
    """A quantity field (the common case)."""
    kinds = KINDS if optimizable else ("invariant", "variant")
    return Field("quantity", dimension, required, default, positive, nonnegative, (), kinds, doc, limits=tuple(limits))


#: a latitude's interval, and a bank-angle magnitude's (rad)
LATITUDE = (-1.5707963267948966, 1.5707963267948966)
BANK = (0.0, 3.141592653589793)

#: pairs of quantities whose first must stay below the second over every value a mission gives them
ORDERED = (("mission.constraints.min_bank", "mission.constraints.max_bank"),
           ("system.aerodynamics.deflection_min", "system.aerodynamics.deflection_max"))


def S(choices=(), doc="", *, required=False, default=None):
    return Field("str", "dimensionless", required, default, False, False, tuple(choices), ("invariant", "variant"), doc)


def I(doc="", *, default=None, positive=True, required=False):  # noqa: E743 - a field constructor
    return Field("int", "dimensionless", required, default, positive, False, (), ("invariant", "variant"), doc)


def B(doc="", *, default=None):
    return Field("bool", "dimensionless", False, default, False, False, (), ("invariant",), doc)


def P(doc="", *, default=None, required=False):
    return Field("path", "dimensionless", required, default, False, False, (), ("invariant",), doc)


def L(doc="", *, default=None):
    return Field("list", "dimensionless", False, default, False, False, (), ("invariant",), doc)


SYSTEM = {
    "vehicle": {
        "name": S(doc="vehicle name", default="vehicle"),
        "category": S(("WRV", "WLB", "LB"), "vehicle category: winged re-entry vehicle, winged lifting body, lifting body", required=True),
        "length": Q("length", "reference length L_ref", required=True, positive=True),
        "diameter": Q("length", "equivalent fuselage diameter Diam", required=True, positive=True),
        "span": Q("length", "wing span b (winged categories)", positive=True),
        "chord": Q("length", "mean aerodynamic chord c (winged categories)", positive=True),
        "nose_radius": Q("length", "stagnation-point nose radius", required=True, positive=True),
        "reference_area": Q("area", "aerodynamic reference area S_ref (computed by GEOM when absent)", positive=True),
        "flap_chord": Q("length", "body-flap chord (default 10 % of L_ref)", positive=True),
    },
    "aerodynamics": {
        "source": S(("tables", "category", "panel"), "tables: a given database; category: the category database; panel: the panel method", default="category"),
        "tables": P("folder with clean.csv and <surface>_increments.csv (relative to the mission file, or 'builtin:horus2b')"),
        "control_surface": S(("bodyflap", "elevon"), "control surface used to trim", default="bodyflap"),
        "deflection_min": Q("angle", "minimum control deflection", default=-0.3490658503988659),
        "deflection_max": Q("angle", "maximum control deflection", default=0.5235987755982988),
        "reference_length": Q("length", "pitch reference length of the tables' Cm (default: system.vehicle.length)", positive=True),
        "interpolation": S(("linear", "smooth"), "interpolation of the tables", default="linear"),
    },
    "mass": {
        "mass": Q("mass", "vehicle mass (fixed vehicle); estimated by GEOM when absent", positive=True),
        "payload": Q("mass", "payload mass", default=0.0, nonnegative=True),
        "tps_unit_mass": Q("areal_density", "TPS mass per unit area", default=14.6, positive=True),
        "max_load_factor": Q("dimensionless", "structural limit load factor for sizing (default: mission limit)", positive=True),
        "max_dynamic_pressure": Q("pressure", "structural sizing dynamic pressure (default: mission limit)", positive=True),
    },
    "cog": {
        "x": Q("length", "x of the centre of gravity from the nose (default 0.52 L_ref)", nonnegative=True),
        "z": Q("length", "z of the centre of gravity", default=0.0),
        "dx": Q("length", "shift Delta X_cog of the centre of gravity", default=0.0),
        "dz": Q("length", "shift Delta Z_cog of the centre of gravity", default=0.0),
        "reference_x": Q("length", "x of the moment reference point of the tables (default: cog.x)", nonnegative=True),
    },
}

MISSION = {
    "entry": {
        "altitude": Q("length", "entry-interface altitude", required=True, positive=True),
        "velocity": Q("velocity", "Earth-relative entry velocity", required=True, positive=True),
        "flight_path_angle": Q("angle", "entry flight-path angle (computed by EC when absent)"),
        "latitude": Q("angle", "entry latitude", default=0.0, limits=LATITUDE),
        "longitude": Q("angle", "entry longitude", default=0.0),
        "heading": Q("angle", "entry heading from north (45 deg: the paper's HORUS-2B corridor and footprint "
                     "analyses, Fig. 10; Table 11's crossrange case sets 90 deg)", default=0.7853981633974483),
    },
    "final": {
        "altitude": Q("length", "TAEM-interface altitude", required=True, positive=True),
        "velocity": Q("velocity", "TAEM-interface velocity", required=True, positive=True),
        "longitude": Q("angle", "final longitude (trajectory optimisation)"),
    },
    "constraints": {
        "max_dynamic_pressure": Q("pressure", "maximum dynamic pressure", required=True, positive=True),
        "max_heat_flux": Q("heat_flux", "maximum stagnation-point heat flux", required=True, positive=True),
        "max_load_factor": Q("dimensionless", "maximum load factor (g)", required=True, positive=True),
        "min_bank": Q("angle", "minimum bank-angle magnitude (1 deg: the paper's Table 11 and the HORUS-2B "
                      "example)", default=0.017453292519943295, nonnegative=True, limits=BANK),
        "max_bank": Q("angle", "maximum bank-angle magnitude", default=1.5707963267948966, positive=True,
                      limits=BANK),
        "max_bank_rate": Q("angular_rate", "maximum bank rate", default=0.08726646259971647, positive=True),
    },
    "environment": {
        "atmosphere": S(("us76", "us76_smooth", "exponential"), "atmosphere model", default="us76"),
        "planet_radius": Q("length", "planet radius", default=6371e3, positive=True, optimizable=False),
        "mu": Q("dimensionless", "gravitational parameter [m^3/s^2]", default=3.986004418e14, positive=True, optimizable=False),
        "rotation_rate": Q("angular_rate", "planet rotation rate", default=7.2921159e-5, nonnegative=True, optimizable=False),
        "scale_height": Q("length", "scale height of the exponential atmosphere", default=7200.0, positive=True),
        "surface_density": Q("density", "surface density of the exponential atmosphere", default=1.225, positive=True),
    },
    "target": {
        "latitude": Q("angle", "target latitude", limits=LATITUDE),
        "longitude": Q("angle", "target longitude"),
        "semi_major": Q("length", "semi-major axis of the target uncertainty ellipse", default=0.0, nonnegative=True),
        "semi_minor": Q("length", "semi-minor axis of the target uncertainty ellipse", default=0.0, nonnegative=True),
        "orientation": Q("angle", "orientation of the ellipse's major axis from north", default=0.0),
    },
}

CONFIGURATION_TOP = {
    "case": S(("PMD", "MS"), "application case: preliminary mission design or missionised solution", default="PMD"),
}


def settings_classes(raw: Mapping | None = None) -> dict:
    """``{section: Settings class}``: the built-in sections, then the user disciplines' of ``raw``.

    The built-in ones come from the ``SETTINGS`` of each module of :mod:`surromiss.mission.config`;
    a discipline named in ``configuration.mda.replace`` of the (parsed, not yet validated) mission
    ``raw`` adds its ``Settings`` (or replaces the section of the same name).
    """
    import surromiss.mission.config as pkg

    found = {}
    for info in sorted(pkgutil.iter_modules(pkg.__path__), key=lambda m: m.name):
        module = importlib.import_module(f"{pkg.__name__}.{info.name}")
        found[module.SETTINGS.section] = module.SETTINGS
    for cls in user_disciplines(raw):
        if getattr(cls, "Settings", None) is not None:
            found[cls.Settings.section] = cls.Settings
    return found


def user_disciplines(raw: Mapping | None) -> list:
    """The classes named by ``configuration.mda.replace`` in a raw mission: plugins loaded with
    ``--plugin FILE`` or installed (:mod:`surromiss.plugins`); a ConfigError naming those missing."""
    from surromiss.mda.cases import load_discipline_class
    from surromiss.plugins import plugin_names

    names = plugin_names(raw)
    return [load_discipline_class(text, names) for text in names]


def configuration_sections(raw: Mapping | None = None) -> dict:
    """``{section: {key: Field}}`` of every configuration table (generated from the settings classes)."""
    return {section: cls.schema_fields() for section, cls in settings_classes(raw).items()}


def schema(raw: Mapping | None = None) -> dict:
    """The whole schema as a nested dict of :class:`Field` leaves (with the user disciplines of ``raw``)."""
    configuration = dict(CONFIGURATION_TOP)
    configuration.update(configuration_sections(raw))
    return {"system": SYSTEM, "mission": MISSION, "configuration": configuration}


def check_sections(spec) -> None:
    """Validate each configuration section as a whole by its settings class (cross-field checks too).

    Run on every mission case at the nominal design and with each optimization setting at its
    bounds; raises the settings' :class:`~surromiss.errors.ConfigError` (key path, expectation).
    """
    by_section: dict = {}
    for p in spec.parameters.values():
        cls = p.field.settings
        if cls is not None:
            by_section.setdefault(cls, []).append(p)
    for cls, params in by_section.items():
        name = lambda p: p.path.rsplit(".", 1)[1]  # noqa: E731
        for case in range(spec.n_cases):
            values = {name(p): p.value for p in params if p.kind != "variant"}
            values.update({name(p): (p.values[case] if len(p.values) > 1 else p.values[0])
                           for p in params if p.kind == "variant"})
            cls.from_values(values)
            for p in params:
                if p.kind in ("optimization", "uncertain"):
                    cls.from_values({**values, name(p): p.lower})
                    cls.from_values({**values, name(p): p.upper})
