"""Runners: same results everywhere, errors/timeouts/crashes recorded per item, Dask cluster."""

import time

import pytest

from surromiss.errors import ConfigError
from surromiss.evaluate import DaskRunner, ProcessRunner, SerialRunner, make_runner
from surromiss.evaluate.toys import misbehave, square


@pytest.fixture(scope="module")
def process_runner():
    with ProcessRunner(n_workers=2, timeout=2.0) as runner:
        yield runner


@pytest.fixture(scope="module")
def dask_runner():
    runner = DaskRunner(n_workers=2, timeout=2.0)
    try:
        yield runner
    finally:
        runner.close()


def _check_squares(results, n):
    assert [r.index for r in results] == list(range(n))
    assert [r.value for r in results] == [i * i for i in range(n)]
    assert all(r.ok and r.elapsed >= 0 and r.worker for r in results)


def test_serial_runner_values_and_error_record():
    runner = SerialRunner()
    _check_squares(runner(square, range(6)), 6)
    res = runner.map(misbehave, [2, 3])
    assert res[0].value == 4
    err = res[1].error
    assert not res[1].ok and res[1].value is None
    assert err.type == "ValueError" and err.message == "bad three"
    assert "Traceback" in err.traceback and "bad three" in err.traceback


def test_serial_runner_timeout_interrupts():
    t0 = time.perf_counter()
    res = SerialRunner(timeout=0.3)(misbehave, [5, 4])
    assert time.perf_counter() - t0 < 5
    assert res[0].error.type.endswith("SampleTimeout")
    assert res[1].value == 16


def test_process_runner_same_as_serial(process_runner):
    _check_squares(process_runner(square, range(20)), 20)
    workers = {r.worker for r in process_runner(square, range(20))}
    assert len(workers) == 2  # both workers took part


def test_process_runner_isolates_error_timeout_and_crash(process_runner):
    t0 = time.perf_counter()
    res = process_runner(misbehave, range(10))
    assert time.perf_counter() - t0 < 15
    by_index = {r.index: r for r in res}
    assert sorted(by_index) == list(range(10))
    assert by_index[3].error.type == "ValueError"
    assert by_index[5].error.type.endswith("SampleTimeout")
    assert by_index[7].error.type.endswith("WorkerLost")
    for i in (0, 1, 2, 4, 6, 8, 9):
        assert by_index[i].value == i * i
    # the pool recovered: a later call works on two live workers
    _check_squares(process_runner(square, range(8)), 8)


def test_process_runner_streams_every_index_once(process_runner):
    seen = [r.index for r in process_runner.imap(square, range(30))]
    assert sorted(seen) == list(range(30))


def test_runner_parameter_validation():
    with pytest.raises(ConfigError, match="'n_workers' parameter of ProcessRunner must be an int >= 1"):
        ProcessRunner(n_workers=0)(square, [1])
    with pytest.raises(ConfigError, match="'timeout' parameter of SerialRunner"):
        SerialRunner(timeout=-1)(square, [1])
    with pytest.raises(ConfigError, match="picklable"):
        ProcessRunner(n_workers=1)(lambda i: i, [1])
    with pytest.raises(ConfigError, match="'n_workers' parameter of DaskRunner"):
        DaskRunner(n_workers=0)(square, [1])


@pytest.mark.parametrize("timeout", [float("nan"), float("inf"), 0, -1.0, True, "5"])
def test_a_timeout_that_is_not_a_finite_positive_number_is_refused_before_any_evaluation(timeout):
    expected = (r"The 'timeout' parameter of {} must be a finite number > 0 \(seconds\) or None \(no limit\), "
                r"got ")
    for runner in (SerialRunner(timeout=timeout), ProcessRunner(n_workers=1, timeout=timeout),
                   DaskRunner(n_workers=1, timeout=timeout)):
        with pytest.raises(ConfigError, match=expected.format(type(runner).__name__)):
            runner.check()
    for workers, scheduler in ((1, None), (2, None), (None, "tcp://127.0.0.1:1")):
        with pytest.raises(ConfigError, match="'timeout' parameter of"):
            make_runner(workers=workers, scheduler=scheduler, timeout=timeout)


def test_make_runner_choices():
    assert isinstance(make_runner(workers=1), SerialRunner)
    assert isinstance(make_runner(workers=3), ProcessRunner)
    assert make_runner(workers=3).n_workers == 3
    r = make_runner(scheduler="tcp://127.0.0.1:1")
    assert isinstance(r, DaskRunner) and r.address == "tcp://127.0.0.1:1"


@pytest.mark.slow
def test_dask_runner_on_local_cluster(dask_runner):
    _check_squares(dask_runner(square, range(12)), 12)
    info = dask_runner.client.scheduler_info()["workers"]
    assert len(info) == 2


@pytest.mark.slow
def test_dask_runner_records_error_and_timeout(dask_runner):
    res = dask_runner(misbehave, [2, 3, 5])
    assert res[0].value == 4
    assert res[1].error.type == "ValueError" and "bad three" in res[1].error.traceback
    assert res[2].error.type.endswith("SampleTimeout")
