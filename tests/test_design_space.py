"""The one design space: round trips, display units, nominal, bad input, one class everywhere."""

import json
import math
import pickle
import re
from pathlib import Path

import numpy as np
import pytest

import surromiss
from surromiss.design_space import DesignSpace
from surromiss.errors import ConfigError

ROOT = Path(__file__).resolve().parents[1]
DEG = math.pi / 180.0


def _space():
    return DesignSpace(("dx", "fpa"), (-0.4, -1.8 * DEG), (0.4, -0.9 * DEG), nominal=(0.1, -1.2 * DEG),
                       units=("m", "deg"), factors=(1.0, DEG))


def test_unit_cube_and_display_round_trips():
    s = _space()
    X = np.array([[-0.4, -1.8 * DEG], [0.4, -0.9 * DEG], [0.0, -1.35 * DEG]])
    np.testing.assert_allclose(s.to_unit(X), [[0.0, 0.0], [1.0, 1.0], [0.5, 0.5]], atol=1e-12)
    np.testing.assert_allclose(s.from_unit(s.to_unit(X)), X, rtol=1e-14, atol=1e-15)
    np.testing.assert_allclose(s.to_display(X), [[-0.4, -1.8], [0.4, -0.9], [0.0, -1.35]], rtol=1e-13)
    np.testing.assert_allclose(s.from_display(s.to_display(X)), X, rtol=1e-14)
    assert s.describe() == [
        {"name": "dx", "lower": -0.4, "upper": 0.4, "nominal": 0.1, "unit": "m"},
        {"name": "fpa", "lower": pytest.approx(-1.8), "upper": pytest.approx(-0.9), "nominal": pytest.approx(-1.2),
         "unit": "deg"}]
    assert s.as_design([0.25, -0.02]) == {"dx": 0.25, "fpa": -0.02}
    np.testing.assert_array_equal(s.as_vector({"fpa": -0.02, "dx": 0.25}), [0.25, -0.02])


def test_json_and_pickle_round_trips_keep_nominal_and_units():
    s = _space()
    back = DesignSpace.from_dict(json.loads(json.dumps(s.to_dict())))
    assert back == s and hash(back) == hash(s)
    np.testing.assert_array_equal(back.nominal(), [0.1, -1.2 * DEG])
    assert back.units == ("m", "deg") and back.factors == (1.0, DEG)
    assert pickle.loads(pickle.dumps(s)) == s
    minimal = DesignSpace.from_dict({"names": ["a"], "lower": [0.0], "upper": [2.0]})
    assert minimal.units == ("",) and minimal.factors == (1.0,) and minimal.nominal().tolist() == [1.0]


def test_optimisation_interface_keeps_its_meaning():
    from surromiss.optimize import DesignSpace as OptDesignSpace

    assert OptDesignSpace is DesignSpace
    s = DesignSpace.from_bounds([0.0, -1.0], [2.0, 1.0])
    assert s.names == ("x1", "x2") and s.n_var == 2
    np.testing.assert_array_equal(s.xl, [0.0, -1.0])
    np.testing.assert_array_equal(s.xu, [2.0, 1.0])
    np.testing.assert_array_equal(s.nominal(), [1.0, 0.0])  # no declared nominal: the centre of the box
    np.testing.assert_array_equal(s.bounds, [[0.0, 2.0], [-1.0, 1.0]])
    assert DesignSpace.coerce({"a": (0, 1), "b": (2, 3)}) == DesignSpace(("a", "b"), (0, 2), (1, 3))
    assert DesignSpace.coerce(([0, 2], [1, 3])) == DesignSpace(("x1", "x2"), (0, 2), (1, 3))
    assert DesignSpace.coerce(s) is s
    with pytest.raises(AttributeError, match="immutable"):
        s.names = ("y",)


def test_mission_design_space_has_declared_nominal_and_degrees(horus_path):
    spec = surromiss.load_mission(horus_path)
    s = spec.design_space
    assert type(s) is DesignSpace and surromiss.mission.DesignSpace is DesignSpace
    assert s.units == ("m", "deg")
    np.testing.assert_allclose(s.factors, [1.0, DEG], rtol=1e-15)
    np.testing.assert_allclose(s.nominal(), [0.0, -1.2 * DEG], rtol=1e-15)
    np.testing.assert_allclose(s.to_display(s.xl), [-0.4, -1.8], rtol=1e-13)


