"""MDA core: graph from declarations, SCC loops, Gauss-Seidel on a known coupled fixed point, DSM."""

import math
import pickle

import numpy as np
import pytest

from surromiss.disciplines import Discipline, Variable
from surromiss.errors import ConfigError
from surromiss.mda import MDA, CouplingSettings, build_graph


class First(Discipline):
    """y1 = a - 0.2 y2 (toy coupled pair; fixed point known in closed form)."""

    name = "D1"
    inputs = (Variable("a"), Variable("y2", optional=True))
    outputs = (Variable("y1"),)

    def compute(self, inputs):
        y2 = 0.0 if inputs["y2"] is None else inputs["y2"]
        return {"y1": inputs["a"] - 0.2 * y2}


class Second(Discipline):
    """y2 = sqrt(y1) + b."""

    name = "D2"
    inputs = (Variable("y1"), Variable("b"))
    outputs = (Variable("y2"),)

    def compute(self, inputs):
        return {"y2": math.sqrt(inputs["y1"]) + inputs["b"]}


class Post(Discipline):
    name = "D3"
    inputs = (Variable("y1"), Variable("y2"))
    outputs = (Variable("z"),)

    def compute(self, inputs):
        return {"z": inputs["y1"] * inputs["y2"]}


class Broken(Discipline):
    name = "D4"
    inputs = (Variable("z"),)
    outputs = (Variable("w"),)

    def compute(self, inputs):
        raise FloatingPointError("no solution")


def fixed_point(a, b):
    # y1 = a - 0.2 (sqrt(y1) + b)  ->  s = sqrt(y1): s^2 + 0.2 s + 0.2 b - a = 0
    s = (-0.2 + math.sqrt(0.04 - 4 * (0.2 * b - a))) / 2
    return s * s, s + b


def test_graph_order_and_loops():
    g = build_graph([Post(), Second(), First()])
    names = g.names()
    assert [[names[k] for k in grp] for grp in g.groups] == [["D2", "D1"], ["D3"]] or \
        [[names[k] for k in grp] for grp in g.groups] == [["D1", "D2"], ["D3"]]
    assert len(g.loops) == 1 and sorted(names[k] for k in g.loops[0]) == ["D1", "D2"]
    assert g.external_inputs[names.index("D1")] == ("a",)


def test_gauss_seidel_converges_to_the_closed_form():
    mda = MDA([First(), Second(), Post()], coupling=CouplingSettings(tolerance=1e-12, max_iterations=100))
    res = mda.run({"a": 10.0, "b": 1.0})
    y1, y2 = fixed_point(10.0, 1.0)
    assert res.values["y1"] == pytest.approx(y1, rel=1e-10)
    assert res.values["y2"] == pytest.approx(y2, rel=1e-10)
    assert res.values["z"] == pytest.approx(y1 * y2, rel=1e-10)
    assert res.record["mda_converged"] and 3 < res.record["mda_iterations"] < 100


def test_relaxation_and_non_convergence_reported_not_raised():
    relaxed = MDA([First(), Second()], coupling=CouplingSettings(tolerance=1e-12, max_iterations=200, relaxation=0.5))
    r = relaxed.run({"a": 10.0, "b": 1.0})
    assert r.values["y1"] == pytest.approx(fixed_point(10.0, 1.0)[0], rel=1e-8)
    capped = MDA([First(), Second()], coupling=CouplingSettings(tolerance=1e-14, max_iterations=2))
    r = capped.run({"a": 10.0, "b": 1.0})
    assert not r.record["mda_converged"] and r.record["flag.not_converged"] and not r.record["feasible"]
    assert "not converged after 2 sweeps" in r.record["reasons"]


def test_failure_in_a_discipline_is_recorded():
    r = MDA([First(), Second(), Post(), Broken()]).run({"a": 10.0, "b": 1.0})
    assert r.record["flag.error"] and not r.record["feasible"]
    assert r.record["error.type"] == "FloatingPointError" and "D4 failed" in r.record["reasons"]


def test_duplicate_producers_rejected():
    class Other(First):
        name = "D9"

    with pytest.raises(ConfigError, match="declared by both"):
        build_graph([First(), Other()])


@pytest.mark.slow
def test_dsm_table_marks_couplings_and_pickles():
    mda = MDA([First(), Second(), Post()])
    dsm = mda.dsm()
    t = dsm.table
    assert t.loc["D1", "D2"] == "y1" and t.loc["D2", "D1"] == "y2"
    assert t.loc["D1", "D1"] == "D1" and t.loc["D2", "Y (outputs)"] == "y2"
    assert t.loc["P (mission)", "D1"] == "a"
    assert dsm.loops in (["D1", "D2"], ["D2", "D1"]) or sorted(dsm.loops[0]) == ["D1", "D2"]
    fig = dsm.figure()
    assert len(fig.axes) == 1
    m2 = pickle.loads(pickle.dumps(mda))
    assert m2.run({"a": 4.0, "b": 0.0}).values["z"] == pytest.approx(mda.run({"a": 4.0, "b": 0.0}).values["z"])
