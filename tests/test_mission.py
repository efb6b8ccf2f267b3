"""Mission files: parameter kinds, units, design space, and every bad input's message."""

import math
import subprocess
import sys

import numpy as np
import pytest

import surromiss
from surromiss import ConfigError
from surromiss.cli import main


def test_horus_example_loads_in_si(horus_path):
    spec = surromiss.load_mission(horus_path)
    c = spec.nominal()
    assert spec.name == "HORUS-2B"
    assert c["system.vehicle.length"] == 23.0
    assert c["mission.entry.velocity"] == 7500.0
    assert c["mission.constraints.max_heat_flux"] == 530e3
    assert c["mission.constraints.max_bank_rate"] == pytest.approx(math.radians(5))
    assert c["mission.entry.flight_path_angle"] == pytest.approx(math.radians(-1.2))
    assert c["system.mass.mass"] == 26029.0


def test_design_space_and_with_design(horus_path):
    spec = surromiss.load_mission(horus_path)
    ds = spec.design_space
    assert ds.names == ("system.cog.dx", "mission.entry.flight_path_angle")
    np.testing.assert_allclose(ds.lower, [-0.4, math.radians(-1.8)])
    np.testing.assert_allclose(ds.upper, [0.4, math.radians(-0.9)])
    np.testing.assert_allclose(ds.nominal(), [0.0, math.radians(-1.2)])
    c = spec.with_design({"system.cog.dx": 0.25})
    assert c["system.cog.dx"] == 0.25
    assert c["mission.entry.flight_path_angle"] == pytest.approx(math.radians(-1.2))
    assert spec.with_design([0.25, ds.nominal()[1]]).hash() == c.hash()
    assert spec.nominal().hash() != c.hash()
    with pytest.raises(ConfigError, match="not an optimization parameter"):
        spec.with_design({"system.vehicle.length": 20.0})


def test_variant_parameters_make_cases(write_mission):
    path = write_mission(('velocity = "7.5 km/s"', 'velocity = { variant = ["7.5 km/s", "7.2 km/s"] }'),
                         ('altitude = "30 km"', 'altitude = { variant = ["30 km", "25 km"] }'))
    spec = surromiss.load_mission(path)
    assert spec.n_cases == 2
    assert spec.cases == [{"mission.entry.velocity": 7500.0, "mission.final.altitude": 30e3},
                          {"mission.entry.velocity": 7200.0, "mission.final.altitude": 25e3}]
    assert spec.with_design(None, case=1)["mission.entry.velocity"] == 7200.0
    with pytest.raises(ConfigError, match="case 2 does not exist"):
        spec.with_design(None, case=2)


def test_concrete_mission_pickles(horus_path):
    import pickle

    c = surromiss.load_mission(horus_path).nominal()
    c2 = pickle.loads(pickle.dumps(c))
    assert c2.hash() == c.hash() and c2.base_dir == c.base_dir


