"""hydro size on the reference crane: the checkpoint table of the reference page within 0.5 %."""
import json

import math

import pytest
from typer.testing import CliRunner

from cli.main import app
from hydrolib.read.circuit import load_circuit
from hydrolib.analyses.sizing import piston_diameter_min, pilot_ratio_max, rod_diameter_min, size_circuit

from .conftest import CIRCUITS, ROOT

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
    assert "FAIL" in r.output and "misprint" not in r.output     # the crane's E is steel's: no note
    assert (tmp_path / "natural_frequency.png").stat().st_size > 10_000
    bad = tmp_path / "e.yaml"                                     # the paper's Table 1 as printed
    bad.write_text((CIRCUITS / "crane.yaml").read_text().replace("youngs_modulus: 2.1e11 Pa", "youngs_modulus: 2.1e9 Pa"))
    r = CliRunner().invoke(app, ["size", str(bad), "--out", str(tmp_path / "e")])
    assert r.exit_code == 0 and "a hundredth of steel's 2.1e11 Pa" in r.output and "misprint" in r.output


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


def _loader(extra: str = "", duty: bool = True):
    from hydrolib.read.circuit import loads_circuit
    text = (CIRCUITS / "loader_crane.yaml").read_text()
    if not duty:
        start = text.index("  duty:\n")
        text = text[:start] + text[text.index("  efficiency: 0.9", start):]
    if extra:
        text = text.replace("sizing:                             # the machine's inputs;",
                            f"sizing:\n  {extra}\n  # the machine's inputs;", 1)
    return loads_circuit(text, str(CIRCUITS / "loader_crane.yaml"))


# the loader crane's functions as its file declares them, worked out here (not by hydrolib)
BORE = {"lift_cyl": 0.125, "jib_cyl": 0.100, "tele_cyl": 0.063}
SPEED = {"lift_cyl": 0.05, "jib_cyl": 0.06, "tele_cyl": 0.12}           # m/s, sizing: per function
W_SLEW = 250 * 2 * math.pi / 60                                          # rad/s, the column's
D_MOTOR = 100e-6 / (2 * math.pi)                                         # m³/rad
N_PUMP, ETA_V = 1500 * 2 * math.pi / 60, 0.95


def _flows():
    q = {n: math.pi / 4 * d ** 2 * SPEED[n] for n, d in BORE.items()}
    q["slew_motor"] = D_MOTOR * W_SLEW + 0.01 / 6e4 / 1e5 * (130e5 - 5e5)  # D ω + C_l Δp at 130 − 5 bar
    return q


def test_a_pump_feeding_several_functions_is_sized_for_those_that_run_at_once():
    """Without a duty table: the sum of the cylinders' flows A·v_max over η_v n; all of them by
    default, the named ones with `simultaneous`."""
    q = _flows()
    results, notes, _, _ = size_circuit(_loader(duty=False))
    assert results["pump_displacement_min"].value == pytest.approx(sum(q.values()) / (ETA_V * N_PUMP), rel=1e-9)
    assert any("sized for jib_cyl + lift_cyl + slew_motor + tele_cyl at once" in x for x in notes)
    results, _, _, _ = size_circuit(_loader("simultaneous: [lift_cyl, jib_cyl]", duty=False))
    assert results["pump_displacement_min"].value == pytest.approx((q["lift_cyl"] + q["jib_cyl"]) / (ETA_V * N_PUMP),
                                                                   rel=1e-9)


def test_the_pump_is_sized_for_the_duty_tables_worst_row():
    """lift_and_slew: 0.6 of the lift and 0.5 of the slew; all_four: every function at full speed,
    which the declared 45 cm³/rev cannot give (the cycle's flow sharing, on purpose)."""
    q = _flows()
    rows = {"lift_and_slew": 0.6 * q["lift_cyl"] + 0.5 * q["slew_motor"], "all_four": sum(q.values())}
    results, notes, _, _ = size_circuit(_loader())
    r = results["pump_displacement_min"]
    assert r.value == pytest.approx(rows["all_four"] / (ETA_V * N_PUMP), rel=1e-9) and not r.ok
    assert "'all_four'" in r.what and r.equation == "Σ share·Q / (η_v n)"
    assert any(f"= {rows['lift_and_slew'] * 6e4:.1f} l/min" in x for x in notes)


