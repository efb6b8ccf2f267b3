"""Simplified vehicle geometry per category: planform, wetted and TPS areas, volume.

All lengths in m, areas in m^2, volumes in m^3, angles in rad.

Categories (the paper, Section IV.A-B):

``WRV`` (winged re-entry vehicle, e.g. Space Shuttle, HORUS-2B)
    A fuselage of length ``L_ref`` and diameter ``Diam``: a sphere-cone nose (sharp-cone
    length ``nose_length_ratio * Diam``, spherical tip of the vehicle's nose radius) and a
    cylinder to the base; a trapezoidal wing of span ``b`` and mean geometric chord ``c``
    with a straight (unswept) trailing edge and taper ratio ``lambda``; a vertical tail of
    area ``tail_area_ratio * S_ref``.
``WLB`` (winged lifting body, e.g. X-38, HL-20) and ``LB`` (lifting body, e.g. IXV)
    A power-law lifting body: elliptic cross-sections of width ``W(x) = W_b (x/L)^n`` and
    height ``H(x) = H_b (x/L)^n``, with ``W_b H_b = Diam^2`` (``Diam`` is the equivalent
    diameter of the base section). ``W_b`` is the span ``b`` when given, else ``Diam``
    (round sections). The exponent ``n`` makes the planform area ``W_b L / (n + 1)`` equal
    to ``b c`` when a chord is given (``n = L / c - 1``, clipped to [0.2, 1]); otherwise it
    is the category default. WLB adds fins of area ``tail_area_ratio * S_ref``; LB has none.

**Reference area.** ``S_ref`` is a planform area, as in the paper. For WRV it is the
*theoretical* wing area ``b c`` (the trapezoid continued through the fuselage to the plane
of symmetry, the usual definition of winged vehicles' reference areas; the Shuttle's
249.9 m^2 is of this kind); for WLB and LB it is the body planform. For HORUS-2B the
paper's b/c = 1.7 with b = 13 m gives 99.4 m^2 against its quoted S_ref = 110 m^2 (which
with b = 13 m implies b/c = 1.54): the paper's own numbers disagree by 10 %.

**TPS area** follows HASA: the windward half of the body wetted area plus the wing
planform (``S_btot / 2 + S_ref + S_h``, no horizontal tail here); lifting bodies: half
the body wetted area. **Wetted area** is body + both sides of the exposed wing + both
sides of the fins. Wetted areas exclude the base.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from surromiss.disciplines.geom.settings import GeomSettings

_G = GeomSettings()

CATEGORIES = ("WRV", "WLB", "LB")

#: Default power-law exponent of the lifting-body categories when no chord is given.
#: WLB: 0.37 matches the HL-20 planform (S_ref 26.61 m^2 over 8.61 m x 4.23 m);
#: LB: 0.5 (paraboloid sections, IXV-like).
DEFAULT_BODY_EXPONENT = {"WLB": 0.37, "LB": 0.5}
#: Default vertical-tail / fin area as a fraction of S_ref (Shuttle 413/2690 = 0.15,
#: HORUS-2B winglets ~0.1): WRV 0.12; WLB fins 0.10; LB none.
DEFAULT_TAIL_AREA_RATIO = {"WRV": 0.12, "WLB": 0.10, "LB": 0.0}

_GAUSS_U, _GAUSS_W = np.polynomial.legendre.leggauss(64)
_GAUSS_U = 0.5 * (_GAUSS_U + 1.0)
_GAUSS_W = 0.5 * _GAUSS_W


@dataclass(frozen=True)
class VehicleGeometry:
    """The simplified geometry of one vehicle (SI)."""

    category: str
    length: float
    diameter: float
    span: float
    chord: float
    reference_area: float
    body_wetted_area: float
    body_planform_area: float
    wing_area: float
    wing_exposed_area: float
    taper_ratio: float
    thickness_ratio: float
    half_chord_sweep: float
    tail_area: float
    wetted_area: float
    tps_area: float
    volume: float
    body_exponent: float = math.nan

    @property
    def fineness_ratio(self) -> float:
        """``L_ref / Diam``."""
        return self.length / self.diameter

    @property
    def wing_aspect_ratio(self) -> float:
        """``b / c`` (the paper's wing aspect ratio; equals b^2/S_ref when S_ref = b c)."""
        return self.span / self.chord

    def to_dict(self) -> dict:
        d = asdict(self)
        d["fineness_ratio"] = self.fineness_ratio
        d["wing_aspect_ratio"] = self.wing_aspect_ratio
        return d


# --- closed forms -------------------------------------------------------------------------

def sphere_cone(base_radius, half_angle, nose_radius):
    """Lateral area, volume and length of a sphere-cone (spherical cap + tangent frustum).

    Parameters
    ----------
    base_radius : float
        Radius of the cone's base [m].
    half_angle : float
        Cone half-angle [rad], in (0, pi/2).
    nose_radius : float
        Radius of the spherical tip [m]; at most ``base_radius / cos(half_angle)``.

    Returns
    -------
    area, volume, length : float
        Wetted (lateral, without base) area, enclosed volume and axial length.
    """
    s, c = math.sin(half_angle), math.cos(half_angle)
    h_cap = nose_radius * (1.0 - s)
    r_t = nose_radius * c
    cap_area = 2.0 * math.pi * nose_radius * h_cap
    cap_volume = math.pi * h_cap ** 2 * (3.0 * nose_radius - h_cap) / 3.0
    frustum_length = (base_radius - r_t) / math.tan(half_angle)
    slant = (base_radius - r_t) / s
    frustum_area = math.pi * (r_t + base_radius) * slant
    frustum_volume = math.pi * frustum_length * (r_t ** 2 + r_t * base_radius + base_radius ** 2) / 3.0
    return cap_area + frustum_area, cap_volume + frustum_volume, h_cap + frustum_length


def ellipse_perimeter(a, b):
    """Perimeter of an ellipse of semi-axes ``a``, ``b`` (Ramanujan's second form, < 1e-9 rel. for a/b < 5)."""
    h = ((a - b) / (a + b)) ** 2
    return math.pi * (a + b) * (1.0 + 3.0 * h / (10.0 + math.sqrt(4.0 - 3.0 * h)))


def power_law_body(length, width, height, exponent):
    """Wetted area, planform area and volume of an elliptic power-law body.

    Sections are ellipses of semi-axes ``(width/2, height/2) * (x/L)^n``.
    Planform ``W L / (n + 1)``, volume ``pi W H L / (4 (2 n + 1))``; the wetted area
    ``integral P(x) sqrt(1 + r'(x)^2) dx`` (``r`` the equivalent radius) by Gauss-Legendre
    in ``u = (x/L)^n``, where the integrand is smooth.
    """
    n = exponent
    perimeter_base = ellipse_perimeter(width / 2.0, height / 2.0)
    r_base = 0.5 * math.sqrt(width * height)
    u = _GAUSS_U
    slope = r_base * n * u ** ((n - 1.0) / n) / length
    integrand = perimeter_base * u * np.sqrt(1.0 + slope ** 2) * (length / n) * u ** (1.0 / n - 1.0)
    wetted = float(np.sum(_GAUSS_W * integrand))
    planform = width * length / (n + 1.0)
    volume = math.pi * width * height * length / (4.0 * (2.0 * n + 1.0))
    return wetted, planform, volume


def trapezoid_wing(span, chord, taper_ratio, body_width):
    """Root chord, exposed area and half-chord sweep of a straight-trailing-edge trapezoid.

    The theoretical area is ``span * chord`` (``chord`` the mean geometric chord); the
    exposed area removes the strip ``|y| < body_width / 2``.
    """
    area = span * chord
    c_root = 2.0 * chord / (1.0 + taper_ratio)
    c_tip = taper_ratio * c_root
    half = 0.5 * span
    y = min(0.5 * body_width, half)
    c_y = c_root - (c_root - c_tip) * y / half
    inner = 2.0 * y * 0.5 * (c_root + c_y)
    sweep = math.atan((c_root - c_tip) / span)
    return c_root, max(area - inner, 0.0), sweep


# --- per category -------------------------------------------------------------------------

def vehicle_geometry(category, length, diameter, span=None, chord=None, *, nose_radius=None,
                     reference_area=None, taper_ratio=_G.taper_ratio, thickness_ratio=_G.thickness_ratio,
                     nose_length_ratio=_G.nose_length_ratio,
                     tail_area_ratio=None, body_exponent=None):
    """The simplified geometry of a vehicle of the given category (SI inputs, validated by the caller).

    Parameters
    ----------
    category : {"WRV", "WLB", "LB"}
    length, diameter : float
        ``L_ref`` and ``Diam`` [m].
    span, chord : float, optional
        ``b`` and the mean chord ``c`` [m]; required for WRV. For lifting bodies the body
        span and mean planform chord.
    nose_radius : float, optional
        Spherical nose radius of the WRV fuselage [m] (default ``0.1 * Diam``).
    reference_area : float, optional
        A known S_ref [m^2]. For WRV it then replaces ``b c`` (the chord becomes
        ``S_ref / b``); for lifting bodies it sets the planform (and so ``n``).
    taper_ratio, thickness_ratio : float
        Wing taper ratio and thickness-to-chord ratio (WRV).
    nose_length_ratio : float
        Sharp-cone nose length over ``Diam`` (WRV).
    tail_area_ratio : float, optional
        Vertical tail / fin area over S_ref (default per category,
        :data:`DEFAULT_TAIL_AREA_RATIO`).
    body_exponent : float, optional
        Power-law exponent of lifting bodies (default: from the chord, else
        :data:`DEFAULT_BODY_EXPONENT`).
    """
    if tail_area_ratio is None:
        tail_area_ratio = DEFAULT_TAIL_AREA_RATIO[category]
    if category == "WRV":
        return _winged(length, diameter, span, chord, nose_radius, reference_area, taper_ratio,
                       thickness_ratio, nose_length_ratio, tail_area_ratio)
    return _lifting_body(category, length, diameter, span, chord, reference_area, tail_area_ratio, body_exponent)


def _winged(length, diameter, span, chord, nose_radius, reference_area, taper_ratio, thickness_ratio,
            nose_length_ratio, tail_area_ratio):
    if reference_area is not None:
        chord = reference_area / span
    radius = 0.5 * diameter
    sharp_length = nose_length_ratio * diameter
    half_angle = math.atan(radius / sharp_length)
    r_nose = 0.1 * diameter if nose_radius is None else nose_radius
    r_nose = min(r_nose, radius / math.cos(half_angle))
    nose_area, nose_volume, nose_length = sphere_cone(radius, half_angle, r_nose)
    if nose_length >= length:
        raise ValueError(f"the WRV nose ({nose_length:.3g} m) is longer than the vehicle ({length:.3g} m)")
    cylinder = length - nose_length
    body_wetted = nose_area + 2.0 * math.pi * radius * cylinder
    body_volume = nose_volume + math.pi * radius ** 2 * cylinder
    # planform of the sphere-cone nose: a triangle-ish outline; integrate the radius
    body_planform = _sphere_cone_planform(radius, half_angle, r_nose) + diameter * cylinder
    wing_area = span * chord
    _, exposed, sweep = trapezoid_wing(span, chord, taper_ratio, diameter)
    wing_volume = 0.6 * thickness_ratio * exposed * chord  # thin-section volume, ~5 % of the body's
    tail = tail_area_ratio * wing_area
    wetted = body_wetted + 2.0 * exposed * (1.0 + 0.2 * thickness_ratio) + 2.0 * tail
    tps = 0.5 * body_wetted + wing_area
    return VehicleGeometry("WRV", length, diameter, span, chord, wing_area, body_wetted, body_planform,
                           wing_area, exposed, taper_ratio, thickness_ratio, sweep, tail, wetted, tps,
                           body_volume + wing_volume)


def _sphere_cone_planform(radius, half_angle, nose_radius):
    """Planform (projected) area of a sphere-cone: circular segment of the cap + trapezoid of the frustum."""
    s, c = math.sin(half_angle), math.cos(half_angle)
    cap = nose_radius ** 2 * (math.pi / 2.0 - half_angle) - nose_radius ** 2 * s * c
    r_t = nose_radius * c
    frustum_length = (radius - r_t) / math.tan(half_angle)
    return cap + frustum_length * (r_t + radius)


def _lifting_body(category, length, diameter, span, chord, reference_area, tail_area_ratio, body_exponent):
    width = diameter if span is None else span
    height = diameter ** 2 / width
    if body_exponent is None:
        planform_target = reference_area
        if planform_target is None and chord is not None:
            planform_target = width * chord
        if planform_target is not None:
            body_exponent = min(max(width * length / planform_target - 1.0, 0.2), 1.0)
        else:
            body_exponent = DEFAULT_BODY_EXPONENT[category]
    wetted_body, planform, volume = power_law_body(length, width, height, body_exponent)
    s_ref = planform
    tail = tail_area_ratio * s_ref
    return VehicleGeometry(category, length, diameter, width, s_ref / width, s_ref, wetted_body, planform,
                           0.0, 0.0, math.nan, math.nan, math.nan, tail, wetted_body + 2.0 * tail,
                           0.5 * wetted_body, volume, body_exponent)
