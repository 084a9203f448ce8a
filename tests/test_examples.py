"""The example circuits that are not the crane, each against its analytic answer (issue 13)."""
import json
import math

import numpy as np
import pytest
from typer.testing import CliRunner

from cli.main import app
from hydrolib.analyses.metrics import read_metrics, solution_metrics
from hydrolib.solve.simulate import simulate

from .conftest import CIRCUITS, model_of

G = 9.81


def test_meter_out_lowers_at_the_orifice_speed():
    """Steady: p = m g / A_p and A_p |v| = Cv sqrt(p) (eq. 4), with the declared numbers."""
    model = model_of("meter_out")
    m = solution_metrics(simulate(model))
    a_p = math.pi / 4 * 0.080 ** 2
    p = 2000 * G / a_p
    assert m["v_lower"] == pytest.approx(-2e-7 * math.sqrt(p) / a_p, rel=2e-3)


def test_meter_out_optimisation_finds_the_orifice_for_50_mm_per_s(tmp_path):
    """The Complex on one variable reaches the analytic Cv* = 0.05 A_p / sqrt(m g / A_p)."""
    js = tmp_path / "o.json"
    r = CliRunner().invoke(app, ["optimize", str(CIRCUITS / "meter_out.yaml"), "--out", str(tmp_path),
                                 "--json", str(js)])
    assert r.exit_code == 0, r.output
    a_p = math.pi / 4 * 0.080 ** 2
    best = json.loads(js.read_text())["best"]
    assert best["cv"] == pytest.approx(0.05 * a_p / math.sqrt(2000 * G / a_p), rel=0.01)
    assert best["objective"] < 5e-4     # |v + 50 mm/s| in m/s


def test_valve_lift_speed_is_the_compensated_flow_over_the_area():
    """The compensator holds p_0 across the metering edge, so Q = ξ(u) Q_rated whatever the load:
    u = 0.6 on a 10 % overlap gives ξ = 0.5/0.9, and v = ξ Q_rated / A_p, at either load."""
    model = model_of("valve_lift")
    a_p = math.pi / 4 * 0.063 ** 2
    expect = (0.5 / 0.9) * 40 / 60000 / a_p
    for mass in (1500.0, 500.0):
        m = solution_metrics(simulate(model, values={"mass": mass}))
        assert m["v_lift"] == pytest.approx(expect, rel=5e-3), mass
    assert 0 <= m["overshoot"] < 0.2 and 0 < m["settling"] < 1.0


def test_energy_drawn_from_the_supply_is_its_pressure_times_the_displaced_oil():
    """E = ∫ p_S Q_S dt = p_S · A_p · Δs: the supply fills the piston side as it extends."""
    sol = simulate(model_of("valve_lift"))
    m = solution_metrics(sol)
    a_p = math.pi / 4 * 0.063 ** 2
    travel = sol["s"][-1] - sol["s"][0]
    assert m["energy"] == pytest.approx(160e5 * a_p * travel / 1e3, rel=0.02)   # kJ


def test_cbv_holds_then_lowers_at_the_pressure_balance_of_eq_13():
    model = model_of("cbv_lowering")
    sol = simulate(model)
    m = solution_metrics(sol)
    a_p = math.pi / 4 * 0.100 ** 2
    p2 = 8000 * G / a_p                                   # steady: the load's pressure
    xi = (p2 + 3 * 30e5 - 150e5) / 300e5                  # eq. 13
    cv = (120 / 60000) / math.sqrt(16e5)                  # eq. 6 from the datasheet point
    assert abs(m["drift_held"]) < 1e-9                    # held: shut below cracking
    assert m["xi_lower"] == pytest.approx(xi, rel=5e-3)
    assert m["v_lower"] == pytest.approx(-xi * cv * math.sqrt(p2) / a_p, rel=5e-3)
    assert abs(m["travel_after"]) < 1e-3                  # shut again once the pilot is released


def test_metrics_against_hand_computed_values():
    """Each metric kind on one solution, recomputed here from its definition."""
    from hydrolib.analyses.metrics import Metric, evaluate
    sol = simulate(model_of("valve_lift"))
    t, v = sol.t, sol["v"]
    w = (t >= 0.5) & (t <= 2.5)
    metrics = {k: Metric(k, k, "v", (0.5, 2.5)) for k in ("mean", "min", "max", "peak", "final", "integral")}
    got = evaluate(sol, metrics)
    assert got["mean"] == pytest.approx(v[w].mean()) and got["final"] == pytest.approx(v[w][-1])
    assert got["max"] == pytest.approx(v[w].max()) and got["peak"] == pytest.approx(np.abs(v[w]).max())
    assert got["integral"] == pytest.approx(sol["s"][w][-1] - sol["s"][w][0], rel=1e-3)   # ∫ v dt = Δs


def test_bad_metrics_are_refused_at_their_line(tmp_path):
    text = (CIRCUITS / "meter_out.yaml").read_text()
    cases = [
        (text.replace("signal: v, window: [2 s, 3 s]", "signal: vv, window: [2 s, 3 s]"), "no signal 'vv'"),
        (text.replace("window: [2 s, 3 s]", "window: [3 s, 2 s]"), "must run forward"),
        (text.replace("window: [2 s, 3 s]", "window: [2 s, 30 s]"), "after the simulated time"),
        (text.replace("kind: mean", "kind: average"), "unknown metric kind"),
        (text.replace("    cv: {min: 0.5e-7", "    cw: {min: 0.5e-7"), "'cw' is not a circuit parameter"),
    ]
    for k, (body, message) in enumerate(cases):
        f = tmp_path / f"c{k}.yaml"
        f.write_text(body)
        command = "optimize" if "cw" in message else "simulate"
        r = CliRunner().invoke(app, [command, str(f), "--out", str(tmp_path / "o")])
        assert r.exit_code == 2 and message in r.output and f"c{k}.yaml:" in r.output, (message, r.output)
        assert len(r.output.strip().splitlines()) == 1, r.output


