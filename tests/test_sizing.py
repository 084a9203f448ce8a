"""hydro size on the reference crane: the checkpoint table of the reference page within 0.5 %."""
import json

import pytest
from typer.testing import CliRunner

from cli.main import app
from hydrolib.read.circuit import load_circuit
from hydrolib.analyses.sizing import piston_diameter_min, pilot_ratio_max, rod_diameter_min, size_circuit

from .conftest import CIRCUITS

CHECKPOINTS = {  # reference page, SI
    "v_max": 0.1176, "q_max": 86.6 / 60000, "valve_rated_flow": 100 / 60000, "dcv_cv": 1.99e-6,
    "kv_lift": 7.36, "kv_lower": 4.35, "piston_diameter_min": 0.1238, "rod_diameter_min": 0.0838,
    "natural_frequency_min": 18.9, "natural_frequency_max": 69.8, "static_force_max": 163.3e3,
    "cbv_cv": 1.58e-6, "pilot_ratio_max": 4.0,
}


@pytest.fixture(scope="module")
def sized():
    return size_circuit(load_circuit(CIRCUITS / "crane.yaml"))


@pytest.mark.parametrize("name", list(CHECKPOINTS))
def test_reference_checkpoints(sized, name):
    assert sized[0][name].value == pytest.approx(CHECKPOINTS[name], rel=0.005)


def test_verdicts(sized):
    r = sized[0]
    assert r["rod_diameter_min"].ok is False        # 80 mm < 83.8 mm (f_s = 4)
    assert r["piston_diameter_min"].ok is True
    assert r["pilot_ratio_max"].ok is True          # ψ = 3 ≤ 4.0
    assert r["crack_pressure_min"].ok is True       # 235 bar ≥ 1.3 F_max/A_p


def test_equations_directly():
    assert piston_diameter_min(195e3, 0.9, 180e5, 0.0, 0.59) == pytest.approx(0.1238, rel=1e-3)
    assert rod_diameter_min(4, 2.536 ** 2 * 195e3, 2.1e11) == pytest.approx(0.0838, rel=1e-3)
    a_p = 3.14159265 / 4 * 0.125 ** 2
    p_load = 195e3 / (0.9 * a_p)   # the second reading of eq. 25 on the reference page
    assert (235e5 - p_load) / 15e5 - 0.5904 == pytest.approx(3.3, abs=0.05)
    assert pilot_ratio_max(235e5, 195e3, 0.9, a_p, 20e5, 0.5904) == pytest.approx(4.0, abs=0.02)


def test_size_cli_json_and_figure(tmp_path):
    js = tmp_path / "size.json"
    r = CliRunner().invoke(app, ["size", str(CIRCUITS / "crane.yaml"), "--json", str(js), "--out", str(tmp_path)])
    assert r.exit_code == 0, r.output
    data = json.loads(js.read_text())["results"]
    for key in ("v_max", "q_max", "valve_rated_flow", "dcv_cv", "cbv_cv", "piston_diameter_min", "rod_diameter_min",
                "crack_pressure_min", "pilot_ratio_max", "kv_lift", "kv_lower", "natural_frequency_min",
                "natural_frequency_max"):
        assert set(data[key]) >= {"value", "unit", "display", "equation", "declared", "ok"}
    assert "FAIL" in r.output and "misprint" in r.output
    assert (tmp_path / "natural_frequency.png").stat().st_size > 10_000


def test_missing_sizing_input_names_the_rule_and_equation(tmp_path):
    """A rule whose input is missing does not apply, and says what it needs; the others still run."""
    bad = tmp_path / "c.yaml"
    bad.write_text((CIRCUITS / "crane.yaml").read_text().replace("  buckling_safety: 4", "  # removed"))
    js = tmp_path / "s.json"
    r = CliRunner().invoke(app, ["size", str(bad), "--json", str(js), "--out", str(tmp_path)])
    assert r.exit_code == 0, r.output
    data = json.loads(js.read_text())
    assert "rod_diameter_min" not in data["results"] and "piston_diameter_min" in data["results"]
    assert any("rod diameter" in m and "'buckling_safety'" in m and "eq. 2" in m for m in data["not_applied"])


def test_size_check_exits_1_on_a_failed_rule(tmp_path):
    r = CliRunner().invoke(app, ["size", str(CIRCUITS / "crane.yaml"), "--check", "--out", str(tmp_path)])
    assert r.exit_code == 1 and "FAIL" in r.output and "margin = declared / required" in r.output
    ok = tmp_path / "ok.yaml"   # the rod of eq. 2, a valve fast enough for eq. 21, K_v2 of eq. 29: all pass
    ok.write_text((CIRCUITS / "crane.yaml").read_text().replace("rod_diameter: 80 mm", "rod_diameter: 90 mm")
                  .replace("bandwidth: 30 rad/s ", "bandwidth: 400 rad/s ").replace("kv_lower: 4.3 s/m", "kv_lower: 3.55 s/m"))
    r = CliRunner().invoke(app, ["size", str(ok), "--check", "--out", str(tmp_path)])
    assert r.exit_code == 0, r.output


def test_unknown_sizing_input_is_an_error_at_its_line(tmp_path):
    bad = tmp_path / "c.yaml"
    bad.write_text((CIRCUITS / "crane.yaml").read_text().replace("  buckling_safety: 4", "  bucling_safety: 4"))
    r = CliRunner().invoke(app, ["size", str(bad)])
    assert r.exit_code == 2 and "c.yaml:" in r.output and "did you mean 'buckling_safety'" in r.output


def _loader(extra: str = ""):
    from hydrolib.read.circuit import loads_circuit
    text = (CIRCUITS / "loader_crane.yaml").read_text()
    if extra:
        text = text.replace("sizing:                             # the machine's inputs;",
                            f"sizing:\n  {extra}\n  # the machine's inputs;", 1)
    return loads_circuit(text, str(CIRCUITS / "loader_crane.yaml"))


def test_a_pump_feeding_several_functions_is_sized_for_those_that_run_at_once():
    """The loader crane's one pump: the sum of its cylinders' flows A·v_max (worked out here from the
    circuit's bores and speeds), over η_v n; all three by default, the named ones with
    `simultaneous`."""
    import math
    area = {name: math.pi / 4 * d ** 2 for name, d in (("lift_cyl", 0.125), ("jib_cyl", 0.100), ("tele_cyl", 0.063))}
    q = {"lift_cyl": area["lift_cyl"] * 0.1, "jib_cyl": area["jib_cyl"] * 0.1, "tele_cyl": area["tele_cyl"] * 0.15}
    n, eta = 1500 * 2 * math.pi / 60, 0.95
    results, notes, _, _ = size_circuit(_loader())
    assert results["pump_displacement_min"].value == pytest.approx(sum(q.values()) / (eta * n), rel=1e-9)
    assert not results["pump_displacement_min"].ok          # 45 cm³/rev: the cycle's flow sharing, on purpose
    assert any("sized for jib_cyl + lift_cyl + tele_cyl at once" in x for x in notes)
    results, _, _, _ = size_circuit(_loader("simultaneous: [lift_cyl, jib_cyl]"))
    assert results["pump_displacement_min"].value == pytest.approx((q["lift_cyl"] + q["jib_cyl"]) / (eta * n), rel=1e-9)


def test_simultaneous_names_a_component_of_the_circuit():
    from hydrolib.errors import HydroError
    with pytest.raises(HydroError, match=r"loader_crane.yaml:\d+.*'lift_cyll' is not a component"):
        size_circuit(_loader("simultaneous: [lift_cyll, jib_cyl]"))
