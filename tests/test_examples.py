"""Every script in examples/ runs (reduced size where it offers --quick) and writes its figure."""

import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SCRIPTS = sorted((ROOT / "examples").glob("*.py"))
FIGURES = (".png", ".svg", ".pdf")


def _flags(script: Path) -> list[str]:
    text = script.read_text(encoding="utf-8")
    return ["--quick"] if "--quick" in text else []


def test_there_are_examples():
    names = {p.name for p in SCRIPTS}
    assert {"static_metamodel_study.py", "dynamic_metamodel_study.py"} <= names


@pytest.mark.slow
@pytest.mark.parametrize("script", SCRIPTS, ids=[p.stem for p in SCRIPTS])
def test_example_writes_its_figure(script, tmp_path):
    text = script.read_text(encoding="utf-8")
    if "--out" not in text:
        pytest.fail(f"{script.name} takes no --out DIR option (every example must)")
    out = tmp_path / "out"
    env = dict(os.environ, MPLBACKEND="Agg", SURROMISS_REPO=str(tmp_path / "repo"))
    start = time.time()
    proc = subprocess.run([sys.executable, str(script), "--out", str(out), *_flags(script)], cwd=tmp_path,
                          env=env, capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, f"{script.name} failed:\n{proc.stdout[-2000:]}\n{proc.stderr[-4000:]}"
    figures = [p for p in out.rglob("*") if p.suffix in FIGURES and p.stat().st_mtime >= start - 1]
    assert figures, f"{script.name} wrote no figure into --out (wrote: {[p.name for p in out.rglob('*')]})"
    for fig in figures:
        if fig.suffix == ".png":
            assert fig.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and fig.stat().st_size > 2000, fig


def test_example_missions():
    import math

    from surromiss.mission import load_mission

    family = load_mission(ROOT / "examples" / "horus_family.toml")
    assert set(family.design_space.names) == {"system.vehicle.length", "system.vehicle.diameter",
                                              "system.vehicle.span", "system.vehicle.chord", "system.cog.dx"}
    assert family.nominal()["system.aerodynamics.source"] == "category"
    assert "system.mass.mass" not in family.nominal()            # GEOM estimates it
    two = load_mission(ROOT / "examples" / "horus_two_missions.toml")
    assert two.n_cases == 2 and two.design_space.names == ("system.cog.dx",)
    fpa = [two.with_design(None, k)["mission.entry.flight_path_angle"] for k in range(2)]
    assert fpa == pytest.approx([math.radians(-1.2), math.radians(-1.5)])


def test_mission_function_runs_the_second_case():
    import math

    from surromiss.mda import MissionFunction
    from surromiss.mission import load_mission

    f = MissionFunction(load_mission(ROOT / "examples" / "horus_two_missions.toml"))
    values = f({"system.cog.dx": 0.1}, case=1)
    assert values["entry_flight_path_angle"] == pytest.approx(math.radians(-1.5))
    assert set(values) >= {"feasible", "flag.untrimmable", "corridor_mean_width"}
