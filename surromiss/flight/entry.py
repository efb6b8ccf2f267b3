"""Batched constant-bank entries: skip / limit-violation / feasible classification.

Used by EC for the initial flight-path angle (paper Section IV.D.1, Fig. 9) and for the
ballistic-coefficient x entry-FPA envelope of ballistic entries. Every entry of a sweep is
integrated in one batch (RK4 in time) from the entry interface until the TAEM energy, a
skip (the altitude climbs back above the entry altitude), or the ground.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from surromiss.flight.eom import derivatives
from surromiss.flight.integrate import Event, integrate_batch
from surromiss.flight.loads import HEAT_FLUX_CONSTANT, HEAT_FLUX_EXPONENT

FEASIBLE, SKIP, VIOLATION = 0, 1, 2
"""Classes of :attr:`EntryOutcome.outcome`."""


@dataclass
class EntryOutcome:
    """Result of :func:`propagate_entries` (one value per entry).

    Attributes
    ----------
    skipped : ndarray of bool
        The altitude rose back above the entry altitude.
    max_dynamic_pressure, max_heat_flux, max_load_factor : ndarray
        Path maxima [Pa, W/m^2, g].
    violated : ndarray of bool
        A limit was exceeded (only when limits were given).
    reached : ndarray of bool
        The TAEM energy was reached (not skipped, not stopped by the time limit or the ground).
    outcome : ndarray of int
        :data:`FEASIBLE`, :data:`SKIP` or :data:`VIOLATION` (a violation wins over a skip: a
        steep lift-up entry that exceeds the limits and then climbs out counts as a violation).
    final_state : ndarray (n, 6)
    """

    skipped: np.ndarray
    max_dynamic_pressure: np.ndarray
    max_heat_flux: np.ndarray
    max_load_factor: np.ndarray
    violated: np.ndarray
    reached: np.ndarray
    final_state: np.ndarray

    @property
    def outcome(self) -> np.ndarray:
        return np.where(self.violated, VIOLATION, np.where(self.skipped, SKIP, FEASIBLE))


def propagate_entries(altitude, velocity, fpa, planet, atmosphere, *, aero=None, mass=None, reference_area=None,
                      ballistic_coefficient=None, nose_radius=1.0, limits=None, bank=0.0, latitude, heading,
                      final_energy=None, final_altitude=0.0, dt=2.0, max_time=3000.0):
    """Integrate constant-bank entries in one batch and measure their loads.

    Parameters
    ----------
    altitude, velocity, fpa : array-like (broadcast to n)
        Entry states [m, m/s, rad].
    planet : Planet
    atmosphere : AtmosphereTable
    aero : TrimmedAero, optional
        Lifting entries: CL, CD vs Mach (with ``mass`` and ``reference_area``).
    ballistic_coefficient : array-like, optional
        Ballistic entries instead: beta = m / (CD S) [kg/m^2] per entry, no lift.
    nose_radius : float
        For the heat flux.
    limits : Limits, optional
        Sets :attr:`EntryOutcome.violated`.
    bank : float
        Constant bank angle [rad] (0 = lift up).
    final_energy : float, optional
        Stop at this specific energy (default: at ``final_altitude``).
    dt, max_time : float
        Time step and time limit [s].
    """
    alt, vel, gam = np.broadcast_arrays(np.asarray(altitude, float), np.asarray(velocity, float),
                                        np.asarray(fpa, float))
    if ballistic_coefficient is not None:
        alt, vel, gam, beta = np.broadcast_arrays(alt, vel, gam, np.asarray(ballistic_coefficient, float))
        beta = beta.ravel()
    alt, vel, gam = alt.ravel(), vel.ravel(), gam.ravel()
    n = alt.size
    y0 = np.column_stack([alt, np.zeros(n), np.full(n, latitude), vel, gam, np.full(n, heading)])
    if ballistic_coefficient is None and (aero is None or mass is None or reference_area is None):
        raise ValueError("propagate_entries needs either aero, mass and reference_area, or ballistic_coefficient.")
    ks = None if ballistic_coefficient is not None else reference_area / mass

    def accel(y):
        h, v = y[..., 0], y[..., 3]
        rho, _, a = atmosphere.evaluate(h)
        q = 0.5 * rho * v * v
        if ks is None:
            return 0.0 * q, q / beta, rho, q
        cl, cd, _ = aero.evaluate(v / a)
        return q * ks * cl, q * ks * cd, rho, q

    def rhs(t, y):
        L, D, _, _ = accel(y)
        return np.column_stack(derivatives(y[:, 0], y[:, 1], y[:, 2], y[:, 3], y[:, 4], y[:, 5], L, D, bank, planet))

    h_entry = alt.copy()
    events = [Event(lambda t, y: y[:, 0] - h_entry - 1.0, direction=+1, name="skip"),
              Event(lambda t, y: y[:, 0] - final_altitude, direction=-1, name="ground")]
    if final_energy is not None:
        events.insert(0, Event(lambda t, y: planet.specific_energy(y[:, 0], y[:, 3]) - final_energy,
                               direction=-1, name="final_energy"))
    steps = max(1, int(np.ceil(max_time / dt)))
    res = integrate_batch(rhs, y0, 0.0, steps * dt, steps, events=events)
    L, D, rho, q = accel(res.y)
    heat = HEAT_FLUX_CONSTANT * np.sqrt(rho / nose_radius) * res.y[..., 3] ** HEAT_FLUX_EXPONENT
    load = np.hypot(L, D) / planet.g0
    names = res.event_names
    skipped = res.event == names.index("skip")
    reached = res.event == (names.index("final_energy") if final_energy is not None else names.index("ground"))
    mq, mh, mn = q.max(axis=0), heat.max(axis=0), load.max(axis=0)
    violated = np.zeros(n, dtype=bool)
    if limits is not None:
        violated = ((mq > limits.max_dynamic_pressure) | (mh > limits.max_heat_flux)
                    | (mn > limits.max_load_factor))
    return EntryOutcome(skipped, mq, mh, mn, violated, reached, res.y_final)


@dataclass
class FPARange:
    """Feasible entry flight-path angles at one entry speed and altitude.

    Attributes
    ----------
    skip_limit : float
        Shallowest FPA [rad] of the feasible range (shallower skips, or the sweep ends there).
    load_limit : float
        Steepest FPA [rad] of the feasible range (steeper exceeds a limit).
    recommended : float
        Middle of [load_limit, skip_limit]; all three are NaN when no swept angle is feasible.
        The feasible range is the longest contiguous run of feasible angles of the sweep.
    fpa, outcome : ndarray
        The swept angles and their classes (both sweeps).
    """

    skip_limit: float
    load_limit: float
    recommended: float
    fpa: np.ndarray
    outcome: np.ndarray

    @property
    def feasible(self) -> bool:
        return bool(np.isfinite(self.recommended))


def initial_fpa_range(vehicle, limits, aero, atmosphere, planet, altitude, velocity, *, final_altitude=30e3,
                      final_velocity=600.0, n_fpa, fpa_min=np.radians(-8.0), fpa_max=np.radians(-0.05),
                      latitude, heading, bank=0.0, dt=2.0, max_time=2500.0) -> FPARange:
    """Minimum (no skip) and maximum (within the limits) entry FPA, by propagating entries.

    A first batch sweeps ``n_fpa`` angles in ``[fpa_min, fpa_max]``; a second batch refines both
    boundaries between their neighbouring samples. Entries fly at constant ``bank`` (lift up).
    ``n_fpa``, ``latitude`` and ``heading`` have no default here: EC passes its
    ``configuration.corridor.n_fpa`` and the mission's entry point.
    """
    e_final = float(planet.specific_energy(final_altitude, final_velocity))

    def classify(fpas):
        out = propagate_entries(altitude, velocity, fpas, planet, atmosphere, aero=aero, mass=vehicle.mass,
                                reference_area=vehicle.reference_area, nose_radius=vehicle.nose_radius,
                                limits=limits, bank=bank, latitude=latitude, heading=heading,
                                final_energy=e_final, final_altitude=0.0, dt=dt, max_time=max_time)
        return out.skipped, out.violated

    n = n_fpa
    grid = np.linspace(fpa_min, fpa_max, n)  # steep first
    skip, viol = classify(grid)
    ok = ~skip & ~viol
    fine = []
    lo, hi = _longest_run(ok)
    if lo is not None:
        if lo > 0:
            fine.append(np.linspace(grid[lo - 1], grid[lo], n // 2 + 2)[1:-1])
        if hi < n - 1:
            fine.append(np.linspace(grid[hi], grid[hi + 1], n // 2 + 2)[1:-1])
    all_fpa, all_skip, all_viol = grid, skip, viol
    if fine:
        f = np.concatenate(fine)
        fs, fv = classify(f)
        order = np.argsort(np.concatenate([grid, f]))
        all_fpa = np.concatenate([grid, f])[order]
        all_skip = np.concatenate([skip, fs])[order]
        all_viol = np.concatenate([viol, fv])[order]
    outcome = np.where(all_viol, VIOLATION, np.where(all_skip, SKIP, FEASIBLE))
    lo, hi = _longest_run(outcome == FEASIBLE)
    if lo is None:
        return FPARange(float("nan"), float("nan"), float("nan"), all_fpa, outcome)
    load_limit, skip_limit = float(all_fpa[lo]), float(all_fpa[hi])
    return FPARange(skip_limit, load_limit, 0.5 * (load_limit + skip_limit), all_fpa, outcome)


def _longest_run(mask):
    """(first, last) index of the longest run of True (None, None when none)."""
    best, start, best_len = (None, None), None, 0
    for i, m in enumerate(list(mask) + [False]):
        if m and start is None:
            start = i
        elif not m and start is not None:
            if i - start > best_len:
                best, best_len = (start, i - 1), i - start
            start = None
    return best


def entry_envelope(planet, atmosphere, fpas, *, velocities=None, ballistic_coefficients=None, altitude=100e3,
                   velocity=7500.0, aero=None, vehicle=None, limits=None, final_altitude=30e3,
                   final_velocity=600.0, latitude, heading, dt=2.0, max_time=2500.0):
    """Outcome map over (velocity or ballistic coefficient) x entry FPA, one batch.

    Give ``velocities`` (lifting vehicle: ``aero`` and ``vehicle``) or
    ``ballistic_coefficients`` [kg/m^2] (ballistic entries at ``velocity``), and the entry
    point's ``latitude`` and ``heading`` [rad].

    Returns ``(outcome (n_first, n_fpa), EntryOutcome)``.
    """
    fpas = np.asarray(fpas, dtype=float)
    e_final = float(planet.specific_energy(final_altitude, final_velocity))
    nose = vehicle.nose_radius if vehicle is not None else 1.0
    if ballistic_coefficients is not None:
        b = np.asarray(ballistic_coefficients, dtype=float)
        B, G = np.meshgrid(b, fpas, indexing="ij")
        out = propagate_entries(altitude, velocity, G.ravel(), planet, atmosphere, ballistic_coefficient=B.ravel(),
                                nose_radius=nose, limits=limits, latitude=latitude, heading=heading,
                                final_energy=e_final, dt=dt, max_time=max_time)
        return out.outcome.reshape(B.shape), out
    v = np.asarray(velocities, dtype=float)
    V, G = np.meshgrid(v, fpas, indexing="ij")
    out = propagate_entries(altitude, V.ravel(), G.ravel(), planet, atmosphere, aero=aero, mass=vehicle.mass,
                            reference_area=vehicle.reference_area, nose_radius=nose, limits=limits,
                            latitude=latitude, heading=heading, final_energy=e_final, dt=dt, max_time=max_time)
    return out.outcome.reshape(V.shape), out
