"""The CLI's defaults come from the mission file, else from the one default the schema declares."""

import argparse
import json
from dataclasses import dataclass

import pytest

from surromiss.cli import main
from surromiss.commands._common import declared_default
from surromiss.pipeline import mission_value
from surromiss.disciplines.base import schema_default
from surromiss.mission import load_mission
from surromiss.disciplines.settings import setting
from surromiss.mission.config import doe as doe_config
from surromiss.mission.config import optimization as optimization_config


@dataclass(frozen=True)
class SmallDOE(doe_config.DOESettings):
    """The same section with one default changed, in its one place."""

    n: int = setting(2, low=1, doc="number of samples")


@dataclass(frozen=True)
class SmallBudget(optimization_config.OptimizationSettings):
    budget: int = setting(11, low=1, doc="true MDA evaluations")


@pytest.fixture
def fresh_defaults(monkeypatch):
    """The declared defaults are read once per process: read them again while a test swaps a
    settings class, and after it has put it back (this teardown runs before monkeypatch's)."""
    schema_default.cache_clear()
    yield monkeypatch
    monkeypatch.undo()
    schema_default.cache_clear()


def _help(capsys, *argv):
    with pytest.raises(SystemExit):
        main([*argv, "--help"])
    return " ".join(capsys.readouterr().out.split())


def _doe(capsys, path, tmp_path, *extra):
    assert main(["doe", str(path), "--workers", "1", "--repo", str(tmp_path / "repo"), "--json", *extra]) == 0
    return json.loads(capsys.readouterr().out)


def test_help_names_the_mission_key_and_the_declared_default(capsys):
    text = _help(capsys, "doe")
    assert "number of design points (default: the mission file's configuration.doe.n, else 60)" in text
    assert "(default: the mission file's configuration.doe.plan, else lhs)" in text
    text = _help(capsys, "optimize")
    assert "(default: the mission file's configuration.optimization.budget, else 150)" in text
    assert "configuration.optimization.objectives, else [minimize dry_mass, maximize footprint_area]" in text


def test_one_declared_default_per_drifted_setting():
    # the DOE size and the optimisation budget had three values each (schema, CLI, demo)
    assert declared_default("configuration.doe.n") == 60
    assert declared_default("configuration.optimization.budget") == 150


def test_the_mission_files_value_beats_the_declared_default_and_the_option_beats_both(horus_path):
    spec = load_mission(horus_path)  # configuration.doe.n = 40, optimization.budget = 60
    assert mission_value(spec, "configuration.doe.n") == 40
    assert mission_value(spec, "configuration.doe.n", 7) == 7
    assert mission_value(spec, "configuration.optimization.budget") == 60


def test_changing_the_declared_default_changes_help_and_behaviour(capsys, tmp_path, write_mission, fresh_defaults):
    monkeypatch = fresh_defaults
    silent = write_mission(("n = 40\n", ""))  # the mission file says nothing about the DOE size
    monkeypatch.setattr(doe_config, "SETTINGS", SmallDOE)
    schema_default.cache_clear()
    assert "configuration.doe.n, else 2)" in _help(capsys, "doe")
    assert main(["show", str(silent), "--all", "--json"]) == 0
    shown = {p["path"]: p for p in json.loads(capsys.readouterr().out)["parameters"]}
    assert shown["configuration.doe.n"]["value"] == 2 and not shown["configuration.doe.n"]["given"]
    out = _doe(capsys, silent, tmp_path)
    assert out["n_ok"] == 2 and out["plan"] == "lhs" and out["seed"] == 0
    assert _doe(capsys, silent, tmp_path, "--n", "1")["n_ok"] == 1


def test_optimize_reads_budget_and_mode_from_the_mission(write_mission, fresh_defaults):
    monkeypatch = fresh_defaults
    from surromiss.commands.optimize import _settings, register

    parser = argparse.ArgumentParser()
    register(parser.add_subparsers())
    path = write_mission(("budget = 60\n", 'budget = 9\nmode = "static"\n'))
    spec = load_mission(path)
    objectives, constraints, budget, seed, mode = _settings(parser.parse_args(["optimize", str(path)]), spec)
    assert (budget, mode, seed) == (9, "static", 0)
    assert objectives == ["maximize footprint_area", "maximize corridor_mean_width"]
    assert constraints == ["corridor_min_width >= 0"]
    args = parser.parse_args(["optimize", str(path), "--budget", "5", "--mode", "dynamic"])
    assert _settings(args, spec)[2:] == (5, 0, "dynamic")
    monkeypatch.setattr(optimization_config, "SETTINGS", SmallBudget)
    schema_default.cache_clear()
    silent = load_mission(write_mission(("budget = 60\n", "")))
    assert _settings(parser.parse_args(["optimize", str(path)]), silent)[2] == 11
