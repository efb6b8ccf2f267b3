"""DOE: same sample set on every runner, closed-form values, failures, kill-and-resume."""

import json
import os
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pandas as pd
import pytest

from surromiss.errors import ConfigError
from surromiss.evaluate import DaskRunner, ProcessRunner, SerialRunner, run_doe
from surromiss.evaluate.doe import Doe
from surromiss.evaluate.toys import BRANIN_SPACE, SlowBranin, branin
from surromiss.repository import Repository, sample_id
from surromiss.sampling import sample

RUN_COLUMNS = ["elapsed", "worker", "finished"]


def _data(frame):
    return frame.drop(columns=RUN_COLUMNS).reset_index(drop=True)


def test_a_runner_with_a_bad_timeout_is_refused_before_the_sample_set_is_created(tmp_path):
    with pytest.raises(ConfigError, match="'timeout' parameter of SerialRunner must be a finite number > 0"):
        run_doe(branin, BRANIN_SPACE, plan="lhs", n=4, seed=0, runner=SerialRunner(timeout=float("nan")),
                store=tmp_path / "r")
    assert Repository(tmp_path / "r").items("sample_set") == []


def test_serial_doe_values_match_the_function(tmp_path):
    rep = run_doe(branin, BRANIN_SPACE, plan="lhs", n=30, seed=1, runner=SerialRunner(), store=tmp_path)
    df = rep.frame
    x = sample("lhs", [BRANIN_SPACE["x1"], BRANIN_SPACE["x2"]], 30, seed=1)
    np.testing.assert_array_equal(df[["x1", "x2"]].to_numpy(), x)
    assert list(df["sample_id"]) == [sample_id(p, 0) for p in x]
    ok = df["status"] == "ok"
    expect = [branin({"x1": a, "x2": b})["f"] for a, b in x[ok.to_numpy()]]
    np.testing.assert_allclose(df.loc[ok, "f"].to_numpy(), expect, rtol=0, atol=0)
    failed = x[:, 0] + x[:, 1] > 19.5
    assert rep.n_failed == int(failed.sum()) > 0
    np.testing.assert_array_equal(~ok.to_numpy(), failed)
    m = rep.sample_set.manifest
    assert m["status"] == "complete" and m["seed"] == 1 and m["plan"]["name"] == "lhs"
    assert m["counts"] == {"total": 30, "stored": 30, "ok": 30 - rep.n_failed, "failed": rep.n_failed}
    f0 = m["failures"][0]
    assert f0["type"] == "ValueError" and "toy failure" in f0["message"] and "Traceback" in f0["traceback"]
    assert (tmp_path / "doe" / rep.set_id / "samples.parquet").exists()
    assert Repository(tmp_path).show(rep.set_id)["status"] == "complete"


@pytest.mark.slow
def test_same_sample_set_on_serial_process_and_dask(tmp_path):
    cases = [{"mission.target": "A"}, {"mission.target": "B"}]
    kwargs = dict(design_space=BRANIN_SPACE, plan="sobol", n=16, seed=3, cases=cases, progress=False)
    ref = run_doe(branin, runner=SerialRunner(), store=tmp_path / "s", **kwargs)
    with ProcessRunner(n_workers=2) as pr:
        proc = run_doe(branin, runner=pr, store=tmp_path / "p", **kwargs)
    with DaskRunner(n_workers=2) as dr:
        dask = run_doe(branin, runner=dr, store=tmp_path / "d", **kwargs)
    assert ref.set_id == proc.set_id == dask.set_id
    assert len(ref.frame) == 32 and set(ref.frame["case"]) == {0, 1}
    pd.testing.assert_frame_equal(_data(ref.frame), _data(proc.frame))
    pd.testing.assert_frame_equal(_data(ref.frame), _data(dask.frame))
    assert proc.frame["worker"].nunique() == 2
    # case 1 adds 100 to f: the case index reached the function
    f = ref.frame.pivot(index="point", columns="case", values="f").dropna()
    np.testing.assert_allclose(f[1] - f[0], 100.0)


