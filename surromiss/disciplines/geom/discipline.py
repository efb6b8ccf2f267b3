"""The GEOM discipline of the MDA: mission parameters in, geometry and mass out."""

from __future__ import annotations

from typing import Any, Mapping

from surromiss.disciplines.base import Discipline, Variable
from surromiss.disciplines.geom.estimate import estimate_mass
from surromiss.disciplines.geom.settings import GeomSettings

_V, _M = "system.vehicle.", "system.mass."


class GeometryMass(Discipline):
    """Geometry and mass estimation (the paper's GEOM, Section IV.A, Table 3).

    Inputs are mission parameters (dotted paths); the sizing load factor and dynamic
    pressure default to ``mission.constraints.*`` when ``system.mass.*`` leaves them out.
    When the mission gives ``system.vehicle.reference_area`` or ``system.mass.mass``, those
    are the outputs (a fixed vehicle) and the estimate still provides the areas, volume and
    the breakdown (which then need not add up to the given mass).

    Outputs: ``reference_area`` (planform, see :mod:`~surromiss.disciplines.geom.shapes`),
    ``wetted_area``, ``tps_area``, ``volume``, ``mass`` (Eq. 1, payload included),
    ``dry_mass`` (``mass - payload``), ``mass_breakdown`` (Eq. 1 components),
    ``aerodynamic_density`` (``mass / volume``), ``fineness_ratio`` (``L_ref / Diam``) and
    ``wing_aspect_ratio`` (``b / c``).
    """

    name = "GEOM"
    Settings = GeomSettings
    inputs = (
        Variable(_V + "category", "-", description="WRV, WLB or LB"),
        Variable(_V + "length", "m", description="reference length L_ref"),
        Variable(_V + "diameter", "m", description="equivalent fuselage diameter Diam"),
        Variable(_V + "span", "m", description="wing span b", optional=True),
        Variable(_V + "chord", "m", description="mean chord c", optional=True),
        Variable(_V + "nose_radius", "m", description="nose radius", optional=True),
        Variable(_V + "reference_area", "m^2", description="given S_ref (fixed vehicle)", optional=True),
        Variable(_M + "mass", "kg", description="given vehicle mass (fixed vehicle)", optional=True),
        Variable(_M + "payload", "kg", description="payload mass", optional=True),
        Variable(_M + "tps_unit_mass", "kg/m^2", description="TPS mass per unit area", optional=True),
        Variable(_M + "max_load_factor", "-", description="structural limit load factor", optional=True),
        Variable(_M + "max_dynamic_pressure", "Pa", description="structural sizing dynamic pressure", optional=True),
        Variable("mission.constraints.max_load_factor", "-", description="mission load-factor limit", optional=True),
        Variable("mission.constraints.max_dynamic_pressure", "Pa", description="mission q limit", optional=True),
    )
    outputs = (
        Variable("reference_area", "m^2", description="reference (planform) surface S_ref", figure=True),
        Variable("wetted_area", "m^2", description="wetted area (body, exposed wing, fins)"),
        Variable("tps_area", "m^2", description="area covered by TPS (HASA)"),
        Variable("volume", "m^3", description="enclosed volume"),
        Variable("mass", "kg", description="vehicle mass, Eq. 1 (payload included)", figure=True),
        Variable("dry_mass", "kg", description="dry mass: mass without payload (Eq. 1)", figure=True),
        Variable("mass_breakdown", "object", description="{component: kg}, Eq. 1"),
        Variable("aerodynamic_density", "kg/m^3", description="aerodynamic density AD = mass / volume", figure=True),
        Variable("fineness_ratio", "-", description="L_ref / Diam"),
        Variable("wing_aspect_ratio", "-", description="b / c"),
    )

    #: settings named differently by :func:`estimate_mass`
    _RENAMED = {"engine_thrust": "thrust"}

    def compute(self, inputs: Mapping[str, Any]) -> dict[str, Any]:
        get = inputs.get

        def first(*names, default=None):
            for n in names:
                if get(n) is not None:
                    return get(n)
            return default

        cfg = self.settings_for(inputs)
        kwargs = {self._RENAMED.get(k, k): v for k, v in vars(cfg).items() if v is not None}
        for key in ("payload", "tps_unit_mass"):
            if get(_M + key) is not None:
                kwargs[key] = get(_M + key)
        load = first(_M + "max_load_factor", "mission.constraints.max_load_factor")
        q_max = first(_M + "max_dynamic_pressure", "mission.constraints.max_dynamic_pressure")
        if load is not None:
            kwargs["max_load_factor"] = load
        if q_max is not None:
            kwargs["max_dynamic_pressure"] = q_max
        est = estimate_mass(get(_V + "category"), get(_V + "length"), get(_V + "diameter"), get(_V + "span"),
                            get(_V + "chord"), nose_radius=get(_V + "nose_radius"),
                            reference_area=get(_V + "reference_area"), **kwargs)
        g = est.geometry
        payload = est.breakdown["payload"]
        mass = est.mass if get(_M + "mass") is None else float(get(_M + "mass"))
        span, chord = get(_V + "span"), get(_V + "chord")
        aspect = span / chord if span is not None and chord is not None else g.wing_aspect_ratio
        return {
            "reference_area": g.reference_area,
            "wetted_area": g.wetted_area,
            "tps_area": g.tps_area,
            "volume": g.volume,
            "mass": mass,
            "dry_mass": mass - payload,
            "mass_breakdown": dict(est.breakdown),
            "aerodynamic_density": mass / g.volume,
            "fineness_ratio": g.fineness_ratio,
            "wing_aspect_ratio": aspect,
        }