BAD = [
    # (replacement, key path in the message, words in the message)
    (('nose_radius = "0.8 m"', 'nose_raduis = "0.8 m"'), "system.vehicle.nose_raduis", "did you mean 'nose_radius'"),
    (('nose_radius = "0.8 m"', ''), "system.vehicle.nose_radius", "missing required key"),
    (('nose_radius = "0.8 m"', 'nose_radius = "0.8 deg"'), "system.vehicle.nose_radius", "is an angle, expected a length"),
    (('nose_radius = "0.8 m"', 'nose_radius = "-0.8 m"'), "system.vehicle.nose_radius", "must be positive"),
    (('mass = "26029 kg"', 'mass = "-5 kg"'), "system.mass.mass", "must be positive"),
    (('length = "23 m"', 'length = 23'), "system.vehicle.length", "with a unit"),
    (('length = "23 m"', 'length = "23 furlong"'), "system.vehicle.length", "unknown unit 'furlong'"),
    (('dx = { lower = "-0.4 m", upper = "0.4 m", value = "0 m" }', 'dx = { lower = "0.4 m", upper = "-0.4 m", value = "0 m" }'),
     "system.cog.dx.lower", "must be less than upper"),
    (('dx = { lower = "-0.4 m", upper = "0.4 m", value = "0 m" }', 'dx = { lower = "-0.4 m", upper = "0.4 m", value = "1 m" }'),
     "system.cog.dx.value", "outside"),
    (('dx = { lower = "-0.4 m", upper = "0.4 m", value = "0 m" }', 'dx = { lower = "-0.4 m", uper = "0.4 m" }'),
     "system.cog.dx.uper", "did you mean 'upper'"),
    (('category = "WRV"', 'category = "WRX"'), "system.vehicle.category", "did you mean 'WRV'"),
    (('[mission.entry]', '[mission.entri]'), "mission.entri", "did you mean 'entry'"),
    (('velocity = "7.5 km/s"', 'velocity = { variant = ["7.5 km/s", "7 km"] }'), "mission.entry.velocity.variant[1]", "expected a velocity"),
    (('latitude = "0 deg"', 'latitude = "100 deg"'), "mission.entry.latitude",
     "must lie in [-90 deg, 90 deg] (entry latitude), got '100 deg'"),
    (('latitude = "0 deg"', 'latitude = { lower = "-10 deg", upper = "95 deg", value = "0 deg" }'),
     "mission.entry.latitude.upper", "must lie in [-90 deg, 90 deg]"),
    (('latitude = "0 deg"', 'latitude = { distribution = "normal", mean = "0 deg", sigma = "50 deg" }'),
     "mission.entry.latitude", "the distribution reaches lower values outside [-90 deg, 90 deg] (entry latitude); bound it"),
    (('max_bank = "90 deg"', 'max_bank = "190 deg"'), "mission.constraints.max_bank", "must lie in [0 deg, 180 deg]"),
    (('min_bank = "1 deg"', 'min_bank = "95 deg"'), "mission.constraints.min_bank",
     "min_bank must stay below max_bank (mission.constraints.max_bank), but it reaches 95 deg where max_bank can be 90 deg"),
    (('min_bank = "1 deg"', 'min_bank = { lower = "0 deg", upper = "90 deg", value = "1 deg" }'),
     "mission.constraints.min_bank", "but it reaches 90 deg where max_bank can be 90 deg"),
    (('deflection_min = "-20 deg"', 'deflection_min = "40 deg"'), "system.aerodynamics.deflection_min",
     "deflection_min must stay below deflection_max (system.aerodynamics.deflection_max), but it reaches 40 deg"),
]


@pytest.mark.parametrize("replacement,key,words", BAD, ids=[b[1] + ":" + b[2][:20] for b in BAD])
def test_bad_input_gives_config_error_with_key_path(write_mission, replacement, key, words, capsys):
    path = write_mission(replacement)
    with pytest.raises(ConfigError) as info:
        surromiss.load_mission(path)
    msg = str(info.value)
    assert str(path) in msg and key in msg and words in msg, msg
    assert info.value.key == key
    rc = main(["validate", str(path)])
    err = capsys.readouterr().err
    assert rc == 2
    assert err.count("\n") == 1 and "Traceback" not in err and key in err


def test_unreadable_and_invalid_files(tmp_path, capsys):
    missing = tmp_path / "missing.toml"
    assert main(["validate", str(missing)]) == 2
    assert "file not found" in capsys.readouterr().err
    bad = tmp_path / "bad.toml"
    bad.write_text("[system\nfoo = 1")
    assert main(["validate", str(bad)]) == 2
    assert "not valid TOML" in capsys.readouterr().err
    binary = tmp_path / "bin.toml"
    binary.write_bytes(b"\xff\xfe\x00garbage")
    assert main(["validate", str(binary)]) == 2
    assert "cannot read" in capsys.readouterr().err


