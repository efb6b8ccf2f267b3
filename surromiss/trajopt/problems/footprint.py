"""The footprint by optimisation (paper Fig. 12): maximum crossrange over a sweep of downranges.

For each final longitude (downrange) of the sweep, and for each side, the maximum-crossrange
problem is solved, each solve warm-started from the previous one. The end points form the
left and right edges of the optimal footprint; as in the paper, the near and far edges are
straight lines between the first and the last points. :func:`compare_with_fe` checks, at
every downrange of the sweep, that the footprint of FE (drag-profile tracking) lies inside the
optimal one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from surromiss.trajopt.problems.crossrange import CrossrangeSettings, crossrange_angle, max_crossrange_problem
from surromiss.trajopt.problems.entry import EntryModel


@dataclass
class OptimalFootprint:
    """Edges of the footprint by optimisation.

    Attributes
    ----------
    longitude : ndarray (k,)
        Final longitudes of the sweep [rad].
    latitude : ndarray (2, k)
        Final latitudes [rad]: row 0 right edge, row 1 left edge (FE's convention); NaN where
        the solve failed.
    crossrange : ndarray (2, k)
        Cross-track angles [rad] (positive to the left).
    success : ndarray (2, k) of bool
    status : list of two lists of str
    results : list of two lists of TrajectoryResult
    """

    longitude: np.ndarray
    latitude: np.ndarray
    crossrange: np.ndarray
    success: np.ndarray
    status: list
    results: list
    settings: CrossrangeSettings

    def polygon(self):
        """Closed boundary (lat, lon) [rad]: right edge near -> far, left edge far -> near."""
        ok = self.success[0] & self.success[1]
        lat = np.concatenate([self.latitude[0, ok], self.latitude[1, ok][::-1], self.latitude[0, ok][:1]])
        lon = np.concatenate([self.longitude[ok], self.longitude[ok][::-1], self.longitude[ok][:1]])
        return lat, lon


def footprint_by_optimisation(vehicle, atmosphere, planet, longitudes, settings: CrossrangeSettings,
                              sides=("right", "left"), options=None) -> OptimalFootprint:
    """Maximum crossrange at every final longitude of ``longitudes`` [rad], on each side."""
    from surromiss.trajopt.solve import SolverOptions, solve

    s0 = settings
    options = options or SolverOptions()
    model = EntryModel(vehicle, atmosphere, planet)
    lons = np.asarray(longitudes, dtype=float)
    lat = np.full((2, lons.size), np.nan)
    cr = np.full((2, lons.size), np.nan)
    ok = np.zeros((2, lons.size), dtype=bool)
    status, results = [[], []], [[], []]
    for side in sides:
        row = 0 if side == "right" else 1
        guess = None
        for k, lon in enumerate(lons):
            s = s0.with_(side=side, final_longitude=float(lon))
            r = solve(max_crossrange_problem(vehicle, atmosphere, planet, s, guess=guess, model=model), options)
            status[row].append(r.status)
            results[row].append(r)
            if r.success:
                ph = r.phase()
                ok[row, k] = True
                lat[row, k] = ph.final("phi")
                cr[row, k] = float(crossrange_angle(s, ph.final("phi"), ph.final("theta")))
                guess = ph.as_guess()
    return OptimalFootprint(lons, lat, cr, ok, status, results, s0)


def compare_with_fe(optimal: OptimalFootprint, fe_latitude, fe_longitude, tolerance: float = 0.0) -> list:
    """At each downrange of the sweep inside FE's span: is FE's edge inside the optimal one?

    ``fe_latitude``, ``fe_longitude`` are FE's end points (2, n) (row 0 right, row 1 left).
    Returns one dict per (side, longitude): FE's latitude interpolated along its edge, the
    optimal latitude, and ``inside`` (``|FE| <= |TO| + tolerance``).
    """
    rows = []
    for row, side in ((0, "right"), (1, "left")):
        flon = np.asarray(fe_longitude[row], dtype=float)
        flat = np.asarray(fe_latitude[row], dtype=float)
        order = np.argsort(flon)
        flon, flat = flon[order], flat[order]
        for k, lon in enumerate(optimal.longitude):
            if not (flon[0] - 1e-4 <= lon <= flon[-1] + 1e-4):  # 1e-4 rad: FE edges end within ~0.01 deg
                continue
            fe = float(np.interp(lon, flon, flat))
            to = float(optimal.latitude[row, k])
            inside = bool(optimal.success[row, k] and abs(fe) <= abs(to) + tolerance)
            rows.append({"side": side, "longitude_deg": math.degrees(lon), "fe_latitude_deg": math.degrees(fe),
                         "to_latitude_deg": math.degrees(to), "inside": inside,
                         "to_status": optimal.status[row][k]})
    return rows
