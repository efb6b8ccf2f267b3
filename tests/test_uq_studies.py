"""The UQ study of HORUS-2B (tiny) through the command line, and a chance-constrained study with a closed form."""

import json
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.stats import norm

from surromiss.errors import ConfigError
from surromiss.uq import Distribution

ROOT = Path(__file__).resolve().parents[1]
SIGMA = 0.1


def toy(design):
    """Two objectives of (x1, x2), a numeric event g >= 0 and a 0/1 event ``ok`` under the dispersion u."""
    x1, x2, u = design["x1"], design["x2"], design["u"]
    return {"f1": x1, "f2": 1.0 - x1 + x2 ** 2, "g": x2 + u - 0.3, "ok": float(x1 + u > 0.05)}


@pytest.mark.slow
def test_chance_constrained_front_meets_its_constraints_on_the_true_function(tmp_path):
    from surromiss.design_space import DesignSpace
    from surromiss.repository import Repository
    from surromiss.uq.chance import ChanceStudy

    space = DesignSpace(("x1", "x2"), (0.0, 0.0), (1.0, 1.0))
    with Repository(tmp_path / "repo") as repo:
        study = ChanceStudy(toy, space, {"u": Distribution("normal", mean=0.0, sigma=SIGMA)},
                            ["minimize f1", "minimize f2"], ["P(g >= 0) >= 0.9", "P(ok) >= 0.8"], n_doe=60,
                            n_mc=128, verify_designs=4, verify_samples=40, confidence=0.95, rounds=3, store=repo, seed=0, pop_size=30,
                            n_gen=30, progress=False)
        out = study.run()
    P = np.array(out["predicted_front"]["X"])
    # the surrogates' front hugs the active constraint x2 = 0.3 + 1.2816 sigma (exact P(g >= 0) = 0.9)
    assert np.median(P[:, 1]) == pytest.approx(0.3 + norm.ppf(0.9) * SIGMA, abs=0.03)
    exact = {"P(g >= 0)": lambda x: norm.cdf((x[1] - 0.3) / SIGMA), "P(ok)": lambda x: norm.cdf((x[0] - 0.05) / SIGMA)}
    # every verification's interval holds the exact probability (95 % Clopper-Pearson, 40 samples)
    for v in out["verification"]:
        for name, c in v["chance"].items():
            t = c["true"]
            assert t["n"] == 40 and t["method"] == "clopper-pearson"
            assert t["lower"] - 0.02 <= exact[name](v["X"]) <= t["upper"] + 0.02, (name, v["X"], t)
    # the returned front: verified designs meeting both constraints, so near or above the levels exactly
    front = np.array(out["front"]["X"])
    assert len(front) >= 2 and out["all_front_meet"]
    for x in front:
        assert exact["P(g >= 0)"](x) > 0.8 and exact["P(ok)"](x) > 0.7, x
    from surromiss.report.uq import chance_report

    html = chance_report(out).render()
    assert "Verified front" in html and html.count("<tr class='good'>") == sum(v["meets"] for v in out["verification"])


@pytest.mark.slow
def test_uq_command_on_a_tiny_horus_study(tmp_path, capsys):
    from surromiss.cli import main

    report = tmp_path / "uq.html"
    code = main(["uq", str(ROOT / "examples" / "horus2b_uncertain.toml"), "--n", "2048", "--true-mda", "6",
                 "--n-doe", "12", "--sobol-n", "64", "--workers", "1", "--repo", str(tmp_path / "repo"),
                 "--report", str(report), "--json"])
    assert code == 0
    out = json.loads(capsys.readouterr().out)
    p = out["probability"]["success"]
    assert 0 <= p["lower"] <= p["p"] <= p["upper"] <= 1 and p["n"] == 2048
    assert out["check"]["n_true"] + out["check"]["n_failed"] == 6
    true = out["check"]["probability"]["success"]["true"]
    assert true["n"] == out["check"]["n_true"]
    assert out["check"]["probability"]["success"]["error"] == pytest.approx(p["p"] - true["p"])
    ks = out["check"]["figures"]["footprint_area"]
    assert 0 <= ks["statistic"] <= 1
    s = out["sobol"]["indices"]["footprint_area"]
    assert len(s["S1"]) == len(out["sobol"]["inputs"]) == 5 and all(math.isfinite(v) for v in s["ST"])
    assert "corridor_mean_width" in out["sobol"]["indices"]
    q = out["quantiles"]["footprint_area"]
    assert q["q05"] <= q["q50"] <= q["q95"]
    html = report.read_text()
    assert html.count("<img") >= 2 and "Dispersed footprint" in html and "Global sensitivity" in html
    # a second run reuses both stored sample sets (restart = cache)
    assert main(["uq", str(ROOT / "examples" / "horus2b_uncertain.toml"), "--n", "2048", "--true-mda", "6",
                 "--n-doe", "12", "--sobol-n", "64", "--workers", "1", "--repo", str(tmp_path / "repo"),
                 "--json"]) == 0
    again = json.loads(capsys.readouterr().out)
    assert again["timings"]["true_mda_runs_evaluated_now"] == 0
    assert again["probability"] == out["probability"]
    # --direct: the same Monte Carlo points through the true MDA alone (the stored runs are reused)
    assert main(["uq", str(ROOT / "examples" / "horus2b_uncertain.toml"), "--direct", "--true-mda", "6",
                 "--workers", "1", "--repo", str(tmp_path / "repo"), "--json"]) == 0
    direct = json.loads(capsys.readouterr().out)
    assert direct["method"] == "direct" and direct["timings"]["true_mda_runs_evaluated_now"] == 0
    assert direct["probability"]["success"] == out["check"]["probability"]["success"]["true"]
    assert direct["sobol"] is None and direct["dispersed_footprint"]["n_runs"] == direct["n"]


def test_uq_more_true_mda_runs_than_monte_carlo_points_is_refused_before_anything_is_stored(tmp_path, capsys):
    # it was an IndexError after the joint DOE had run
    from surromiss.cli import main
    from surromiss.uq.mission import check_true_mda

    assert main(["uq", str(ROOT / "examples" / "horus2b_uncertain.toml"), "--n", "6", "--true-mda", "8",
                 "--repo", str(tmp_path / "repo")]) == 2
    err = capsys.readouterr().err
    assert "true_mda (8) must lie from 0 to n (6): the true MDA runs on the first true_mda of the n Monte Carlo " \
           "points (--true-mda, --n)" in err and err.count("\n") == 1
    assert not (tmp_path / "repo").exists()
    check_true_mda(6, 6)
    with pytest.raises(ConfigError, match=r"true_mda \(-1\) must lie from 0 to n \(6\)"):
        check_true_mda(-1, 6)


@pytest.mark.slow
def test_uq_the_declared_true_mda_default_shrinks_to_a_smaller_monte_carlo(tmp_path, capsys):
    from surromiss.cli import main

    text = (ROOT / "examples" / "horus2b_uncertain.toml").read_text()
    mission = tmp_path / "m.toml"
    mission.write_text("\n".join(line for line in text.splitlines() if not line.startswith("true_mda")))
    assert main(["uq", str(mission), "--n", "6", "--n-doe", "6", "--sobol-n", "8", "--workers", "1",
                 "--repo", str(tmp_path / "repo"), "--json", "--no-progress"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["check"]["n_true"] + out["check"]["n_failed"] == 6 == out["probability"]["success"]["n"]
