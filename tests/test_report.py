"""Report plots and the HTML builder: real objects in, checked values out."""

import base64
import json
import re
from types import SimpleNamespace

import numpy as np
import pytest

from surromiss.errors import StoreError
from surromiss.report.html import HTMLReport, format_value, png_data_uri
from surromiss.report.plots import (capability_map_figure, corridor_figure, footprint_polygon, fqa_figure,
                                    pareto_figure, write_discipline_plots)

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


# ------------------------------------------------------------------------------ HTML builder
def test_format_value():
    assert format_value(None) == ""
    assert format_value(float("nan")) == ""
    assert format_value(True) == "yes"
    assert format_value(1234567.0) == "1.2346e+06"
    assert format_value(0.5) == "0.5"
    assert format_value(np.float64(2.0)) == "2"
    assert format_value(float("-inf")) == "-inf"
    assert format_value([1.0, "a"]) == "1, a"


def test_png_data_uri_round_trip_and_rejects_other_bytes():
    png = PNG_MAGIC + b"rest"
    uri = png_data_uri(png)
    assert uri.startswith("data:image/png;base64,")
    assert base64.b64decode(uri.split(",", 1)[1]) == png
    with pytest.raises(ValueError):
        png_data_uri(b"GIF89a....")


def test_html_escapes_and_is_self_contained():
    page = HTMLReport("a <b> & c")
    sec = page.section("Mission & parameters")
    sec.table([{"path": "<script>", "kind": "optimization", "value": 1.5}], ["path", "kind", "value"])
    sec.not_computed("footprint", "FE not installed")
    page.section("Mission & parameters")  # same title: distinct anchor
    text = page.render()
    assert "<script>" not in text.replace("&lt;script&gt;", "")
    assert "a &lt;b&gt; &amp; c" in text
    assert "id='mission-parameters'" in text and "id='mission-parameters-2'" in text
    assert "footprint: not computed (FE not installed)." in text
    assert "class='kind-optimization'" in text and "<td class='num'>1.5</td>" in text
    # nothing fetched from outside the file
    assert not re.search(r"(src|href)=['\"](https?:)?//", text)


# ---------------------------------------------------------------------------------- plots
def _trim_map():
    mach = np.linspace(2, 25, 6)
    alpha = np.radians(np.linspace(0, 45, 7))
    M, A = np.meshgrid(mach, alpha, indexing="ij")
    sm = (A - np.radians(20)) * 0.1          # stable above 20 deg
    trimmable = A > np.radians(5)
    return SimpleNamespace(mach_grid=mach, alpha_grid=alpha, trim_deflection=np.where(trimmable, 0.1 * A, np.nan),
                           static_margin=np.where(trimmable, sm, np.nan), trimmable=trimmable,
                           stable=trimmable & (sm > 0))


def test_fqa_figure_panels_and_trim_line():
    tl = SimpleNamespace(mach=np.array([2.0, 25.0]), alpha=np.radians([30.0, 40.0]))
    fig = fqa_figure(_trim_map(), tl)
    titles = [ax.get_title() for ax in fig.axes if ax.get_title()]
    assert titles[:3] == ["(a) trim deflection", "(b) static margin, stability boundary in red",
                          "(c) angle-of-attack corridor and trim line"]
    line = [ln for ln in fig.axes[2].get_lines() if ln.get_label() == "trim line"][0]
    np.testing.assert_allclose(line.get_ydata(), [30.0, 40.0])   # degrees at the edge
    np.testing.assert_allclose(fig.axes[0].get_ylim()[1], 45.0, atol=1e-9)


def _corridor(closed_at=None):
    n = 5
    v = np.linspace(7500, 600, n)
    up = np.array([4.0, 9.0, 18.0, 18.0, 17.0])
    lo = np.array([1.0, 4.0, 8.0, 10.0, 10.0])
    if closed_at is not None:
        lo[closed_at] = up[closed_at] + 1
    drag = np.vstack([up + 5, up, up + 1, lo])
    return SimpleNamespace(constraint_names=("dynamic_pressure", "heat_flux", "load_factor", "equilibrium_glide"),
                           velocity=np.vstack([v] * 4), drag=drag, drag_upper=up, drag_lower=lo,
                           velocity_upper=v, velocity_lower=v, altitude_upper=np.linspace(77e3, 30e3, n),
                           altitude_lower=np.linspace(85e3, 32e3, n),
                           active_constraint=np.array(["heat_flux"] * 2 + ["load_factor"] * 3),
                           open=up > lo)