def test_every_example_declares_metrics_that_exist():
    for name in ("meter_out", "valve_lift", "cbv_lowering", "crane", "cylinder_lift"):
        model = model_of(name)
        if name != "cylinder_lift":
            assert read_metrics(model), name


def test_winch_holds_its_load_then_lowers_at_the_metered_flow():
    """Held: the motor's load side carries p = m g r / D and the drum does not move. Lowering at
    u = -0.5: the compensated inflow ξ Q_rated (ξ = 0.4/0.9) sets the drum speed ω = -ξ Q / D."""
    sol = simulate(model_of("winch_lowering"))
    m = solution_metrics(sol)
    d = 1000e-6 / (2 * math.pi)
    assert sol["p_load"][500] == pytest.approx(1000 * 9.81 * 0.2 / d, rel=1e-3)
    assert m["drift_held"] < 1e-6                                   # mm of rope
    omega = -(0.4 / 0.9) * 60 / 60000 / d
    assert m["speed_lowering"] == pytest.approx(omega * 60 / (2 * math.pi), rel=5e-3)   # rpm
    assert not r_warnings(sol)


def r_warnings(sol):
    from hydrolib.analyses.validity import validity_warnings
    return validity_warnings(sol)


def test_press_ends_at_the_relief_pressure_for_the_pump_flow_and_holds_the_workpiece():
    """All the pump's flow η_v D n goes over the relief at the end: p solves ξ(p) Cv √p = Q with
    ξ = (p - p_cr)/k_s; the ram then compresses the workpiece (a spring) by p A_p / k."""
    from scipy.optimize import brentq
    m = solution_metrics(simulate(model_of("press")))
    q = 0.95 * 20e-6 * 1500 / 60
    cv = 60 / 60000 / math.sqrt(160e5)
    p = brentq(lambda x: min(1.0, (x - 150e5) / 10e5) * cv * math.sqrt(x) - q, 150e5, 170e5)
    assert m["p_final"] == pytest.approx(p / 1e5, abs=0.05)
    assert m["s_final"] == pytest.approx(p * math.pi / 4 * 0.1 ** 2 / 2e7 * 1e3, rel=0.01)   # mm
    assert m["p_peak"] < p / 1e5 + 1.0              # the relief bounds it: no overshoot past its setting


def test_load_sensing_pump_lifts_at_the_margin_speed_whatever_the_load():
    """The open edge P→A always sees the LS margin: Q = ξ(u) Cv sqrt(Δp_LS), ξ = (0.6 - 0.05)/0.95,
    Cv = 30 l/min at 20 bar, so v = Q / A_p at either load; the pump stands a margin above p_LS."""
    model = model_of("ls_lift")
    a_p = math.pi / 4 * 0.063 ** 2
    expect = (0.55 / 0.95) * 30 / 60000 / a_p
    for mass in (1500.0, 500.0):
        m = solution_metrics(simulate(model, values={"mass": mass}))
        assert m["v_lift"] == pytest.approx(expect, rel=2e-3), mass
        assert m["p_pump_lift"] - m["p_ls_lift"] == pytest.approx(20.0, abs=0.1)     # bar
        assert m["p_ls_lift"] > mass * G / a_p / 1e5                                  # the load's pressure and more


def test_sizing_rules_of_the_supply_parts(tmp_path):
    """Relief ≥ p_S + margin; pump D ≥ Q/(η_v n) with Q = v_max A_p (eq. 20); motor D ≥ T/(η_hm Δp)
    with T = m g r of the drum; accumulator V0 from the polytropic law, all computed here."""
    from hydrolib.read.circuit import load_circuit, loads_circuit
    from hydrolib.analyses.sizing import size_circuit
    results = size_circuit(load_circuit(CIRCUITS / "ls_lift.yaml"))[0]
    assert results["relief_setting_min"].value == pytest.approx(230e5)
    q = 0.1 * math.pi / 4 * 0.063 ** 2
    assert results["pump_displacement_min"].value == pytest.approx(q / (0.95 * 1500 * 2 * math.pi / 60))
    assert results["pump_displacement_min"].ok and results["relief_setting_min"].ok
    winch = (CIRCUITS / "winch_lowering.yaml").read_text()
    assert "load: {value: 1000 kg" in winch and "radius: 0.2 m" in winch
    r = size_circuit(loads_circuit(winch + "sizing: {inlet_pressure: 200 bar, return_pressure: 10 bar}\n"))[0]
    assert r["motor_displacement_min"].value == pytest.approx(1000 * G * 0.2 / (0.95 * 190e5))
    press = (CIRCUITS / "press.yaml").read_text() + ("sizing: {accumulator_pressures: [100 bar, 150 bar], "
                                                      "accumulator_oil_volume: 0.5 l}\n")
    r = size_circuit(loads_circuit(press))[0]["accumulator_volume_min"]
    p0, p1, p2 = 61e5, 101e5, 151e5           # absolute
    assert r.value == pytest.approx(0.5e-3 / ((p0 / p1) ** (1 / 1.4) - (p0 / p2) ** (1 / 1.4)))
    assert r.ok is (2e-3 >= r.value)
