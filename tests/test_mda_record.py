"""The MDA's flat record follows the disciplines' declarations (figures of merit, flags).

``data/horus2b_nominal_record.json`` is the nominal HORUS-2B record written by the code before
the declarations existed (the hand-kept ``FIGURES``/``FLAGS`` tables); the record built from the
declarations must keep every value and type of it.
"""

import json
import math
from pathlib import Path

import pytest

from surromiss.disciplines import Discipline, Flag, Variable
from surromiss.mda import MDA, build_mda, figures_of_merit
from surromiss.mda.figures import builtin_figures, record_figures
from surromiss.mission import load_mission

ROOT = Path(__file__).resolve().parents[1]
REFERENCE = Path(__file__).parent / "data" / "horus2b_nominal_record.json"

# keys of the old record that no discipline of the HORUS-2B MDA declares (they were constants there)
NOT_IN_THIS_MDA = {
    "aerodynamic_density": None,   # GEOM's; HORUS-2B's vehicle is given (VEHICLE): always NaN
    "to_objective": None,          # TO's: MS case only
    "flag.solver_failure": False,  # TO's
    "flag.skipping": False,        # 'entry_skips' was never computed by any discipline
}


def test_horus2b_record_keeps_every_value_and_type_of_the_old_tables(horus_path):
    ref = json.loads(REFERENCE.read_text())
    timing_keys = ref.pop("__timing_keys__")
    spec = load_mission(horus_path)
    record = build_mda(spec).run(spec.nominal()).record
    for key, old in NOT_IN_THIS_MDA.items():
        assert ref.pop(key)["value"] == old and key not in record
    assert sorted(k for k in record if k.startswith("time.")) == timing_keys
    assert [k for k in record if not k.startswith("time.")] == list(ref)  # same keys, same order
    for key, old in ref.items():
        new = record[key]
        assert type(new).__name__ == old["type"], key
        if key == "spec_hash":  # the hash of the validated mission, not of the record: the settings change it
            assert len(new) == len(old["value"])
        elif old["value"] is None:
            assert math.isnan(new), key
        elif isinstance(new, float):
            assert new == pytest.approx(old["value"], rel=1e-9), key
        else:
            assert new == old["value"], key


def test_the_ms_case_adds_the_trajectory_declarations():
    mda = build_mda(load_mission(ROOT / "examples" / "table11.toml"))
    assert "to_objective" in mda.figures() and mda.flags()["solver_failure"].name == "to_success"
    assert list(mda.flags()) == ["untrimmable", "closed_corridor", "footprint_failure", "solver_failure"]


class Source(Discipline):
    name = "SRC"
    inputs = (Variable("x"),)
    outputs = (Variable("y", "m", description="y of x", figure=True),
               Variable("grid", "m", ("n",)),
               Variable("y_ok", flag=Flag("y_negative", reason="why", message="y < 0")),
               Variable("why"))

    def compute(self, inputs):
        y = 2.0 * inputs["x"]
        return {"y": y, "grid": [y, y], "y_ok": y >= 0, "why": "" if y >= 0 else f"y = {y:g} < 0"}


class Sink(Discipline):
    name = "SNK"
    inputs = (Variable("y"),)
    outputs = (Variable("z", "m^2", figure=True),
               Variable("z_big", flag=Flag("too_big", when=True, message="z = {z:g} above 10")),
               Variable("status", "-", description="not a figure: stays out of the record"))

    def compute(self, inputs):
        z = inputs["y"] ** 2
        return {"z": z, "z_big": z > 10, "status": "done"}


@pytest.mark.parametrize("x, flags, reasons", [
    (1.0, set(), ""),
    (-1.0, {"y_negative"}, "y = -2 < 0"),
    (2.0, {"too_big"}, "z = 16 above 10"),
    (-3.0, {"y_negative", "too_big"}, "z = 36 above 10; y = -6 < 0"),  # in declaration order
])
def test_a_user_discipline_declares_its_figures_and_flags(x, flags, reasons):
    mda = MDA([Sink(), Source()])
    record = mda.run({"x": x}).record
    assert record_figures(record) == ["z", "y"]  # declaration order of the disciplines given
    assert record["y"] == 2 * x and record["z"] == 4 * x * x
    raised = {k[5:] for k, v in record.items() if k.startswith("flag.") and v}
    assert raised == flags and record["reasons"] == reasons and record["feasible"] is (not flags)
    assert set(k for k in record if k.startswith("flag.")) == {
        "flag.y_negative", "flag.too_big", "flag.not_converged", "flag.error"}
    assert "status" not in record and "grid" not in record


def test_a_figure_not_computed_is_nan_and_flags_stay_down():
    class Broken(Source):
        def compute(self, inputs):
            raise ZeroDivisionError("boom")

    record = MDA([Broken(), Sink()]).run({"x": 1.0}).record
    assert math.isnan(record["y"]) and math.isnan(record["z"])
    assert record["flag.error"] and not record["flag.y_negative"] and not record["flag.too_big"]
    assert record["reasons"] == "SRC failed: ZeroDivisionError: boom"


def test_figures_of_merit_keeps_its_call_signature():
    values = {"y": 3.0, "z": 9.0, "y_ok": True, "z_big": False}
    rec = figures_of_merit(values, loops=[{"disciplines": ["A", "B"], "converged": False, "iterations": 10,
                                           "residual": 0.5}], timings={"SRC": 0.1}, total_time=0.2,
                           disciplines=[Source(), Sink()])
    assert rec["flag.not_converged"] and rec["reasons"] == "A-B loop not converged after 10 sweeps (residual 0.5)"
    assert rec["mda_iterations"] == 10 and rec["time.SRC"] == 0.1 and rec["time.total"] == 0.2
    shipped = figures_of_merit({"mass": 5.0})  # default: the shipped disciplines' declarations
    assert shipped["mass"] == 5.0 and set(builtin_figures()) <= set(shipped)


def test_a_figure_must_be_a_scalar_and_a_flag_a_flag():
    with pytest.raises(ValueError, match="must be a scalar"):
        Variable("grid", shape=("n",), figure=True)
    with pytest.raises(ValueError, match="must be a Flag"):
        Variable("ok", flag="untrimmable")
    with pytest.raises(ValueError, match="must be an identifier"):
        Flag("not a name")
