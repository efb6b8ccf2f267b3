"""`surromiss sensitivity`: Sobol indices of a stored sample set against the closed form, and one-line errors."""

import json

import pytest

from surromiss.cli import main
from surromiss.design_space import DesignSpace
from surromiss.evaluate import SerialRunner, run_doe
from surromiss.repository import Repository

SPACE = DesignSpace(("a", "b"), (0.0, -1.0), (2.0, 1.0), units=("m", "-"))


def _linear(design):
    return {"f": 1.0 + 2.0 * float(design["a"]) - float(design["b"])}


@pytest.fixture()
def sample_set(tmp_path):
    repo = Repository(tmp_path / "R")
    mission = repo.save_mission({"a": {"kind": "optimization", "lower": 0.0, "upper": 2.0}}, name="linear")
    doe = run_doe(_linear, SPACE, plan="lhs", n=20, seed=0, runner=SerialRunner(), store=repo,
                  parents=[mission["id"]], progress=False)
    repo.close()
    return tmp_path / "R", doe.set_id


def test_sobol_indices_of_a_linear_function_match_the_closed_form(sample_set, capsys):
    # f = 1 + 2a - b, a ~ U(0, 2), b ~ U(-1, 1): Var(2a) = 4/3, Var(b) = 1/3, so S1 = ST = (0.8, 0.2)
    root, set_id = sample_set
    assert main(["sensitivity", set_id[:8], "--repo", str(root), "--n", "512", "--trajectories", "0", "--json",
                 "--no-progress"]) == 0
    out = json.loads(capsys.readouterr().out)
    idx = out["sobol"]["indices"]["f"]
    assert out["sobol"]["inputs"] == ["a", "b"]
    assert idx["S1"] == pytest.approx([0.8, 0.2], abs=0.02)
    assert idx["ST"] == pytest.approx([0.8, 0.2], abs=0.02)


@pytest.mark.parametrize("argv,message", [
    (["--seed", "-1"], "--seed must be an int >= 0, got -1"),
    (["--n", "1"], "--n must be >= 2, got 1"),
    (["--trajectories", "1"], "--trajectories must be 0 or >= 2, got 1"),
    (["--confidence", "nan"], "--confidence must be in (0, 1), got nan"),
])
def test_bad_options_are_one_line_errors(sample_set, capsys, argv, message):
    root, set_id = sample_set
    assert main(["sensitivity", set_id, "--repo", str(root), "--no-progress", *argv]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1 and "Traceback" not in err
