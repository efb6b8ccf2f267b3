"""`surromiss fit`: default outputs (figures of merit only), the models stored in the catalogue with the
sample set as parent, the accuracy report, and one-line errors."""

import json

import numpy as np
import pandas as pd
import pytest

from surromiss.cli import main
from surromiss.commands.fit import choose_columns
from surromiss.design_space import DesignSpace
from surromiss.evaluate import SerialRunner, run_doe
from surromiss.repository import Repository
from surromiss.surrogates import make_model


def _toy(design):
    x, y = float(design["a"]), float(design["b"])
    return {"f": 1.0 + 2.0 * x - y, "g": np.sin(3.0 * x) * y, "reasons": "" if x < 1 else "x large",
            "flag.big": x > 1.5, "feasible": x <= 1.5, "time.total": 0.01 * x, "mda_iterations": 1 + int(x),
            "never": float("nan"), "constant": 3.0, "copy_of_a": x}


SPACE = DesignSpace(("a", "b"), (0.0, -1.0), (2.0, 1.0), units=("m", "-"))


@pytest.fixture()
def sample_set(tmp_path):
    repo = Repository(tmp_path / "repo")
    mission = repo.save_mission({"a": {"kind": "optimization", "lower": 0.0, "upper": 2.0}}, name="toy")
    doe = run_doe(_toy, SPACE, plan="lhs", n=20, seed=0, runner=SerialRunner(), store=repo, parents=[mission["id"]])
    repo.close()
    return tmp_path / "repo", doe.set_id, mission["id"]


def test_default_outputs_are_the_figures_of_merit_with_pandas_string_columns(sample_set):
    root, set_id, _ = sample_set
    with Repository(root) as repo:
        ss = repo.sample_set(set_id)
        df, man = ss.frame(), ss.manifest
    assert not pd.api.types.is_numeric_dtype(df["reasons"].dtype)  # the column that crashed np.issubdtype
    inputs, outputs, skipped = choose_columns(df, man)
    assert inputs == ["a", "b"] and outputs == ["f", "g"]
    assert set(skipped) == {"never", "constant", "copy_of_a"}
    assert "finite in 0 of 20" in skipped["never"] and skipped["constant"] == "constant (3)"
    with pytest.raises(Exception, match="column 'reasons' is not numeric"):
        choose_columns(df, man, outputs=["reasons"])


