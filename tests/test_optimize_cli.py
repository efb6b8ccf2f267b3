"""``surromiss optimize``: user mistakes exit 2 with one line; a tiny run on the HORUS family."""

import json
import os

import pytest

from surromiss.cli import main

HERE = os.path.dirname(os.path.abspath(__file__))
FAMILY = os.path.join(HERE, "..", "examples", "horus_family.toml")


def test_bad_objective_string_exits_2_with_one_line(capsys):
    if not os.path.exists(FAMILY):
        pytest.skip("examples/horus_family.toml not present")
    rc = main(["optimize", FAMILY, "--objectives", "optimise dry_mass", "--budget", "10"])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and "minimize NAME" in err[0]


def test_missing_file_exits_2(capsys, tmp_path):
    rc = main(["optimize", str(tmp_path / "nope.toml")])
    assert rc == 2 and "error" in capsys.readouterr().err


@pytest.mark.slow
def test_tiny_static_run_on_the_horus_family(capsys, tmp_path):
    if not os.path.exists(FAMILY):
        pytest.skip("examples/horus_family.toml not present")
    rc = main(["optimize", FAMILY, "--static", "--budget", "10", "--n-verify", "3", "--out", str(tmp_path),
               "--json"])
    out = json.loads(capsys.readouterr().out)
    assert rc == 0 and out["n_evaluations"] == 10
    assert len(out["front"]["X"]) == len(out["predicted"]["error"])
    assert (tmp_path / "result.json").exists() and (tmp_path / "history.json").exists()


@pytest.mark.slow
def test_two_mission_family_reports_the_common_feasible_space(capsys, tmp_path):
    mission = os.path.join(os.path.dirname(FAMILY), "horus_family_two_fpa.toml")
    rc = main(["optimize", str(mission), "--objectives", "minimize dry_mass", "maximize max_crossrange",
               "--constraints", "corridor_min_width >= 0", "max_crossrange >= 1.0e6", "--budget", "6",
               "--n-init", "4", "--batch-size", "2", "--n-cases-samples", "6", "--out", str(tmp_path / "out"),
               "--json"])
    out = json.loads(capsys.readouterr().out)
    assert rc == 0 and out["n_cases"] == 2 and out["n_evaluations"] == 6
    common = json.loads((tmp_path / "out" / "common_feasible.json").read_text())
    feas = common["feasible"]
    assert len(feas) == 6 and all(len(r) == 2 for r in feas)
    some = [a != b for a, b in feas]
    assert out["common_feasible"]["n_fly_some_not_all"] == sum(some)
    assert common["flies_all"] == [a and b for a, b in feas]


HORUS = os.path.join(HERE, "..", "examples", "horus2b.toml")


@pytest.mark.parametrize("extra,match", [
    (["--from-doe", "abcd"], "--from-doe needs --repo"),
    (["--ref-point", "1.0"], "--ref-point needs one value per objective (2), got 1"),
])
def test_bad_study_start_exits_2_with_one_line(capsys, extra, match, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # no repository here
    rc = main(["optimize", HORUS, "--budget", "4"] + extra)
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and match in err[0]


@pytest.mark.parametrize("flag", ["--from-doe", "--from-model"])
def test_a_stored_start_is_looked_up_in_the_repository_the_command_runs_in(capsys, tmp_path, monkeypatch, flag):
    from surromiss.repository import Repository

    with Repository(tmp_path) as repo:
        repo.save_mission({"a": {"kind": "optimization", "lower": 0.0, "upper": 1.0}}, name="m")
    monkeypatch.chdir(tmp_path)
    rc = main(["optimize", HORUS, "--budget", "4", flag, "zzzz"])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and f"{flag} zzzz: no item with id 'zzzz'" in err[0]


def test_unknown_sample_set_exits_2(capsys, tmp_path):
    rc = main(["optimize", HORUS, "--budget", "4", "--repo", str(tmp_path / "R"), "--from-doe", "zzzz"])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and "--from-doe zzzz: no item with id 'zzzz'" in err[0]


@pytest.mark.slow
def test_study_from_a_stored_doe_is_linked_to_it_and_its_mission(capsys, tmp_path):
    from surromiss.repository import Repository

    repo = str(tmp_path / "R")
    assert main(["doe", HORUS, "--n", "6", "--workers", "1", "--no-progress", "--repo", repo, "--json"]) == 0
    doe = json.loads(capsys.readouterr().out)
    rc = main(["optimize", HORUS, "--repo", repo, "--from-doe", doe["id"][:6], "--budget", "2",
               "--batch-size", "2", "--json"])
    out = json.loads(capsys.readouterr().out)
    assert rc == 0 and out["n_evaluations"] == 2  # the 6 DOE samples are not counted
    assert [h["n_prior"] for h in out["history"]] == [6, 6]
    item = Repository(repo).show(out["saved"]["repository"]["id"])
    assert item["meta"]["sample_set_id"] == doe["id"] and item["meta"]["mission_id"] == doe["mission_id"]
    assert {p["id"] for p in item["parents"]} == {doe["id"], doe["mission_id"]}


@pytest.mark.parametrize("extra,match", [
    (["--from-model", "abcd"], "--from-model needs --repo"),
    (["--from-model", "abcd", "--from-doe", "abcd", "--repo", "R"], "give --from-doe or --from-model, not both"),
])
def test_bad_model_start_exits_2_with_one_line(capsys, extra, match, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    rc = main(["optimize", HORUS, "--static"] + extra)
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and match in err[0]


def test_unknown_model_exits_2(capsys, tmp_path):
    rc = main(["optimize", HORUS, "--static", "--repo", str(tmp_path / "R"), "--from-model", "zzzz"])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and "--from-model zzzz: no item with id 'zzzz'" in err[0]