def test_the_main_relief_the_ls_margin_and_the_slew_motor_by_hand():
    """Main relief (on the pump's net): above the higher of the working pressure and the highest
    load pressure F/(η A_p), the lift's, plus the LS margin; then the relief margin. LS margin: the largest (Q/Cv)² of the sections at their
    functions' flows plus the hose's laminar drop at the pump's η_v D n. Slew motor: J ω/t_acc +
    b ω over η_hm (130 − 5) bar."""
    results, _, _, missing = size_circuit(_loader())
    p_lift = 90e3 / (0.9 * math.pi / 4 * 0.125 ** 2)
    assert results["relief.relief_setting_min"].value == pytest.approx(max(200e5, p_lift + 20e5) + 30e5, rel=1e-9)
    assert "load pressure plus the LS margin (101.5 bar)" in results["relief.relief_setting_min"].what
    q = _flows()
    cv = {"lift_valve": 40 / 6e4 / math.sqrt(20e5), "jib_valve": 30 / 6e4 / math.sqrt(20e5),
          "tele_valve": 25 / 6e4 / math.sqrt(20e5), "slew_valve": 30 / 6e4 / math.sqrt(20e5)}
    fn = {"lift_valve": "lift_cyl", "jib_valve": "jib_cyl", "tele_valve": "tele_cyl", "slew_valve": "slew_motor"}
    drops = {v: (q[fn[v]] / cv[v]) ** 2 for v in cv}
    hose = 128 * 870 * 46e-6 * 5 * (ETA_V * 45e-6 / (2 * math.pi) * N_PUMP) / (math.pi * 0.019 ** 4)
    assert results["ls_margin_min"].value == pytest.approx(max(drops.values()) + hose, rel=1e-9)
    assert results["ls_margin_min"].ok                          # 20 bar declared
    torque = 5 * W_SLEW / 1.0 + 1 * W_SLEW
    assert results["load_torque"].value == pytest.approx(torque, rel=1e-9)
    assert results["motor_displacement_min"].value == pytest.approx(torque / (0.9 * 125e5), rel=1e-9)  # its η_hm
    assert not [m for m in missing if "slew" in m or "column" in m], missing


def test_simultaneous_names_a_component_of_the_circuit():
    from hydrolib.errors import HydroError
    with pytest.raises(HydroError, match=r"loader_crane.yaml:\d+.*'lift_cyll' is not a component"):
        size_circuit(_loader("simultaneous: [lift_cyll, jib_cyl]"))


def test_a_crack_pressure_below_every_pilot_ratio_gives_a_table_with_a_fail_row_and_why(tmp_path):
    """The newcomer's case: eq. 25's bound below every available ψ. The table is printed, its
    pilot_ratio_choice row fails and says why (it was NaN, and no table at all)."""
    import re as _re
    text = (ROOT / "docs" / "tutorial.md").read_text()
    circuit = _re.search(r'```yaml title="lift_cbv.yaml"\n(.*?)```', text, _re.S).group(1)
    assert "crack_pressure: 130 bar" in circuit
    path = tmp_path / "cbv.yaml"
    path.write_text(circuit.replace("crack_pressure: 130 bar", "crack_pressure: 90 bar"))
    r = CliRunner().invoke(app, ["size", str(path), "--out", str(tmp_path / "o"), "--json", str(tmp_path / "s.json")])
    assert r.exit_code == 0, r.output
    row = json.loads((tmp_path / "s.json").read_text())["results"]["pilot_ratio_choice"]
    assert row["ok"] is False and math.isfinite(row["value"])
    assert "FAIL" in r.output and "no available ψ (2, 3, 4, 5) is at or below eq. 25's bound" in r.output
    r = CliRunner().invoke(app, ["size", str(path), "--out", str(tmp_path / "o2"), "--check"])
    assert r.exit_code == 1
