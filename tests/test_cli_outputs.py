"""Issue 18 row 12: an output path that cannot be written is one line naming the option, exit 2, and
is found before any work is done or stored (it gave tracebacks, some after the models were stored)."""

import numpy as np
import pandas as pd
import pytest

from surromiss.cli import main

UNWRITABLE = "/proc/surromiss-no-such-folder"  # cannot be created, even by root


def _one_line(capsys, *words):
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err, err
    for w in words:
        assert w in err, err
    return err


@pytest.fixture()
def table(tmp_path):
    path = tmp_path / "t.csv"
    a = np.linspace(0.0, 1.0, 8)
    pd.DataFrame({"a": a, "b": a[::-1] ** 2, "y": a + a ** 2}).to_csv(path, index=False)
    return path


@pytest.mark.parametrize("where", ["folder", "under a file", "unwritable"])
def test_dsm_out(horus_path, tmp_path, capsys, where):
    (tmp_path / "afile").write_text("x")
    out = {"folder": tmp_path, "under a file": tmp_path / "afile" / "d.png", "unwritable": UNWRITABLE + "/d.png"}[where]
    assert main(["dsm", str(horus_path), "--out", str(out)]) == 2
    _one_line(capsys, "surromiss dsm: error:", "--out" if where != "unwritable" else UNWRITABLE)


def test_fit_report_to_a_folder_stores_nothing(table, tmp_path, capsys):
    repo = tmp_path / "repo"
    assert main(["fit", str(table), "--inputs", "a,b", "--outputs", "y", "--models", "rsm", "--cv", "2",
                 "--repo", str(repo), "--report", str(tmp_path)]) == 2
    _one_line(capsys, "--report", "is a folder")
    assert not (repo / "models").exists() or not any((repo / "models").iterdir())


@pytest.mark.parametrize("option", ["--repo", "--report"])
def test_fit_unwritable(table, tmp_path, capsys, option):
    value = UNWRITABLE if option == "--repo" else UNWRITABLE + "/a.html"
    args = ["fit", str(table), "--inputs", "a,b", "--outputs", "y", "--models", "rsm", "--cv", "2", option, value]
    if option == "--report":
        args += ["--repo", str(tmp_path / "repo")]
    assert main(args) == 2
    _one_line(capsys, option, UNWRITABLE)


def test_report_out_to_a_folder(tmp_path, capsys):
    assert main(["report", "abcd1234", "--repo", str(tmp_path / "repo"), "--out", str(tmp_path)]) == 2
    _one_line(capsys, "--out", "is a folder")


@pytest.mark.parametrize("where", ["file", "unwritable"])
def test_run_plots(horus_path, tmp_path, capsys, where):
    (tmp_path / "afile").write_text("x")
    out = tmp_path / "afile" if where == "file" else UNWRITABLE
    assert main(["run", str(horus_path), "--plots", str(out)]) == 2
    _one_line(capsys, "--plots", str(out))


def test_doe_repo_unwritable(horus_path, capsys):
    assert main(["doe", str(horus_path), "--n", "2", "--workers", "1", "--no-progress", "--repo", UNWRITABLE]) == 2
    _one_line(capsys, "--repo", UNWRITABLE)


@pytest.mark.parametrize("command", ["optimize", "demo"])
def test_out_folder_that_is_a_file(horus_path, tmp_path, capsys, command):
    (tmp_path / "afile").write_text("x")
    args = ["optimize", str(horus_path)] if command == "optimize" else ["demo", "--quick", "--quiet"]
    assert main(args + ["--out", str(tmp_path / "afile")]) == 2
    _one_line(capsys, "--out", "is a file; expected a folder")


def test_trajopt_export_folder_is_checked_before_the_solve(capsys, horus_path, tmp_path, monkeypatch):
    import surromiss.commands.trajopt as command

    def solve(*args, **kwargs):
        raise AssertionError("the trajectory was optimised before --export was checked")

    monkeypatch.setattr(command, "solve_mission", solve)
    assert main(["trajopt", str(horus_path), "--export", UNWRITABLE]) == 2
    _one_line(capsys, f"--export {UNWRITABLE}: cannot create the folder")
    a_file = tmp_path / "f.txt"
    a_file.write_text("x")
    assert main(["trajopt", str(horus_path), "--export", str(a_file)]) == 2
    _one_line(capsys, f"--export {a_file}: is a file; expected a folder")
