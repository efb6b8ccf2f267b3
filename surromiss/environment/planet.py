"""The planet: a sphere with a central gravity field, rotating at a constant rate."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from surromiss.mission.schema import MISSION

_ENVIRONMENT = MISSION["environment"]  # the declared defaults of mission.environment.*


@dataclass(frozen=True)
class Planet:
    """Spherical rotating planet (Earth by default: the defaults of ``mission.environment``, r_p = 6371 km as in the paper).

    Parameters
    ----------
    radius : float
        Mean radius [m].
    mu : float
        Gravitational parameter [m^3/s^2].
    rotation_rate : float
        Angular rate [rad/s]; 0 for a non-rotating planet.
    g0 : float
        Standard gravity for load factors [m/s^2].
    """

    radius: float = _ENVIRONMENT["planet_radius"].default
    mu: float = _ENVIRONMENT["mu"].default
    rotation_rate: float = _ENVIRONMENT["rotation_rate"].default
    g0: float = 9.80665

    def __post_init__(self):
        for name in ("radius", "mu", "g0"):
            if not getattr(self, name) > 0:
                raise ValueError(f"The {name!r} parameter of Planet must be > 0, got {getattr(self, name)!r}.")
        if not self.rotation_rate >= 0:
            raise ValueError(f"The 'rotation_rate' parameter of Planet must be >= 0, got {self.rotation_rate!r}.")

    def gravity(self, h):
        """Gravitational acceleration mu / r^2 at altitude ``h`` [m/s^2]."""
        r = self.radius + np.asarray(h, dtype=float)
        return self.mu / (r * r)

    def specific_energy(self, h, v):
        """E = V^2/2 - mu/r [J/kg]."""
        return 0.5 * np.asarray(v, dtype=float) ** 2 - self.mu / (self.radius + np.asarray(h, dtype=float))

    def velocity_from_energy(self, e, h):
        """Speed [m/s] with energy ``e`` at altitude ``h`` (NaN where not reachable)."""
        v2 = 2.0 * (np.asarray(e, dtype=float) + self.mu / (self.radius + np.asarray(h, dtype=float)))
        return np.sqrt(np.where(v2 >= 0, v2, np.nan))

    def non_rotating(self) -> "Planet":
        return Planet(self.radius, self.mu, 0.0, self.g0)

    def great_circle_distance(self, lat1, lon1, lat2, lon2):
        """Surface distance [m] between points given in radians (haversine)."""
        dlat = np.asarray(lat2) - lat1
        dlon = np.asarray(lon2) - lon1
        a = np.sin(dlat / 2) ** 2 + np.cos(lat1) * np.cos(lat2) * np.sin(dlon / 2) ** 2
        return 2 * self.radius * np.arcsin(np.sqrt(np.clip(a, 0.0, 1.0)))


EARTH = Planet()