@pytest.mark.slow
def test_fit_stores_every_family_in_the_catalogue(sample_set, tmp_path, capsys):
    root, set_id, mission_id = sample_set
    report = tmp_path / "acc.html"
    assert main(["fit", str(root / "doe" / set_id), "--models", "rsm,rbf", "--cv", "4", "--report", str(report),
                 "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["outputs"] == ["f", "g"] and out["n_samples"] == 20 and out["sample_set"] == set_id
    assert set(out["models"]) == {"rsm", "rbf"} and out["metrics"]["rsm"]["f"]["nrmse"] < 1e-10
    mean = {m: np.mean([v["nrmse"] for v in out["metrics"][m].values()]) for m in ("rsm", "rbf")}
    best = min(mean, key=mean.get)
    assert out["best_family"] == best
    assert not (tmp_path / "models").exists()  # nothing outside the catalogue
    with Repository(root) as repo:
        sm = repo.load_model(out["models"]["rsm"])
        assert sm.parents == [set_id] and sm.output_names == ["f", "g"]
        X, Y = repo.sample_set(set_id).arrays(["f", "g"])
        np.testing.assert_allclose(sm.model.predict(X), make_model("rsm").fit(X, Y).predict(X), rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(sm.model.predict(X)[:, 0], Y[:, 0], atol=1e-10)  # f is a plane
        assert [c["kind"] for c in repo.lineage(sm.id)] == ["mission", "sample_set", "model"]
        assert repo.verify() == []
    page = report.read_text()
    assert mission_id in page and set_id in page and out["models"]["rbf"] in page
    assert page.count("data:image/png;base64,") == 2 and "<tr class='good'>" in page
    # again by id, text output: same content, same ids
    assert main(["fit", set_id[:8], "--repo", str(root), "--models", "rsm,rbf", "--cv", "4",
                 "--report", str(report)]) == 0
    text = capsys.readouterr().out
    assert f"model {best:8s} {out['models'][best]}   <- best overall" in text
    assert "outputs not fitted: " in text and "never (finite in 0 of 20 samples (need 10))" in text
    assert "constant (constant (3))" in text and "copy_of_a (a copy of an input)" in text
    assert main(["repo", "show", out["models"]["rsm"][:8], "--repo", str(root)]) == 0
    shown = capsys.readouterr().out
    assert f"chain         mission {mission_id} -> sample_set {set_id} -> model {out['models']['rsm']}" in shown


def test_fit_a_table_and_one_line_errors(sample_set, tmp_path, capsys):
    root, set_id, _ = sample_set
    rng = np.random.default_rng(0)
    X = rng.random((30, 2))
    df = pd.DataFrame({"x.a": X[:, 0], "x.b": X[:, 1], "y.f": 1 + X[:, 0] - 2 * X[:, 1],
                       "y.g": np.sin(3 * X[:, 0]) + X[:, 1]})
    df.loc[4, "y.g"] = np.nan
    csv = tmp_path / "s.csv"
    df.to_csv(csv, index=False)
    assert main(["fit", str(csv), "--models", "rsm", "--cv", "3", "--no-save", "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    assert s["inputs"] == ["x.a", "x.b"] and s["outputs"] == ["y.f", "y.g"] and "models" not in s
    assert s["n_samples"] == 29 and s["n_excluded_nan"] == 1
    assert main(["fit", str(csv), "--models", "rsm", "--cv", "3", "--repo", str(tmp_path / "r2"),
                 "--report", str(tmp_path / "a.html"), "--json"]) == 0
    mid = json.loads(capsys.readouterr().out)["models"]["rsm"]
    with Repository(tmp_path / "r2") as repo:
        sm = repo.load_model(mid)
        assert sm.parents == [] and sm.meta["samples"] == "s.csv" and sm.lower is None
    assert main(["fit", str(csv), "--models", "gp", "--no-save"]) == 2
    assert main(["fit", str(csv), "--outputs", "nope", "--no-save"]) == 2
    assert main(["fit", str(tmp_path / "missing.csv")]) == 2
    assert main(["fit", str(root / "doe" / set_id), "--models", "rsm", "--repo", str(tmp_path / "r2")]) == 2
    err = capsys.readouterr().err
    assert "unknown surrogate 'gp'" in err and "unknown column(s) nope" in err and "no such file" in err
    assert f"sample set {set_id} is not in repository" in err and "Traceback" not in err


@pytest.mark.slow
def test_doe_fit_report_chain_on_horus(tmp_path, capsys, horus_path):
    """The user's chain on a small HORUS-2B DOE: doe -> fit (no --outputs) -> a study on the model -> report."""
    from surromiss.report.study import build_study_report

    root = tmp_path / "R"
    assert main(["doe", str(horus_path), "--n", "8", "--repo", str(root), "--workers", "1", "--no-progress",
                 "--json"]) == 0
    set_id = json.loads(capsys.readouterr().out)["id"]
    assert main(["fit", str(root / "doe" / set_id), "--models", "rsm,rbf", "--cv", "4", "--repo", str(root),
                 "--report", str(tmp_path / "acc.html"), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    fitted = set(out["outputs"])
    assert {"corridor_mean_width", "stable_fraction", "max_lift_to_drag", "footprint_area"} <= fitted
    assert not fitted & {"feasible", "mda_iterations", "time.total", "flag.untrimmable", "point", "elapsed",
                         "mass", "system.cog.dx", "entry_flight_path_angle"}
    with Repository(root) as repo:
        sm = repo.load_model(out["models"]["rbf"])
        assert sm.units == ["m", "deg"] and sm.input_names == ["system.cog.dx", "mission.entry.flight_path_angle"]
        result = {"variable_names": sm.input_names, "objective_names": ["corridor_mean_width"], "n_evaluations": 0,
                  "front": {"X": [], "F": []}}
        study = repo.save_study("on the model", {"result.json": json.dumps(result).encode()}, parents=[sm.id])
        text = build_study_report(repo, study["id"]).render()
    mission_id = repo.lineage(sm.id)[0]["id"]
    assert f"mission {mission_id} -&gt; sample set {set_id} -&gt; model {sm.id} -&gt; study {study['id']}" in text


def test_fit_defaults_come_from_the_sample_sets_mission(tmp_path, capsys):
    """Without --models/--cv, fit takes configuration.surrogates of the mission version the sample
    set was drawn from; without those keys, the declared defaults."""
    repo = Repository(tmp_path / "repo")
    content = {"a": {"kind": "optimization", "lower": 0.0, "upper": 2.0},
               "configuration.surrogates.models": {"kind": "invariant", "value": ["rsm"]},
               "configuration.surrogates.cv": {"kind": "invariant", "value": 4}}
    mission = repo.save_mission(content, name="toy-rsm")
    doe = run_doe(_toy, SPACE, plan="lhs", n=12, seed=1, runner=SerialRunner(), store=repo, parents=[mission["id"]])
    repo.close()
    assert main(["fit", str(tmp_path / "repo" / "doe" / doe.set_id), "--no-save", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out["metrics"]) == {"rsm"} and out["cv"] == "4-fold"


def test_fit_defaults_without_a_mission_are_the_declared_ones(sample_set, capsys):
    from surromiss.commands._common import declared_default

    root, set_id, _ = sample_set  # its mission sets no configuration.surrogates
    assert main(["fit", str(root / "doe" / set_id), "--no-save", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out["metrics"]) == set(declared_default("configuration.surrogates.models"))
    assert out["cv"] == f"{declared_default('configuration.surrogates.cv')}-fold"


def test_rows_with_missing_inputs_are_one_error_naming_the_table(tmp_path, capsys):
    table = tmp_path / "t.csv"
    pd.DataFrame({"a": [0, 1, np.nan, 3, 4, 5], "b": [1, 2, 3, 4, 5, 6], "y": [1, 4, 9, 16, 25, 36.0]}).to_csv(
        table, index=False)
    assert main(["fit", str(table), "--inputs", "a,b", "--outputs", "y", "--models", "rsm", "--cv", "2",
                 "--no-save"]) == 2
    assert f"{table}: 1 rows have missing inputs; remove them first" in capsys.readouterr().err


def _small_table(tmp_path):
    table = tmp_path / "t.csv"
    a = np.linspace(0.0, 1.0, 8)
    pd.DataFrame({"a": a, "b": a[::-1] ** 2, "y": a + a ** 2}).to_csv(table, index=False)
    return table


@pytest.mark.parametrize("seed", ["-1", str(2 ** 32)])
def test_fit_seed_out_of_range_is_one_line(tmp_path, capsys, seed):
    # issue 18 row 13: `fit --seed -1` gave numpy's "Seed must be between 0 and 2**32 - 1" traceback
    assert main(["fit", str(_small_table(tmp_path)), "--inputs", "a,b", "--outputs", "y", "--models", "rsm",
                 "--cv", "2", "--no-save", "--seed", seed]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--seed" in err and seed in err and "4294967295" in err


@pytest.mark.parametrize("inputs,outputs", [("y", "y"), ("a,y", "y,b")])
def test_fit_an_input_as_output_is_refused(tmp_path, capsys, inputs, outputs):
    # issue 18 row 15: `fit --inputs Y --outputs Y` fitted the identity
    assert main(["fit", str(_small_table(tmp_path)), "--inputs", inputs, "--outputs", outputs, "--models", "rsm",
                 "--cv", "2", "--no-save"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "both an input and an output" in err and "'y'" in err


@pytest.mark.parametrize("argv,message", [
    (["--inputs", "a,a", "--outputs", "y"], "column(s) 'a' given twice in the inputs; expected each column once"),
    (["--inputs", "a,b", "--outputs", "y,y"], "column(s) 'y' given twice in the outputs; expected each column once"),
])
def test_fit_a_column_given_twice_is_refused(tmp_path, capsys, argv, message):
    assert main(["fit", str(_small_table(tmp_path)), *argv, "--models", "rsm", "--cv", "2", "--no-save"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err


def test_fit_more_folds_than_samples_is_refused_naming_the_range(tmp_path, capsys):
    table = _small_table(tmp_path)
    n = len(pd.read_csv(table))
    assert main(["fit", str(table), "--inputs", "a,b", "--outputs", "y", "--models", "rsm", "--cv", str(n + 1),
                 "--no-save"]) == 2
    err = capsys.readouterr().err
    assert f"--cv {n + 1} needs at least {n + 1} samples, the table has {n}; expected --cv from 2 to {n}, or 'loo'" \
        in err and err.count("\n") == 1


def test_fit_takes_a_sample_set_id_of_the_repository_it_runs_in(sample_set, monkeypatch, capsys):
    root, set_id, _ = sample_set
    monkeypatch.chdir(root)
    assert main(["fit", set_id[:8], "--models", "rsm", "--cv", "3", "--no-save", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["sample_set"] == set_id
    monkeypatch.chdir(root.parent)  # no repository here
    assert main(["fit", set_id[:8], "--models", "rsm", "--no-save"]) == 2
    assert "no such file (nor a sample set of a repository here: give --repo)" in capsys.readouterr().err
