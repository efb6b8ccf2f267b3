from pathlib import Path

import numpy as np
import pytest

import surromiss
from surromiss.disciplines.corridor import EntryCorridorDiscipline
from surromiss.disciplines.footprint import FootprintDiscipline
from surromiss.flight.tables import FixedAlphaAero

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "horus2b.toml"


@pytest.fixture(scope="module")
def concrete():
    return surromiss.load_mission(EXAMPLE).with_design(None, 0)


def _inputs(concrete, disc, **extra):
    d = {v.name: concrete.get(v.name) if v.name in concrete else None for v in disc.inputs}
    d.update({"trim_line": FixedAlphaAero.from_table(40.0), "mass": concrete["system.mass.mass"],
              "reference_area": concrete["system.vehicle.reference_area"]})
    d.update(extra)
    return d


def test_ec_then_fe_from_the_mission_file(concrete):
    ec = EntryCorridorDiscipline()
    out = ec(_inputs(concrete, ec))
    assert out["corridor_open"] and out["corridor"].levels.size == concrete["configuration.corridor.n_energy"]
    assert out["entry_flight_path_angle"] == pytest.approx(np.radians(-1.2))
    fe = FootprintDiscipline()
    res = fe(_inputs(concrete, fe, corridor=out["corridor"], entry_flight_path_angle=out["entry_flight_path_angle"],
                     **{"mission.target.latitude": np.radians(40.0), "mission.target.longitude": np.radians(45.0),
                        "mission.target.semi_major": 50e3, "mission.target.semi_minor": 20e3}))
    assert res["footprint_ok"], res["footprint_reason"]
    assert res["footprint_area"] > 1e12 and res["max_crossrange"] > 5e5
    # (40 N, 45 E) lies well inside the footprint of Fig. 10: negative distance
    assert res["target_distance"] < 0


@pytest.mark.slow
def test_ec_computes_the_entry_fpa_when_absent(concrete):
    ec = EntryCorridorDiscipline(n_fpa=8)
    out = ec(_inputs(concrete, ec, **{"mission.entry.flight_path_angle": None}))
    lo, hi = out["entry_fpa_range"]
    assert np.isfinite(out["entry_flight_path_angle"]) and lo <= out["entry_flight_path_angle"] <= hi < 0