def test_rerun_evaluates_only_missing_and_retry_failed(tmp_path):
    first = run_doe(branin, BRANIN_SPACE, plan="halton", n=20, seed=0, runner=SerialRunner(), store=tmp_path)
    again = run_doe(branin, BRANIN_SPACE, plan="halton", n=20, seed=0, runner=SerialRunner(), store=tmp_path)
    assert again.set_id == first.set_id and again.n_evaluated == 0 and again.n_existing == 20
    retry = run_doe(branin, BRANIN_SPACE, plan="halton", n=20, seed=0, runner=SerialRunner(), store=tmp_path,
                    retry_failed=True)
    assert retry.n_evaluated == first.n_failed > 0
    assert len(retry.frame) == 20 and retry.frame["sample_id"].is_unique
    assert len(retry.sample_set.manifest["runs"]) == 3
    other = run_doe(branin, BRANIN_SPACE, plan="halton", n=20, seed=1, runner=SerialRunner(), store=tmp_path)
    assert other.set_id != first.set_id  # the seed is part of the address


def test_doe_validation(tmp_path):
    with pytest.raises(ConfigError, match=r"variable .x1.: bounds must be finite with lower < upper, got \[1.0, 0.0\]"):
        run_doe(branin, {"x1": (1, 0)}, plan="lhs", n=5, seed=0, runner=SerialRunner(), store=tmp_path)
    with pytest.raises(ConfigError, match="flush_every"):
        run_doe(branin, BRANIN_SPACE, plan="lhs", n=5, seed=0, runner=SerialRunner(), store=tmp_path, flush_every=0)
    with pytest.raises(ConfigError, match="Unknown sampling plan"):
        Doe(branin, BRANIN_SPACE, plan="latin", n=5, seed=0)


_CHILD = textwrap.dedent("""
    import sys
    from surromiss.evaluate import ProcessRunner, run_doe
    from surromiss.evaluate.toys import BRANIN_SPACE, SlowBranin
    root, log, n = sys.argv[1], sys.argv[2], int(sys.argv[3])
    with ProcessRunner(n_workers=2) as runner:
        run_doe(SlowBranin(0.2, log), BRANIN_SPACE, plan="lhs", n=n, seed=5, runner=runner, store=root,
                flush_every=1, progress=False)
""")