def test_corridor_figure_bounds_in_km_per_s():
    fig = corridor_figure(_corridor())
    ax = fig.axes[0]
    upper = [ln for ln in ax.get_lines() if ln.get_label() == "upper bound"][0]
    np.testing.assert_allclose(upper.get_xdata(), np.linspace(7.5, 0.6, 5))
    np.testing.assert_allclose(upper.get_ydata(), [4, 9, 18, 18, 17])
    assert ax.get_title() == "entry corridor (open)"
    assert ax.xaxis_inverted()
    closed = corridor_figure(_corridor(closed_at=3)).axes[0]
    assert closed.get_title() == "entry corridor (closed somewhere)"
    assert "closed" in [t.get_text() for t in closed.get_legend().get_texts()]


def test_footprint_polygon_forms():
    lat, lon = np.radians([0.0, 1.0, 1.0]), np.radians([0.0, 0.0, 2.0])
    for fp in ({"polygon_lat": lat, "polygon_lon": lon}, SimpleNamespace(polygon=np.column_stack([lat, lon])),
               SimpleNamespace(polygon=lambda: np.column_stack([lat, lon]))):
        la, lo = footprint_polygon(fp)
        np.testing.assert_allclose(la, [0, 1, 1])
        np.testing.assert_allclose(lo, [0, 0, 2])
    assert footprint_polygon(SimpleNamespace()) is None


def test_pareto_and_capability_figures():
    F = np.array([[1.0, 3.0], [2.0, 2.0], [3.0, 1.0], [3.0, 3.0]])
    fig = pareto_figure({"F": F, "feasible": np.array([True, True, True, False])}, F[:3], ["a", "b"],
                        senses=["minimize", "minimize"], predicted=F[:3] + 0.1)
    front = [ln for ln in fig.axes[0].get_lines() if ln.get_label() == "verified front"][0]
    np.testing.assert_allclose(front.get_xdata(), [1, 2, 3])
    assert fig.axes[0].get_xlabel() == "a (minimize)"
    rng = np.random.default_rng(0)
    X = rng.uniform(size=(20, 2)) * [0.8, 0.02] + [-0.4, -0.03]
    fig = capability_map_figure(X, {"y": X[:, 0] + X[:, 1]}, ["dx", "fpa"], ["y"], units=["m", "deg"])
    ax = fig.axes[0]
    assert ax.get_ylabel() == "fpa [deg]"
    pts = ax.collections[-1].get_offsets()  # the feasible points, second axis in degrees
    np.testing.assert_allclose(np.asarray(pts)[:, 1], np.degrees(X[:, 1]))


@pytest.mark.slow
def test_write_discipline_plots_on_the_horus_mda(tmp_path, horus_path):
    from surromiss.mda import build_available_mda
    from surromiss.mission import load_mission

    spec = load_mission(horus_path)
    mda, _ = build_available_mda(spec)
    result = mda.run(spec.nominal())
    paths = write_discipline_plots(result, tmp_path / "plots", mda=mda)
    names = sorted(p.name for p in paths)
    assert {"fqa.png", "corridor.png", "dsm.png"} <= set(names)
    if result.values.get("footprint") is not None:
        assert "footprint.png" in names
    for p in paths:
        assert p.read_bytes()[:8] == PNG_MAGIC and p.stat().st_size > 5000


# ------------------------------------------------------------------------ study report
def _store_study(repo, spec, with_result=True):
    mission = repo.save_mission(spec)
    result = {
        "variable_names": ["system.cog.dx", "mission.entry.flight_path_angle"],
        "objective_names": ["corridor_mean_width", "stable_fraction"],
        "constraint_names": ["corridor_min_width >= 0"],
        "n_evaluations": 3,
        "front": {"X": [[0.1, -0.02], [0.2, -0.021]], "F": [[7.0, 0.5], [6.0, 0.6]], "G": [[-1.0], [-2.0]],
                  "trusted": [True, False]},
        "predicted": {"F": [[7.25, 0.5], [5.0, 0.6]], "error": [[-0.25, 0.0], [1.0, 0.0]], "band": [0.5, 0.1],
                      "source": ["infill", "cv"]},
        "history": [{"iteration": 0, "n_true_evals": 3, "hypervolume": 1.5}],
        "evaluations": {"X": [[0.1, -0.02], [0.2, -0.021], [0.3, -0.022]],
                        "values": {"corridor_mean_width": [7.0, 6.0, 5.0], "stable_fraction": [0.5, 0.6, 0.1],
                                   "corridor_min_width": [1.0, 2.0, -1.0]},
                        "errors": [None, None, None]},
        "extra": {"stop_reason": "budget"},
    }
    files = {"provenance.json": json.dumps({"objectives": ["maximize corridor_mean_width", "maximize stable_fraction"],
                                            "code_version": "test", "timings": {"total_s": 1.0}}).encode()}
    if with_result:
        files["result.json"] = json.dumps(result).encode()
    saved = repo.save_study("toy study", files, meta={"mission_id": mission["id"], "mission_name": spec.name},
                            parents=[mission["id"]])
    return saved["id"], mission


