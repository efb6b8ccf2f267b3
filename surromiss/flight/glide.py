"""The flight-path-angle-tracking glide: the alternative lower bound of the corridor (Eqs. 10-11).

The bank is scheduled so that the flight-path angle follows a reference with first-order
dynamics, which accounts for the planet rotation and damps the phugoid. From the FPA equation
in energy (reference/eagle.md), gamma' = -[D u + (V^2/r - g) cos(gamma)] / (V^2 D) - C_gamma/(V D)
with u = (L/D) cos(sigma), requiring gamma' = G gives the corrected Eq. (11):

    u = (g - V^2/r) cos(gamma) / D - V^2 G - V C_gamma / D.

Eq. (10) (as corrected in DESIGN.md) reads (gamma_ref' - gamma') + K (gamma_ref - gamma) = 0
with the prime taken along the flight; the energy *decreases* along the flight, so in d/de the
stable law is G = gamma_ref' - K (gamma_ref - gamma) for K > 0 [1/(J/kg)]. The reference FPA is
constant here (gamma_ref' = 0). The trajectory is integrated in time (RK4, one trajectory)
from the entry state to the TAEM energy; its drag D(E) is the lower bound.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from surromiss.flight.eom import derivatives, rotation_term
from surromiss.flight.integrate import Event, integrate_batch


@dataclass
class GlideResult:
    """Drag, altitude and speed along the tracking glide (entry first)."""

    energy: np.ndarray
    drag: np.ndarray
    altitude: np.ndarray
    velocity: np.ndarray
    fpa: np.ndarray
    bank: np.ndarray
    reached: bool

    def on_levels(self, levels, independent):
        """``(drag, altitude, velocity)`` interpolated on corridor levels (NaN outside the flight)."""
        x = self.energy if independent == "energy" else self.velocity
        order = np.argsort(x)
        xs = x[order]
        lv = np.asarray(levels, dtype=float)

        def f(y):
            out = np.interp(lv, xs, y[order])
            return np.where((lv < xs[0]) | (lv > xs[-1]), np.nan, out)

        return f(self.drag), f(self.altitude), f(self.velocity)


def fpa_tracking_glide(*, vehicle, aero, atmosphere, planet, final_energy, entry_altitude, entry_velocity, entry_fpa,
                       latitude, longitude, heading, gain, reference_fpa, dt=2.0, max_time=5000.0) -> GlideResult:
    """Fly the FPA-tracking glide (bank >= 0, lift up to full) from the entry to ``final_energy``.

    ``aero`` is a :class:`~surromiss.flight.tables.TrimmedAero`, ``atmosphere`` an
    :class:`~surromiss.flight.tables.AtmosphereTable`; ``gain`` is K_gamma [1/(J/kg)]. The entry
    point and the gains have no default here: they are the mission's and EC's settings
    (``mission.entry.*``, ``configuration.corridor.fpa_gain`` / ``fpa_reference``).
    ``max_time`` [s] only caps the integration (the glide ends at ``final_energy``).
    """
    if not gain > 0:
        raise ValueError(f"The 'gain' parameter of fpa_tracking_glide must be > 0, got {gain!r}.")
    ks = vehicle.reference_area / vehicle.mass

    def law(y):
        h, phi, V, gam, psi = y[:, 0], y[:, 2], y[:, 3], y[:, 4], y[:, 5]
        r = planet.radius + h
        g = planet.mu / (r * r)
        rho, _, a = atmosphere.evaluate(h)
        cl, cd, _ = aero.evaluate(V / a)
        q = 0.5 * rho * V * V * ks
        L, D = q * cl, q * cd
        G = -gain * (reference_fpa - gam)
        u = (g - V * V / r) * np.cos(gam) / D - V * V * G - V * rotation_term(phi, V, gam, psi, planet, r) / D
        sigma = np.arccos(np.clip(u * cd / cl, 0.0, 1.0))
        return sigma, L, D

    def rhs(t, y):
        sigma, L, D = law(y)
        return np.column_stack(derivatives(y[:, 0], y[:, 1], y[:, 2], y[:, 3], y[:, 4], y[:, 5], L, D, sigma, planet))

    y0 = np.array([[entry_altitude, longitude, latitude, entry_velocity, entry_fpa, heading]], dtype=float)
    ev = [Event(lambda t, y: planet.specific_energy(y[:, 0], y[:, 3]) - final_energy, -1, "final_energy"),
          Event(lambda t, y: y[:, 0], -1, "ground")]
    n = int(np.ceil(max_time / dt))
    res = integrate_batch(rhs, y0, 0.0, n * dt, n, events=ev)
    y = res.y[:, 0, :]
    sigma, _, D = law(y)
    e = planet.specific_energy(y[:, 0], y[:, 3])
    return GlideResult(e, D, y[:, 0], y[:, 3], y[:, 4], sigma, bool(res.event[0] == 0))
