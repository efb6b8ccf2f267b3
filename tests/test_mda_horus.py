"""The HORUS-2B MDA end to end: records, flags, cache, pickling, DSM, swapping a discipline."""

import json
import math
import pickle

import numpy as np

import pytest

import surromiss
from surromiss.cli import main
from surromiss.mda import build_mda


@pytest.fixture(scope="module")
def horus():
    from pathlib import Path

    spec = surromiss.load_mission(Path(__file__).resolve().parents[1] / "examples" / "horus2b.toml")
    return spec, build_mda(spec)


def test_fixed_vehicle_case_skips_geom_and_aedb(horus):
    spec, mda = horus
    assert mda.names[0] == "VEHICLE" and "GEOM" not in mda.names and "AEDB" not in mda.names
    assert set(mda.names) >= {"FQA", "EC", "FE"}
    assert sorted(mda.dsm().loops[0]) == ["EC", "FQA"]


def test_nominal_record(horus):
    spec, mda = horus
    rec = mda.evaluate()
    assert rec["mass"] == 26029.0 and rec["reference_area"] == 110.0
    assert rec["corridor_open"] == 1.0 and rec["corridor_min_width"] > 0
    assert rec["footprint_area"] > 1e10  # a HORUS footprint spans thousands of km^2 at least
    assert rec["max_crossrange"] > 100e3
    assert 1.0 < rec["max_lift_to_drag"] < 3.0
    assert rec["mda_converged"]
    for name in ("FQA", "EC", "FE"):
        assert rec[f"time.{name}"] > 0


@pytest.mark.slow
def test_deterministic_cached_and_picklable(horus):
    spec, mda = horus
    design = {"system.cog.dx": 0.1}
    a = mda.evaluate(design)
    b = mda.evaluate(design)
    assert a == b
    clone = pickle.loads(pickle.dumps(mda))
    c = clone.evaluate(design)
    for key, value in a.items():
        if key.startswith("time."):
            continue
        if isinstance(value, float) and math.isnan(value):
            assert math.isnan(c[key]), key
        else:
            assert c[key] == value, key


def test_impossible_cog_is_flagged_untrimmable_not_raised(write_mission):
    path = write_mission(('dx = { lower = "-0.4 m", upper = "0.4 m", value = "0 m" }', 'dx = "6 m"'))
    spec = surromiss.load_mission(path)
    rec = build_mda(spec).evaluate()
    assert rec["flag.untrimmable"] and not rec["feasible"]
    assert "trim" in rec["reasons"]
    assert not rec["flag.error"], rec.get("error.message")


def test_user_discipline_replaces_builtin(horus):
    spec, _ = horus
    from surromiss.mda.cases import builtin_disciplines, instantiate

    FQA = builtin_disciplines()["FQA"]

    class ConstantAlphaFQA(FQA):
        """A user's FQA: same declared names, its own logic (a fixed flag here)."""

        def compute(self, inputs):
            out = super().compute(inputs)
            out["fqa_reason"] = "user FQA"
            return out

    mda = build_mda(spec, disciplines={"FQA": instantiate(ConstantAlphaFQA, spec)})
    res = mda.run(spec.nominal())
    assert res.values["fqa_reason"] == "user FQA"
    assert type(mda.disciplines[mda.names.index("FQA")]) is ConstantAlphaFQA


@pytest.mark.slow
def test_run_and_dsm_commands(horus_path, tmp_path, capsys):
    assert main(["run", str(horus_path), "--json"]) == 0
    rec = json.loads(capsys.readouterr().out)
    assert rec["feasible"] in (True, False) and rec["footprint_area"] > 0
    assert {"flag.untrimmable", "flag.closed_corridor", "reasons", "time.total"} <= set(rec)
    out = tmp_path / "dsm.png"
    assert main(["dsm", str(horus_path), "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert out.stat().st_size > 10_000 and "FQA <-> EC" in text or "EC <-> FQA" in text
    assert main(["run", str(horus_path), "--set", "system.vehicle.length=20 m"]) == 2
    assert "not an optimization parameter" in capsys.readouterr().err


@pytest.mark.slow
def test_fqa_ec_loop_moves_the_trim_line_to_open_the_corridor(write_mission):
    # A 20 deg trim line closes the corridor (too little lift for the heat-flux limit); EC asks
    # FQA for more alpha where it is closed, and the loop converges on a line that opens it.
    path = write_mission(("n_mach = 51", 'n_mach = 51\ntrim_line = "constant"\nalpha_constant = "20 deg"'))
    spec = surromiss.load_mission(path)
    from surromiss.mda.cases import builtin_disciplines, instantiate

    disc = builtin_disciplines()
    values = dict(spec.nominal())
    for name in ("VEHICLE", "FQA", "EC"):  # one pass, no loop
        values.update(instantiate(disc[name], spec)(values))
    assert not values["corridor_open"] and values["trim_line_request"] is not None
    mda = build_mda(spec)
    res = mda.run(spec.nominal())
    assert res.record["mda_converged"] and res.record["mda_iterations"] >= 2
    assert res.record["corridor_open"] == 1.0 and res.record["corridor_min_width"] > 0
    line = res.values["trim_line"]
    assert "request" in line.mode and line.alpha.max() > np.radians(21)


def test_unopenable_corridor_converges_closed(write_mission):
    path = write_mission(('max_heat_flux = "530 kW/m^2"', 'max_heat_flux = "300 kW/m^2"'))
    rec = build_mda(surromiss.load_mission(path)).evaluate()
    assert rec["flag.closed_corridor"] and rec["mda_converged"] and not rec["feasible"]
    assert rec["corridor_min_width"] < 0


def test_closed_corridor_leaves_the_footprint_not_computed(write_mission):
    path = write_mission(('max_heat_flux = "530 kW/m^2"', 'max_heat_flux = "300 kW/m^2"'))
    rec = build_mda(surromiss.load_mission(path)).evaluate()
    assert rec["flag.footprint_failure"] and "corridor closed" in rec["reasons"]
    assert math.isnan(rec["footprint_area"]) and math.isnan(rec["max_crossrange"])
