"""The MDA as a function: fixed floats-and-reasons record, picklable, and one sample set from every entry point."""

import json
import math
import pickle
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import surromiss
from surromiss.cli import main
from surromiss.mda import MissionFunction
from surromiss.mda.cases import builtin_disciplines
from surromiss.mda.figures import figures_of_merit, record_outputs
from surromiss.mda.function import function_outputs

ROOT = Path(__file__).resolve().parents[1]
HORUS = ROOT / "examples" / "horus2b.toml"
RUN_DEPENDENT = ["elapsed", "worker", "finished"]  # and the time.* columns


def _untimed(values):
    return {k: v for k, v in values.items() if not k.startswith("time.")}


def _comparable(frame):
    drop = RUN_DEPENDENT + [c for c in frame.columns if c.startswith("time.")]
    return frame.drop(columns=drop).sort_values("sample_id").reset_index(drop=True)


def test_outputs_have_the_same_keys_for_a_failed_and_a_computed_design():
    ok = figures_of_merit({"mass": 1000.0, "trimmed_ok": True}, timings={"GEOM": 0.5, "FQA": 0.25}, total_time=0.75)
    failed = figures_of_merit({}, failure={"discipline": "GEOM", "type": "ValueError", "message": "bad span",
                                           "traceback": "Traceback ..."}, timings={}, total_time=0.1)
    a, b = function_outputs(ok, ["GEOM", "FQA"]), function_outputs(failed, ["GEOM", "FQA"])
    assert list(a) == list(b)
    # figures_of_merit without disciplines: the shipped disciplines' declarations
    assert set(a) == set(record_outputs(builtin_disciplines().values())) | {
        "reasons", "time.GEOM", "time.FQA", "time.total"}
    assert {"mass", "footprint_area", "flag.untrimmable", "flag.error", "feasible", "mda_converged"} <= set(a)
    assert all(type(v) is float for k, v in a.items() if k != "reasons")
    assert a["mass"] == 1000.0 and a["feasible"] == 1.0 and a["reasons"] == "" and a["time.FQA"] == 0.25
    assert b["feasible"] == 0.0 and b["flag.error"] == 1.0 and math.isnan(b["mass"]) and math.isnan(b["time.FQA"])
    assert b["reasons"] == "GEOM failed: ValueError: bad span"


def test_mission_function_is_picklable_and_describes_itself():
    spec = surromiss.load_mission(HORUS)
    f = MissionFunction(spec)
    x = {"system.cog.dx": 0.05, "mission.entry.flight_path_angle": math.radians(-1.3)}
    values, record = f(x), f.mda.evaluate(x)
    for key, v in values.items():  # the MDA's record, numbers as floats
        if key != "reasons" and not key.startswith("time."):
            assert v == float(record[key]) or (math.isnan(v) and math.isnan(record[key])), key
    assert values["reasons"] == record["reasons"] and "spec_hash" in record and "spec_hash" not in values
    assert isinstance(values["reasons"], str) and all(type(v) is float for k, v in values.items() if k != "reasons")
    clone = pickle.loads(pickle.dumps(f))
    assert clone._mda is None  # workers build their own MDA from the mission
    assert clone(x).keys() == values.keys()
    np.testing.assert_equal(_untimed(clone(x)), _untimed(values))  # NaN equal to NaN
    assert f.design_space == spec.design_space and f.cases is None
    assert f.source == {"mission": spec.name, "mission_hash": spec.hash(), "disciplines": f.mda.names}
    g = f.mda.as_function()
    assert isinstance(g, MissionFunction) and pickle.loads(pickle.dumps(g)).mda is not None
    two = MissionFunction(surromiss.load_mission(ROOT / "examples" / "horus_two_missions.toml"))
    assert len(two.cases) == 2


@pytest.mark.slow
def test_process_runner_gives_the_serial_values():
    from surromiss.evaluate import ProcessRunner

    f = MissionFunction(surromiss.load_mission(HORUS))
    designs = [{"system.cog.dx": dx, "mission.entry.flight_path_angle": math.radians(-1.2)} for dx in (-0.1, 0.1)]
    with ProcessRunner(n_workers=2) as runner:
        results = runner(f, designs)
    for res, d in zip(results, designs):
        assert res.ok and list(res.value) == list(f(d))
        np.testing.assert_equal(_untimed(res.value), _untimed(f(d)))


class _StopAfterDoe(Exception):
    pass


@pytest.mark.slow
def test_the_same_doe_from_the_cli_the_library_and_the_demo_is_the_same_sample_set(tmp_path, capsys, monkeypatch):
    import surromiss.optimize
    from surromiss.demo import DemoSettings, run_demo
    from surromiss.evaluate import SerialRunner, run_doe
    from surromiss.repository import Repository

    n = 4  # the smallest DOE the demo accepts
    code = main(["doe", str(HORUS), "--n", str(n), "--workers", "1", "--repo", str(tmp_path / "cli"), "--json"])
    cli = json.loads(capsys.readouterr().out)
    assert code == 0 and cli["status"] == "complete"

    spec = surromiss.load_mission(HORUS)
    with Repository(tmp_path / "lib") as repo:
        version = repo.save_mission(spec)
        c = spec.nominal()  # the mission's plan and seed, as surromiss doe takes them
        lib = run_doe(MissionFunction(spec), plan=c["configuration.doe.plan"], n=n, seed=c["configuration.doe.seed"],
                      runner=SerialRunner(), store=repo, parents=[version["id"]], progress=False)

    def stop(*args, **kwargs):  # the demo's DOE is stored before its study starts
        raise _StopAfterDoe

    monkeypatch.setattr(surromiss.optimize, "DynamicStudy", stop)
    with pytest.raises(_StopAfterDoe):
        run_demo(HORUS, tmp_path / "demo", DemoSettings.quick(n_doe=n, seed=0), progress=False, runner=SerialRunner())
    with Repository(tmp_path / "demo" / "repository") as repo:
        (demo_id,) = [r["id"] for r in repo.catalog.query("SELECT id FROM items WHERE kind = 'sample_set'")]

    assert cli["id"] == lib.set_id == demo_id
    frames = []
    for root in ("cli", "lib", "demo/repository"):
        with Repository(tmp_path / root) as repo:
            frames.append(repo.sample_set(demo_id).frame(include_failed=True))
    assert len(frames[0]) == n and list(frames[0].columns) == list(frames[1].columns) == list(frames[2].columns)
    pd.testing.assert_series_equal(frames[0].dtypes, frames[1].dtypes)
    pd.testing.assert_series_equal(frames[0].dtypes, frames[2].dtypes)
    assert {"reasons", "feasible", "flag.untrimmable"} <= set(frames[0].columns)
    assert "spec_hash" not in frames[0].columns and frames[0]["flag.untrimmable"].dtype == np.float64
    pd.testing.assert_frame_equal(_comparable(frames[0]), _comparable(frames[1]))
    pd.testing.assert_frame_equal(_comparable(frames[0]), _comparable(frames[2]))
