"""Drag-profile tracking in the energy domain (the EAGLE bank law), batched.

Working equations from ``reference/eagle.md`` (checked by simulation), generalised to a real
atmosphere (1/H_s = -d ln(rho)/dh from the model) and to a C_D varying with Mach along the
trim line. With e = V^2/2 - mu/r, D the drag acceleration and u = (L/D) cos(sigma):

    D'  = dD/de = sin(gamma)/H_s + 2D/V^2 + 2 g sin(gamma)/V^2 + D x,   x = C_D'/C_D
    D'' = a + b u
    b   = -(cos(gamma)/V^2) (1/H_s + 2g/V^2)
    a   = cos(gamma) (1/H_s + 2g/V^2) [(g - V^2/r) cos(gamma)/(V^2 D) - C_gamma/(V D)]
          + 2D'/V^2 - 4(D + g sin(gamma))/V^4 - 4 g sin(gamma) (D + g sin(gamma))/(D V^4)
          + 4 g sin^2(gamma)/(r D V^2) + D' x + sin^2(gamma) (d^2 ln(rho)/dh^2) / D

(with x = 0 and a constant scale height this is exactly eagle.md's ``a``; the last term is the
variation of the real atmosphere's scale height; the derivative of x is neglected). The command

    u = [D''_ref - a + 2 zeta w (D' - D'_ref) - w^2 (D - D_ref)] / b

puts second-order error dynamics on the drag; ``w`` is set in time units (w_e = w_t / (D V)).
The damping term has a + sign because the energy decreases along the flight (the error
dynamics eps'' - 2 zeta w eps' + w^2 eps = 0 in e are damped in the direction of flight).
|sigma| = arccos(u / (L/D)) within the bank-magnitude limits; the sign is fixed per trajectory
(left / right edges of the footprint, no reversals).

The state integrated is ``(h, theta, phi, V, gamma, psi, t)`` with energy as the independent
variable (dy/de = y_dot / e_dot, e_dot from the full rotating-planet equations).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from surromiss.flight.eom import derivatives, rotation_term
from surromiss.flight.integrate import Event, integrate_batch


@dataclass
class DragReference:
    """Reference drag D(e), D'(e), D''(e) per trajectory on a shared increasing-index energy grid.

    Parameters
    ----------
    energy : ndarray (m,)
        Monotonic energy grid (decreasing from entry to TAEM is fine).
    drag, d1, d2 : ndarray (m, n)
        D, dD/de, d2D/de2 for each of the n trajectories.
    """

    energy: np.ndarray
    drag: np.ndarray
    d1: np.ndarray
    d2: np.ndarray

    def __post_init__(self):
        self.energy = np.asarray(self.energy, dtype=float)
        self._e0 = self.energy[0]
        self._de = (self.energy[-1] - self.energy[0]) / (self.energy.size - 1)
        self._m = self.energy.size

    def at(self, e):
        """``(D, D', D'')`` rows at scalar energy ``e`` (linear in between, clamped)."""
        s = min(max((e - self._e0) / self._de, 0.0), self._m - 1.000001)
        i = int(s)
        w = s - i
        return ((1 - w) * self.drag[i] + w * self.drag[i + 1], (1 - w) * self.d1[i] + w * self.d1[i + 1],
                (1 - w) * self.d2[i] + w * self.d2[i + 1])


@dataclass
class TrackingResult:
    """Batched tracking output; histories are ``(n_stored, n)`` arrays on the energy grid."""

    energy: np.ndarray
    states: np.ndarray  # (n_stored, n, 7)
    drag: np.ndarray
    drag_reference: np.ndarray
    bank: np.ndarray
    final_state: np.ndarray  # (n, 7)
    event: np.ndarray
    event_names: tuple

    @property
    def altitude(self):
        return self.states[..., 0]

    @property
    def longitude(self):
        return self.states[..., 1]

    @property
    def latitude(self):
        return self.states[..., 2]

    @property
    def time(self):
        return self.states[..., 6]


@dataclass(frozen=True)
class TrackingGains:
    """Drag-tracking loop: natural frequency [rad/s] and damping ratio (FE's settings give them)."""

    frequency: float
    damping: float


class DragTracker:
    """Evaluates the EAGLE bank law and the energy-domain equations for a batch.

    Parameters
    ----------
    mass, reference_area : float
    aero : TrimmedAero
    atmosphere : AtmosphereTable
    planet : Planet
    reference : DragReference
    bank_sign : ndarray (n,)
        +1 / -1 per trajectory.
    gains : TrackingGains
    min_bank, max_bank : float
        Bank-magnitude limits [rad].
    fixed_bank : float, optional
        Fly this bank angle instead of the law (open loop; ``reference`` is then unused).
    open_loop_until : float, optional
        Energy above which the bank is held at ``sign * min_bank`` (the common lift-up entry
        descent, where the drag is too small for the law to have authority).
    """

    def __init__(self, mass, reference_area, aero, atmosphere, planet, reference, bank_sign, gains, min_bank, max_bank,
                 fixed_bank=None, open_loop_until=None):
        self.ks = reference_area / mass
        self.aero = aero
        self.atm = atmosphere
        self.planet = planet
        self.ref = reference
        self.sign = np.asarray(bank_sign, dtype=float)
        self.gains = gains
        self.cos_min = np.cos(max_bank)
        self.cos_max = np.cos(min_bank)
        self.fixed_bank = fixed_bank
        self.open_loop_until = open_loop_until
        self.min_bank = min_bank

    def law(self, e, y):
        """``(sigma, L, D, D_ref, D', D'')`` for states ``y`` (n, 7) at energy ``e``."""
        pl = self.planet
        h, phi, V, gam, psi = y[:, 0], y[:, 2], y[:, 3], y[:, 4], y[:, 5]
        r = pl.radius + h
        g = pl.mu / (r * r)
        rho, dln, a_s = self.atm.evaluate(h)
        cl, cd, dcd = self.aero.evaluate(V / a_s)
        q = 0.5 * rho * V * V * self.ks
        D = q * cd
        L = q * cl
        inv_h = -dln
        sg, cg = np.sin(gam), np.cos(gam)
        v2 = V * V
        dv = (D + g * sg) / (D * V)
        x = dcd / cd * dv / a_s
        d1 = sg * inv_h + 2 * D / v2 + 2 * g * sg / v2 + D * x
        c_gam = rotation_term(phi, V, gam, psi, pl, r)
        k = inv_h + 2 * g / v2
        b = -cg / v2 * k
        a = (cg * k * ((g - v2 / r) * cg / (v2 * D) - c_gam / (V * D)) + 2 * d1 / v2
             - 4 * (D + g * sg) / (v2 * v2) - 4 * g * sg * (D + g * sg) / (D * v2 * v2)
             + 4 * g * sg * sg / (r * D * v2) + d1 * x + sg * sg * self.atm.curvature(h) / D)
        if self.fixed_bank is not None:
            return np.full(D.shape, float(self.fixed_bank)), L, D, D, d1, d1
        dref, d1ref, d2ref = self.ref.at(e)
        w = self.gains.frequency / (D * V)
        # energy decreases along the flight: damping enters with a + sign in d/de
        cmd = d2ref + 2 * self.gains.damping * w * (d1 - d1ref) - w * w * (D - dref)
        u = (cmd - a) / b
        cos_s = np.clip(u * cd / cl, self.cos_min, self.cos_max)
        sigma = self.sign * np.arccos(cos_s)
        if self.open_loop_until is not None and e > self.open_loop_until:
            sigma = self.sign * self.min_bank
        return sigma, L, D, dref, d1, d1

    def rates(self, e, y):
        """dy/de for the 7-state (…, t) batch."""
        sigma, L, D, _, _, _ = self.law(e, y)
        rates = derivatives(y[:, 0], y[:, 1], y[:, 2], y[:, 3], y[:, 4], y[:, 5], L, D, sigma, self.planet)
        r = self.planet.radius + y[:, 0]
        e_dot = y[:, 3] * rates[3] + self.planet.mu / (r * r) * rates[0]
        out = np.empty_like(y)
        for i in range(6):
            out[:, i] = rates[i] / e_dot
        out[:, 6] = 1.0 / e_dot
        return out


def track(tracker: DragTracker, y0, e0: float, e1: float, n_steps: int, store_every: int = 1,
          floor_altitude: float = 0.0) -> TrackingResult:
    """Integrate the batch from energy ``e0`` to ``e1`` (RK4, ``n_steps`` uniform steps).

    ``y0`` is ``(n, 6)`` or ``(n, 7)`` (time appended as 0). Trajectories that fall below
    ``floor_altitude`` stop there (event "ground").
    """
    y0 = np.asarray(y0, dtype=float)
    if y0.shape[1] == 6:
        y0 = np.column_stack([y0, np.zeros(y0.shape[0])])
    ev = [Event(lambda e, y: y[:, 0] - floor_altitude, direction=-1, name="ground")]
    res = integrate_batch(tracker.rates, y0, e0, e1, n_steps, events=ev, store_every=store_every)
    m, n = res.y.shape[:2]
    drag = np.empty((m, n))
    dref = np.empty((m, n))
    bank = np.empty((m, n))
    for j in range(m):
        s, _, D, dr, _, _ = tracker.law(res.t[j], res.y[j])
        drag[j], dref[j], bank[j] = D, dr, s
    return TrackingResult(res.t, res.y, drag, dref, bank, res.y_final, res.event, res.event_names)