def test_mismatched_variant_lengths(write_mission):
    path = write_mission(('velocity = "7.5 km/s"', 'velocity = { variant = ["7.5 km/s", "7.2 km/s"] }'),
                         ('altitude = "30 km"', 'altitude = { variant = ["30 km", "25 km", "20 km"] }'))
    with pytest.raises(ConfigError, match="same number of mission cases"):
        surromiss.load_mission(path)


def test_command_line_exit_status_and_one_line(tmp_path):
    bad = tmp_path / "m.toml"
    bad.write_text('[system.vehicle]\ncategory = "WRV"\nlenght = "1 m"\n')
    proc = subprocess.run([sys.executable, "-m", "surromiss", "validate", str(bad)], capture_output=True, text=True)
    assert proc.returncode == 2
    assert proc.stderr.strip().count("\n") == 0 and "system.vehicle.lenght" in proc.stderr
    assert "did you mean 'length'" in proc.stderr


def test_show_json(horus_path, capsys):
    import json

    assert main(["show", str(horus_path), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    by_path = {p["path"]: p for p in data["parameters"]}
    fpa = by_path["mission.entry.flight_path_angle"]
    assert fpa["kind"] == "optimization" and fpa["unit"] == "deg"
    assert fpa["lower"] == pytest.approx(-1.8) and fpa["upper"] == pytest.approx(-0.9)
    assert by_path["system.vehicle.length"] == {**by_path["system.vehicle.length"], "kind": "invariant", "value": 23.0, "unit": "m"}
    assert [d["name"] for d in data["design_space"]] == ["system.cog.dx", "mission.entry.flight_path_angle"]


def test_version(capsys):
    with pytest.raises(SystemExit) as info:
        main(["--version"])
    assert info.value.code == 0
    assert surromiss.__version__ in capsys.readouterr().out


def test_overflowing_mass_is_one_line_naming_the_key(write_mission, capsys):
    # issue 18 row 3: `run` printed mass inf and corridor widths -inf with exit 0
    path = write_mission(('mass = "26029 kg"', 'mass = "1e999 kg"'))
    assert main(["validate", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "system.mass.mass" in err and "1e999 kg" in err and "finite" in err


def test_deeply_nested_toml_is_a_config_error(tmp_path, capsys):
    # issue 18 row 4: inline arrays 5000 deep gave a RecursionError traceback from the TOML parser
    deep = tmp_path / "deep.toml"
    deep.write_text('[system.vehicle]\nlength = ' + "[" * 5000 + "]" * 5000 + "\n")
    with pytest.raises(ConfigError, match="nested too deeply"):
        surromiss.load_mission(deep)
    assert main(["validate", str(deep)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and str(deep) in err


@pytest.mark.parametrize("old,new,key,bound", [
    ("n_alpha = 51", "n_alpha = 100000000", "configuration.fqa.n_alpha", "in [2, 2001]"),
    ("n_mach = 51", "n_mach = 100000000", "configuration.fqa.n_mach", "in [2, 2001]"),
    ("n_energy = 200", "n_energy = 100000000", "configuration.corridor.n_energy", "in [2, 20001]"),
    ("n_energy = 200", "n_energy = 1", "configuration.corridor.n_energy", "in [2, 20001]"),
    ("n_profiles = 11", "n_profiles = 100000000", "configuration.footprint.n_profiles", "in [2, 1001]"),
    ("n_intervals = 80", "n_intervals = 100000000", "configuration.trajectory.n_intervals", "in [2, 5000]"),
])
def test_grid_sizes_beyond_what_a_run_can_hold_are_refused_by_validate(write_mission, capsys, old, new, key, bound):
    # issue 18 row 15: n_alpha = 1e8 passed `validate`, then every MDA was flagged error (MemoryError), exit 0
    path = write_mission((old, new))
    assert main(["validate", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and key in err and bound in err, err