def test_study_report_from_the_repository(tmp_path, horus_path):
    from surromiss.mission import load_mission
    from surromiss.report.study import build_study_report
    from surromiss.repository import Repository

    spec = load_mission(horus_path)
    with Repository(tmp_path / "repo") as repo:
        sid, mission = _store_study(repo, spec)
        text = build_study_report(repo, sid[:8]).render()
    # the mission, with kinds and display units
    assert "mission.entry.flight_path_angle" in text and "<td class='kind-optimization'>optimization</td>" in text
    assert mission["id"] in text
    # verification table: predicted, true and error of each front point; trusted rows coloured
    assert "<td class='num'>7.25</td><td class='num'>7</td><td class='num'>-0.25</td>" in text
    assert text.count("<tr class='good'>") >= 1 and text.count("<tr class='bad'>") >= 1
    # pieces the study does not have are said so, not crashed on
    for what in ("DSM: not computed", "nominal MDA: not computed", "DOE: not computed", "surrogates: not computed"):
        assert what in text
    # the Pareto and history figures are embedded
    assert text.count("src='data:image/png;base64,") == 2


def test_study_report_without_result_and_wrong_kind(tmp_path, horus_path):
    from surromiss.mission import load_mission
    from surromiss.report.study import build_study_report
    from surromiss.repository import Repository

    spec = load_mission(horus_path)
    with Repository(tmp_path / "repo") as repo:
        sid, mission = _store_study(repo, spec, with_result=False)
        text = build_study_report(repo, sid).render()
        assert "Pareto front: not computed (the study holds no result)." in text
        with pytest.raises(StoreError, match="is a mission, not a study"):
            build_study_report(repo, mission["id"])


@pytest.mark.slow
def test_footprint_figure_with_histories():
    from surromiss.report.plots import footprint_figure

    m, n = 30, 3
    e = np.linspace(-35e6, -62e6, m)
    fp = SimpleNamespace(polygon_lat=np.radians([20.0, 44.0, 30.0]), polygon_lon=np.radians([32.0, 49.0, 56.0]),
                         latitude=np.radians([[20.0, 25.0, 30.0], [30.0, 35.0, 44.0]]),
                         longitude=np.radians([[32.0, 40.0, 56.0], [24.0, 30.0, 49.0]]),
                         traj_lat=np.zeros((m, 2 * n)), traj_lon=np.zeros((m, 2 * n)), energy=e,
                         drag_reference=np.tile(np.linspace(2, 18, m)[:, None], (1, 2 * n)),
                         bank=np.radians(np.hstack([np.full((m, n), 60.0), np.full((m, n), -60.0)])))
    fig = footprint_figure(fp, entry=(0.0, 0.0))
    assert [a.get_title() for a in fig.axes] == ["(a) footprint", "(b) drag profiles",
                                                 "(c) bank profiles (right edge > 0, left edge < 0)"]
    ends = [c for c in fig.axes[0].collections if c.get_label() == "end points"][0]
    np.testing.assert_allclose(np.sort(np.asarray(ends.get_offsets())[:, 0]), np.sort([32, 40, 56, 24, 30, 49.0]))
    np.testing.assert_allclose(fig.axes[1].get_lines()[0].get_xdata(), e / 1e6)   # MJ/kg
    assert len(fig.axes[1].get_lines()) == n                                       # one edge's profiles
    np.testing.assert_allclose(sorted({ln.get_ydata()[0] for ln in fig.axes[2].get_lines()}), [-60.0, 60.0])


