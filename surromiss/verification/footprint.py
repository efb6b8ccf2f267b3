"""HORUS-2B footprint, the paper's Fig. 10 case (100 km, 7.5 km/s, lat 0, lon 0, heading 45 deg)."""

import numpy as np

from surromiss.disciplines.corridor import CorridorSettings
from surromiss.disciplines.footprint import FootprintSettings
from surromiss.verification import Row

CASE = "footprint"
DESCRIPTION = "HORUS-2B EAGLE footprint from 100 km / 7.5 km/s to 30 km / 0.6 km/s (paper Fig. 10)"

NOTE = ("no published value (the paper gives Fig. 10a only); ours: alpha 40 deg HORUS table, FPA -1.2 deg, "
        "US76, rotating Earth, 11 profiles x 2 edges, bank 1-90 deg")


def horus_footprint(rotating=True, n_profiles=FootprintSettings.default("n_profiles"),
                    n_steps=FootprintSettings.default("n_steps")):
    """The Fig. 10 footprint (shared by the example and the benchmark).

    The conditions are the figure's; the numerical settings (levels, profiles, steps) are EC's
    and FE's declared defaults.
    """
    from surromiss.disciplines.corridor import Limits, Vehicle, entry_corridor
    from surromiss.disciplines.footprint import evaluate_footprint
    from surromiss.environment import US76, Planet
    from surromiss.flight.tables import AtmosphereTable, FixedAlphaAero, TrimmedAero

    veh = Vehicle(26029.0, 110.0, 0.8)
    aero = TrimmedAero.from_trim_line(FixedAlphaAero.from_table(40.0))
    atm = AtmosphereTable(US76())
    planet = Planet() if rotating else Planet().non_rotating()
    corr = entry_corridor(veh, Limits(10e3, 530e3, 2.5), aero, atm, planet, 100e3, 7500.0, 30e3, 600.0, n_levels=CorridorSettings.default("n_energy"))
    fp = evaluate_footprint(corr, aero, veh.mass, veh.reference_area, atm, planet, entry_altitude=100e3,
                            entry_velocity=7500.0, entry_fpa=np.radians(-1.2), latitude=0.0, longitude=0.0,
                            heading=np.radians(45.0), final_altitude=30e3, final_velocity=600.0,
                            n_profiles=n_profiles, min_bank=np.radians(1.0), max_bank=np.radians(90.0),
                            n_steps=n_steps)
    return corr, fp


def run():
    _, fp = horus_footprint()
    _, fp0 = horus_footprint(rotating=False)
    right, left = np.abs(fp0.crossrange[0]).max(), np.abs(fp0.crossrange[1]).max()
    nan = float("nan")
    return [
        Row(CASE, "footprint area", nan, fp.area / 1e6, "km^2", "", NOTE),
        Row(CASE, "max crossrange", nan, fp.max_crossrange / 1e3, "km", "", NOTE),
        Row(CASE, "downrange span", nan, fp.downrange_span / 1e3, "km", "", NOTE),
        Row(CASE, "footprint area, non-rotating", nan, fp0.area / 1e6, "km^2", "", NOTE),
        Row(CASE, "left/right max crossrange, non-rotating", 1.0, float(left / right), "-",
            "symmetry of the equations", "a non-rotating planet gives a footprint symmetric about the ground track"),
        Row(CASE, "TAEM altitude reached (mean)", 30.0, float(np.mean(fp.final_altitude)) / 1e3, "km",
            "mission.final", "end points at the TAEM energy"),
    ]