def _default_sigint():
    """The child's Ctrl-C as a user's shell gives it: Python raises KeyboardInterrupt only if SIGINT
    is not ignored when it starts, and an ignored SIGINT is inherited across exec (a child that
    inherited it ignored the signal and finished its DOE with exit status 0)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


@pytest.mark.slow
@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGINT])
def test_killed_doe_resumes_without_duplicate_or_missing(tmp_path, sig):
    n = 40
    log_path = tmp_path / "evals.log"
    env = dict(os.environ, PYTHONPATH=os.getcwd())
    child = subprocess.Popen([sys.executable, "-c", _CHILD, str(tmp_path), str(log_path), str(n)],
                             env=env, stderr=subprocess.PIPE, start_new_session=True,
                             preexec_fn=_default_sigint)
    doe = Doe(SlowBranin(0.2, str(log_path)), BRANIN_SPACE, plan="lhs", n=n, seed=5)
    parts = tmp_path / "doe" / doe.id / "parts"
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        if parts.is_dir() and len(list(parts.glob("part-*.parquet"))) >= 8:
            break
        time.sleep(0.02)
    else:
        child.kill()
        pytest.fail("the DOE child never wrote 8 parts")
    # 40 samples of 0.2 s on 2 workers take 4 s: the kill lands mid-run even on a loaded machine
    os.killpg(child.pid, sig)  # the whole process group, as Ctrl-C or a kill would
    child.wait(timeout=30)
    assert child.returncode != 0, child.stderr.read().decode()[-2000:]
    repo = Repository(tmp_path)
    partial = repo.sample_set(doe.id).frame()
    assert 8 <= len(partial) < n and partial["sample_id"].is_unique
    if sig == signal.SIGINT:
        assert repo.sample_set(doe.id).manifest["status"] == "interrupted"
    n_before = len(log_path.read_text().splitlines())
    rep = doe.run(SerialRunner(), tmp_path, progress=False)
    assert rep.n_existing == len(partial) and rep.n_evaluated == n - len(partial)
    final = rep.frame
    assert len(final) == n and final["sample_id"].is_unique
    assert set(final["sample_id"]) == set(doe.design()["sample_id"])
    assert rep.status == "complete"
    evaluated_again = len(log_path.read_text().splitlines()) - n_before
    assert evaluated_again == n - len(partial)
    # the rows kept from the killed run are the ones it wrote, untouched
    kept = final.set_index("sample_id").loc[partial["sample_id"], ["f", "status"]]
    pd.testing.assert_frame_equal(kept.reset_index(drop=True),
                                  partial[["f", "status"]].reset_index(drop=True))
    manifest = json.loads((tmp_path / "doe" / doe.id / "manifest.json").read_text())
    assert manifest["counts"]["stored"] == n


def test_progress_bar_shows_rate_and_eta_on_stderr(tmp_path, capsys):
    run_doe(SlowBranin(0.04), BRANIN_SPACE, plan="random", n=20, seed=0, runner=SerialRunner(),
            store=tmp_path, progress=True)
    err = capsys.readouterr().err
    assert "20/20" in err and "sample/s" in err
    assert "<" in err  # elapsed<remaining (the ETA)


def test_arrays_for_fitting(tmp_path):
    rep = run_doe(branin, BRANIN_SPACE, plan="lhs", n=12, seed=0, runner=SerialRunner(), store=tmp_path)
    X, Y = rep.sample_set.arrays(["f", "g"])
    assert X.shape == (rep.n_ok, 2) and Y.shape == (rep.n_ok, 2)
    np.testing.assert_allclose(Y[:, 1], X[:, 0] - X[:, 1])


# -- issue 18 row 9: a serial-run timeout is a failed sample, whatever the evaluated code catches ----------
def _slow_genfromtxt(*args, **kwargs):
    time.sleep(10.0)  # a table on a slow file system


def _reads_the_tables(folder, design):
    from surromiss.disciplines.aero.database import AeroDatabase

    return {"f": float(AeroDatabase.from_csv(folder).CL.mean())}


_SLEEP = {"s": 10.0}


def _sleepy_mda(design):
    from surromiss.disciplines import Discipline, Variable
    from surromiss.mda import MDA

    class Sleepy(Discipline):
        name = "sleepy"
        inputs = (Variable("a"),)
        outputs = (Variable("f"),)

        def compute(self, inputs):
            time.sleep(_SLEEP["s"])
            return {"f": inputs["a"]}

    return MDA([Sleepy()]).run({"a": float(design["x1"])}).record


@pytest.mark.parametrize("where", ["table reader", "discipline"])
def test_serial_timeout_is_a_failed_sample_and_is_retried(tmp_path, monkeypatch, where):
    import functools

    from surromiss.disciplines.aero.database import AeroDatabase

    folder = tmp_path / "tables"
    AeroDatabase.from_csv("builtin:horus2b").to_csv(folder)
    if where == "table reader":  # its `except OSError` took the TimeoutError for "cannot read the table"
        monkeypatch.setattr(np, "genfromtxt", _slow_genfromtxt)
        f = functools.partial(_reads_the_tables, folder)
    else:  # the MDA's `except Exception` stored it as status ok with flag.error
        f = _sleepy_mda
    t0 = time.perf_counter()
    rep = run_doe(f, BRANIN_SPACE, plan="lhs", n=2, seed=0, runner=SerialRunner(timeout=0.2), store=tmp_path / "r")
    assert time.perf_counter() - t0 < 8
    df = rep.frame
    assert list(df["status"]) == ["error", "error"] and rep.n_failed == 2
    assert all(t.endswith("SampleTimeout") for t in df["error_type"])
    assert all("timeout of 0.2 s" in m for m in df["error_message"])
    monkeypatch.undo()  # the file system is fast again
    monkeypatch.setitem(_SLEEP, "s", 0.0)
    retry = run_doe(f, BRANIN_SPACE, plan="lhs", n=2, seed=0, runner=SerialRunner(), store=tmp_path / "r",
                    retry_failed=True)
    assert retry.n_evaluated == 2 and list(retry.frame["status"]) == ["ok", "ok"]


@pytest.mark.slow
def test_an_empty_table_makes_failed_samples_naming_it(tmp_path, write_mission, capsys):
    # issue 18 row 10: an empty clean.csv raised IndexError (no file named) and the DOE counted the samples ok
    from surromiss.cli import main

    (tmp_path / "tabs").mkdir()
    (tmp_path / "tabs" / "clean.csv").write_text("")
    mission = write_mission(('tables = "builtin:horus2b"', 'tables = "tabs"'))
    assert main(["doe", str(mission), "--n", "2", "--workers", "1", "--no-progress", "--repo", str(tmp_path / "r"),
                 "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["n_ok"] == 0 and out["n_failed"] == 2
    frame = pd.read_parquet(next((tmp_path / "r" / "doe").glob("*/samples.parquet")))
    assert set(frame["status"]) == {"error"} and set(frame["error_type"]) == {"surromiss.errors.ConfigError"}
    assert all(f"{tmp_path / 'tabs' / 'clean.csv'}: the table is empty" in m for m in frame["error_message"])