# ------------------------------------------------------------------ accuracy and the chain of ids
def _cv(n=24):
    from surromiss.surrogates import cross_validate_models

    X = np.random.default_rng(0).random((n, 2))
    Y = np.c_[1 + 2 * X[:, 0] - X[:, 1], np.sin(4 * X[:, 0]) * X[:, 1]]
    return cross_validate_models("rsm,mars", X, Y, cv=3, output_names=["a", "b"], input_names=["u", "v"])


def test_accuracy_figures_and_page(tmp_path):
    from surromiss.report.accuracy import accuracy_summary, best_family, parity_figure, residual_figure, \
        write_accuracy_report

    res = _cv()
    fig = parity_figure(res)
    assert len(fig.axes) == 4 and fig.axes[1].get_title().startswith("mars / a\nR2=")
    np.testing.assert_allclose(fig.axes[3].collections[0].get_offsets()[:, 1], res.predictions["mars"][:, 1])
    fig = residual_figure(res, families=["rsm"])
    assert len(fig.axes) == 2
    np.testing.assert_allclose(fig.axes[1].collections[0].get_offsets()[:, 1],
                               res.predictions["rsm"][:, 1] - res.Y[:, 1])
    s = accuracy_summary(res)
    assert s["best"]["a"] == "rsm" and s["n_samples"] == 24
    assert s["metrics"]["mars"]["b"]["nrmse"] == pytest.approx(res.scores["mars"]["nrmse"][1])
    mean = {m: np.mean(res.scores[m]["nrmse"]) for m in ("rsm", "mars")}
    assert best_family(res) == min(mean, key=mean.get)
    path = write_accuracy_report(res, tmp_path / "acc.html", stored={"rsm": "abc123"})
    text = path.read_text()
    assert text.count("data:image/png;base64,") == 2 and "rsm (abc123)" in text
    assert f"<td class='num'>{res.scores['mars']['nrmse'][1]:.5g}</td>" in text
    assert not list(tmp_path.glob(".*"))  # written atomically: no temporary file left


def test_study_report_chain_comes_from_the_catalogue_parents(tmp_path):
    """A study whose metadata names nothing (as `optimize --repo` saves it) but whose parent is a stored
    model: the report shows mission -> sample set -> model -> study, the DOE and the model's accuracy."""
    from surromiss.evaluate import SerialRunner, run_doe
    from surromiss.report.study import build_study_report
    from surromiss.repository import Repository
    from surromiss.surrogates import cross_validate_models, make_model

    def f(d):
        return {"f1": d["a"] ** 2 + d["b"], "f2": (d["a"] - 1) ** 2 - d["b"]}

    with Repository(tmp_path / "repo") as repo:
        mission = repo.save_mission({"a": {"kind": "optimization", "lower": 0.0, "upper": 2.0}}, name="toy")
        doe = run_doe(f, {"a": (0.0, 2.0), "b": (0.0, 1.0)}, plan="lhs", n=12, seed=0,
                      runner=SerialRunner(), store=repo, parents=[mission["id"]])
        X, Y = doe.sample_set.arrays(["f1", "f2"])
        res = cross_validate_models("rsm", X, Y, cv=3, input_names=["a", "b"], output_names=["f1", "f2"])
        model = repo.save_model(make_model("rsm").fit(X, Y), cv_result=res, parents=[doe.set_id])
        result = {"variable_names": ["a", "b"], "objective_names": ["f1", "f2"], "n_evaluations": 2,
                  "front": {"X": [[0.5, 0.1]], "F": [[0.35, 0.15]], "trusted": [True]},
                  "evaluations": {"X": [[0.5, 0.1]], "values": {"f1": [0.35], "f2": [0.15]}, "errors": [None]}}
        study = repo.save_study("toy", {"result.json": json.dumps(result).encode()}, meta={"study": "static"},
                                parents=[model["id"]])
        chain = repo.lineage(study["id"])
        text = build_study_report(repo, study["id"]).render()
    assert [c["kind"] for c in chain] == ["mission", "sample_set", "model", "study"]
    assert [c["id"] for c in chain] == [mission["id"], doe.set_id, model["id"], study["id"]]
    assert f"mission {mission['id']} -&gt; sample set {doe.set_id} -&gt; model {model['id']} -&gt; study" in text
    assert "DOE: not computed" not in text and "surrogates: not computed" not in text
    assert f"Model {model['id']}: rsm (RSM)" in text and "capability maps" in text
    assert f"<td class='num'>{res.scores['rsm']['nrmse'][0]:.5g}</td>" in text