@pytest.mark.parametrize("kwargs, message", [
    (dict(names=("a", "a"), lower=(0, 0), upper=(1, 1)), "names must be unique, got a more than once"),
    (dict(names="ab", lower=(0, 0), upper=(1, 1)), "sequence of strings, got the string 'ab'"),
    (dict(names=("a", ""), lower=(0, 0), upper=(1, 1)), "non-empty strings, got ''"),
    (dict(names=("a",), lower=(2.0,), upper=(1.0,)), r"'a': bounds must be finite with lower < upper, got \[2.0, 1.0\]"),
    (dict(names=("a",), lower=(0.0,), upper=(math.inf,)), "bounds must be finite"),
    (dict(names=("a", "b"), lower=(0.0,), upper=(1.0, 1.0)), r"one lower bound value per variable \(2\), got 1"),
    (dict(names=("a",), lower=("x",), upper=(1.0,)), "lower bound must be numbers"),
    (dict(names=("a",), lower=(0.0,), upper=(1.0,), nominal=(1.5,)), r"nominal value 1.5 lies outside \[0.0, 1.0\]"),
    (dict(names=("a",), lower=(0.0,), upper=(1.0,), units=("m", "s")), "one unit string per variable"),
    (dict(names=("a",), lower=(0.0,), upper=(1.0,), factors=(0.0,)), "unit factor must be a finite number > 0, got 0.0"),
])
def test_bad_input_says_what_was_expected(kwargs, message):
    with pytest.raises(ConfigError, match=message):
        DesignSpace(**kwargs)


def test_bad_dict_and_vectors():
    with pytest.raises(ConfigError, match="Unknown key.*bounds"):
        DesignSpace.from_dict({"names": ["a"], "lower": [0], "upper": [1], "bounds": []})
    with pytest.raises(ConfigError, match="needs upper"):
        DesignSpace.from_dict({"names": ["a"], "lower": [0]})
    with pytest.raises(ConfigError, match=r"map each name to \(lower, upper\)"):
        DesignSpace.coerce({"a": (0, 1, 2)})
    with pytest.raises(ConfigError, match="a DesignSpace, a dict"):
        DesignSpace.coerce(42)
    with pytest.raises(ConfigError, match=r"has 3 values, expected 2 \(dx, fpa\)"):
        _space().as_design([1, 2, 3])
    with pytest.raises(ConfigError, match="lacks fpa"):
        _space().as_vector({"dx": 0.0})


def test_a_mission_without_optimization_parameters_has_an_empty_space():
    s = DesignSpace((), (), ())
    assert s.n_var == 0 and s.bounds.shape == (0, 2) and s.as_design([]) == {}


def test_one_design_space_class_in_the_library():
    pattern = re.compile(r"^class (\w*Space\w*)\b|^def (as_space)\b", re.M)
    found = [(p.relative_to(ROOT).as_posix(), m.group(1) or m.group(2))
             for p in sorted((ROOT / "surromiss").rglob("*.py")) for m in pattern.finditer(p.read_text())]
    assert found == [("surromiss/design_space.py", "DesignSpace")]


def test_doe_and_study_use_the_same_class(tmp_path, horus_path):
    from surromiss.evaluate.doe import Doe
    from surromiss.evaluate.toys import QuadraticMDA

    spec = surromiss.load_mission(horus_path)
    doe = Doe(QuadraticMDA(), spec.design_space, plan="lhs", n=4, seed=0)
    assert doe.space == spec.design_space
    assert DesignSpace.from_dict(doe.definition()["design_space"]) == spec.design_space


def test_report_shows_the_design_variables_in_the_units_of_the_stored_space(tmp_path, horus_path):
    from surromiss.evaluate import SerialRunner, run_doe
    from surromiss.evaluate.toys import QuadraticMDA
    from surromiss.report.study import build_study_report
    from surromiss.repository import Repository

    spec = surromiss.load_mission(horus_path)
    with Repository(tmp_path / "repo") as repo:
        mission = repo.save_mission(spec)
        doe = run_doe(QuadraticMDA(), spec.design_space, plan="lhs", n=4, seed=0, runner=SerialRunner(),
                      store=repo, progress=False)
        assert DesignSpace.from_dict(doe.sample_set.manifest["design_space"]) == spec.design_space
        result = {"variable_names": list(spec.design_space.names), "objective_names": ["f"],
                  "front": {"X": [[0.1, -0.02]], "F": [[1.0]], "trusted": [True]},
                  "predicted": {"F": [[1.0]], "error": [[0.0]], "band": [0.1], "source": ["infill"]}}
        saved = repo.save_study("toy", {"result.json": json.dumps(result).encode()},
                                meta={"mission_id": mission["id"], "sample_set_id": doe.set_id},
                                parents=[mission["id"], doe.set_id])
        text = build_study_report(repo, saved["id"]).render()
    assert "mission.entry.flight_path_angle [deg]" in text and "system.cog.dx [m]" in text
    assert f"<td class='num'>{-0.02 / DEG:.5g}</td>" in text  # -0.02 rad shown in degrees
